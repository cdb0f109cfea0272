// End-to-end tests of `dpnav plan-tours`: the JSON-lines contract (keys in
// order, statuses), a tour's length against its closed form, the partial
// answer of an unreachable waypoint, a malformed line, --min-clearance's
// clearance and its fallback passages (checked against the test's own
// distance), MovingAI query coordinates, and flag errors' exit codes.
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "testing/test_support.h"

namespace dpnav {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

const std::string kBinary = dpnav::testing::BinaryPath("client/cli/dpnav");
const std::string kData = dpnav::testing::SourcePath("tests/data/cli");

class Dir {
 public:
  Dir() {
    static int counter = 0;
    path_ =
        fs::temp_directory_path() / absl::StrCat("dpnav_tours_test_", ::getpid(), "_", counter++);
    fs::create_directories(path_);
  }
  ~Dir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string Write(const std::string& name, const std::string& content) const {
    std::ofstream(path_ / name, std::ios::binary) << content;
    return (path_ / name).string();
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

struct CliResult {
  int exit_code = -1;
  std::vector<json> lines;
};

CliResult Dpnav(const Dir& dir, const std::vector<std::string>& args) {
  std::vector<std::string> quoted = {kBinary};
  for (const auto& a : args) quoted.push_back("'" + a + "'");
  const std::string out = (dir.path() / "stdout").string();
  const std::string cmd =
      absl::StrCat(absl::StrJoin(quoted, " "), " > '", out, "' 2> /dev/null < /dev/null");
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) r.lines.push_back(json::parse(line));
  }
  return r;
}

// A box [40, 60] x [20, 80] on a 100 x 100 plane.
constexpr char kWorld[] = R"({"name":"wall","width":100,"height":100,)"
                          R"("obstacles":[{"min_x":40,"min_y":20,"max_x":60,"max_y":80}]})";

TEST(PlanToursCli, ContractLengthPartialAndMalformed) {
  Dir dir;
  const std::string map = dir.Write("wall.json", kWorld);
  const std::string tours =
      dir.Write("t.jsonl",
                "{\"id\":0,\"start\":[10,50],\"goal\":[90,50],\"via\":[[50,90,5]]}\n"
                "\n"
                "{\"id\":1,\"start\":[10,50],\"goal\":[90,50],\"via\":[[20,90,0],[50,50,0]]}\n"
                "{\"id\":2,\"start\":[10,50]}\n"
                "{\"id\":3,\"start\":[10,50],\"goal\":[90,50],\"via\":[[20,90,-1]]}\n");
  const CliResult r = Dpnav(dir, {"plan-tours", "--map", map, "--tours", tours});
  ASSERT_EQ(r.exit_code, 0);
  ASSERT_EQ(r.lines.size(), 4u);
  const json& ok = r.lines[0];
  std::vector<std::string> keys;
  for (const auto& [k, v] : ok.items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"id", "status", "length", "path", "reached",
                                            "min_clearance", "time_us"}));
  EXPECT_EQ(ok["status"], "OK");
  EXPECT_NEAR(ok["length"].get<double>(), 2 * std::hypot(30.0, 30.0) + 2 * std::hypot(10.0, 5.0),
              1e-6);
  EXPECT_EQ(ok["reached"], 1);
  EXPECT_EQ(ok["min_clearance"], 0.0);  // Over the box's corners.
  EXPECT_EQ(ok["path"].front(), json::array({10.0, 50.0}));
  EXPECT_EQ(ok["path"].back(), json::array({90.0, 50.0}));

  const json& partial = r.lines[1];
  EXPECT_EQ(partial["status"], "NO_PATH");
  EXPECT_EQ(partial["reached"], 1);
  EXPECT_EQ(partial["path"].back(), json::array({20.0, 90.0}));
  EXPECT_TRUE(partial.contains("message"));

  EXPECT_EQ(r.lines[2]["status"], "INVALID_ARGUMENT");
  EXPECT_EQ(r.lines[3]["status"], "INVALID_ARGUMENT");
}

TEST(PlanToursCli, MinClearanceKeepsItsDistance) {
  Dir dir;
  const std::string map = dir.Write("wall.json", kWorld);
  const std::string tours =
      dir.Write("t.jsonl", "{\"id\":0,\"start\":[10,50],\"goal\":[90,50],\"via\":[[50,90,5]]}\n");
  const CliResult r =
      Dpnav(dir, {"plan-tours", "--map", map, "--tours", tours, "--min-clearance", "3"});
  ASSERT_EQ(r.exit_code, 0);
  ASSERT_EQ(r.lines.size(), 1u);
  EXPECT_EQ(r.lines[0]["status"], "OK");
  EXPECT_EQ(r.lines[0]["clearance_fallback"], false);
  EXPECT_EQ(r.lines[0]["fallbacks"], json::array());
  EXPECT_GE(r.lines[0]["min_clearance"].get<double>(), 3 - 1e-9);
  // Closed form: over the grown box's corners (37, 83) and (63, 83), then
  // the disc's lowest point (50, 85).
  EXPECT_NEAR(r.lines[0]["length"].get<double>(),
              2 * std::hypot(27.0, 33.0) + 2 * std::hypot(13.0, 2.0), 1e-6);
}

// A wall x in [48, 52] across a 100 x 60 plane with a gap y in [28, 32].
constexpr char kGapWorld[] = R"({"name":"gap","width":100,"height":60,"obstacles":[)"
                             R"({"min_x":48,"min_y":0,"max_x":52,"max_y":28},)"
                             R"({"min_x":48,"min_y":32,"max_x":52,"max_y":60}]})";

double GapWorldDistance(double x, double y) {
  double d = std::min({x, 100 - x, y, 60 - y});
  for (double lo : {0.0, 32.0}) {
    const double dx = std::max({48 - x, 0.0, x - 52}), dy = std::max({lo - y, 0.0, y - lo - 28});
    d = std::min(d, std::hypot(dx, dy));
  }
  return std::max(d, 0.0);
}

// The least distance of a free segment to the walls and the border: the
// border's at an end, a wall's at an end or at one of its corners.
double GapSegmentDistance(const std::vector<double>& a, const std::vector<double>& b) {
  double d = std::min(GapWorldDistance(a[0], a[1]), GapWorldDistance(b[0], b[1]));
  const double ex = b[0] - a[0], ey = b[1] - a[1], l2 = ex * ex + ey * ey;
  for (double qx : {48.0, 52.0}) {
    for (double qy : {0.0, 28.0, 32.0, 60.0}) {
      const double t =
          l2 > 0 ? std::clamp(((qx - a[0]) * ex + (qy - a[1]) * ey) / l2, 0.0, 1.0) : 0;
      d = std::min(d, std::hypot(a[0] + t * ex - qx, a[1] + t * ey - qy));
    }
  }
  return d;
}

TEST(PlanToursCli, MinClearanceReportsOnlyTheNarrowPassage) {
  Dir dir;
  const std::string map = dir.Write("gap.json", kGapWorld);
  const std::string tours = dir.Write(
      "t.jsonl", "{\"id\":0,\"start\":[20,30],\"goal\":[80,30],\"via\":[[30,50,3],[70,10,3]]}\n");
  const double c = 5;
  const CliResult r =
      Dpnav(dir, {"plan-tours", "--map", map, "--tours", tours, "--min-clearance", "5"});
  ASSERT_EQ(r.exit_code, 0);
  ASSERT_EQ(r.lines.size(), 1u);
  const json& line = r.lines[0];
  ASSERT_EQ(line["status"], "OK") << line.dump();
  EXPECT_EQ(line["reached"], 2);
  EXPECT_EQ(line["clearance_fallback"], true);
  ASSERT_GE(line["fallbacks"].size(), 1u);
  std::vector<std::vector<double>> path;
  for (const auto& p : line["path"]) path.push_back({p[0].get<double>(), p[1].get<double>()});
  // Each fallback's ends are path vertices; its clearance the least distance
  // of the stretch between them; everywhere else the path keeps c.
  std::vector<char> in_passage(path.size(), 0);
  size_t from_vertex = 0;
  for (const auto& f : line["fallbacks"]) {
    const std::vector<double> a = {f["from"][0].get<double>(), f["from"][1].get<double>()};
    const std::vector<double> b = {f["to"][0].get<double>(), f["to"][1].get<double>()};
    size_t i = from_vertex;
    while (i < path.size() && path[i] != a) ++i;
    size_t j = i;
    while (j < path.size() && path[j] != b) ++j;
    ASSERT_LT(j, path.size()) << f.dump();
    double least = 1e300;
    for (size_t v = i; v < j; ++v) {
      in_passage[v] = 1;
      least = std::min(least, GapSegmentDistance(path[v], path[v + 1]));
    }
    EXPECT_NEAR(f["clearance"].get<double>(), least, 1e-6);
    EXPECT_LT(f["clearance"].get<double>(), c);
    EXPECT_GT(a[0], 40);  // At the gap, not the whole tour.
    EXPECT_LT(b[0], 60);
    from_vertex = j;
  }
  for (size_t v = 0; v + 1 < path.size(); ++v) {
    if (in_passage[v]) continue;
    for (int k = 0; k <= 1000; ++k) {
      const double t = k / 1000.0;
      EXPECT_GE(GapWorldDistance(path[v][0] + (path[v + 1][0] - path[v][0]) * t,
                                 path[v][1] + (path[v + 1][1] - path[v][1]) * t),
                c - 1e-6);
    }
  }
}

TEST(PlanToursCli, MovingAiCoordinatesAreCellIndices) {
  Dir dir;
  const std::string tours = dir.Write("t.jsonl", "{\"id\":7,\"start\":[0,0],\"goal\":[0,0]}\n");
  const CliResult r = Dpnav(dir, {"plan-tours", "--map", kData + "/tiny.map", "--tours", tours});
  ASSERT_EQ(r.exit_code, 0);
  ASSERT_EQ(r.lines.size(), 1u);
  ASSERT_EQ(r.lines[0]["status"], "OK") << r.lines[0].dump();
  EXPECT_EQ(r.lines[0]["id"], 7);
  EXPECT_EQ(r.lines[0]["path"].front(), json::array({0.0, 0.0}));
}

TEST(PlanToursCli, BadFlagsExitTwo) {
  Dir dir;
  EXPECT_EQ(Dpnav(dir, {"plan-tours", "--tours", "x"}).exit_code, 2);
  EXPECT_EQ(
      Dpnav(dir, {"plan-tours", "--map", "m", "--tours", "t", "--min-clearance", "-1"}).exit_code,
      2);
  EXPECT_EQ(Dpnav(dir, {"plan-tours", "--map", "m", "--tours", "/nonexistent"}).exit_code, 1);
}

}  // namespace
}  // namespace dpnav
