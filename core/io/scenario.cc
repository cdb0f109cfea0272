#include "core/io/scenario.h"

#include <cmath>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/planning/status_macros.h"

namespace dpnav {
namespace {

absl::Status LineError(absl::string_view file, int line, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat(file, " line ", line, ": ", what));
}

// A finite double, or an error naming the field.
absl::StatusOr<double> Number(absl::string_view file, int line, absl::string_view field,
                              absl::string_view text) {
  double v = 0;
  if (!absl::SimpleAtod(text, &v)) {
    return LineError(file, line, absl::StrCat(field, " '", text, "' is not a number"));
  }
  if (!std::isfinite(v)) {
    return LineError(file, line, absl::StrCat(field, " '", text, "' is not finite"));
  }
  return v;
}

// Calls fn(line_number, line) for each line without '\n' / trailing '\r'.
template <typename Fn>
absl::Status ForEachLine(absl::string_view text, Fn fn) {
  size_t pos = 0;
  int number = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == absl::string_view::npos) end = text.size();
    absl::string_view l = text.substr(pos, end - pos);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    pos = end + 1;
    DPNAV_RETURN_IF_ERROR(fn(++number, l));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::vector<ScenarioQuery>> ParseScenario(absl::string_view text) {
  if (text.size() > kMaxScenarioBytes) {
    return absl::ResourceExhaustedError(
        absl::StrCat("scenario: ", text.size(), " bytes exceed the limit of ", kMaxScenarioBytes));
  }
  constexpr absl::string_view kFile = "scenario";
  std::vector<ScenarioQuery> out;
  bool first = true;
  const absl::Status st = ForEachLine(text, [&](int n, absl::string_view line) -> absl::Status {
    std::vector<absl::string_view> f =
        absl::StrSplit(line, absl::ByAnyChar(" \t\v\f"), absl::SkipEmpty());
    if (f.empty()) return absl::OkStatus();
    const bool was_first = first;
    first = false;
    if (f[0] == "version") {
      if (!was_first) return LineError(kFile, n, "'version' is only allowed on the first line");
      double v = 0;
      if (f.size() != 2 || !absl::SimpleAtod(f[1], &v) || v != 1.0) {
        return LineError(kFile, n, "expected 'version 1'");
      }
      return absl::OkStatus();
    }
    if (f.size() != 9) {
      return LineError(kFile, n,
                       absl::StrCat("expected 9 fields (bucket map width height sx sy gx gy "
                                    "optimal), got ",
                                    f.size()));
    }
    ScenarioQuery q;
    if (!absl::SimpleAtoi(f[0], &q.bucket)) {
      return LineError(kFile, n, absl::StrCat("bucket '", f[0], "' is not an integer"));
    }
    q.map = std::string(f[1]);
    DPNAV_ASSIGN_OR_RETURN(q.map_width, Number(kFile, n, "map width", f[2]));
    DPNAV_ASSIGN_OR_RETURN(q.map_height, Number(kFile, n, "map height", f[3]));
    DPNAV_ASSIGN_OR_RETURN(double sx, Number(kFile, n, "sx", f[4]));
    DPNAV_ASSIGN_OR_RETURN(double sy, Number(kFile, n, "sy", f[5]));
    DPNAV_ASSIGN_OR_RETURN(double gx, Number(kFile, n, "gx", f[6]));
    DPNAV_ASSIGN_OR_RETURN(double gy, Number(kFile, n, "gy", f[7]));
    DPNAV_ASSIGN_OR_RETURN(q.optimal, Number(kFile, n, "optimal", f[8]));
    q.start = Vec2(sx, sy);
    q.goal = Vec2(gx, gy);
    out.push_back(std::move(q));
    return absl::OkStatus();
  });
  if (!st.ok()) return st;
  return out;
}

absl::StatusOr<std::vector<ScenarioQuery>> ReadScenarioFile(const std::string& path) {
  DPNAV_ASSIGN_OR_RETURN(std::string text, ReadFileWithLimit(path, kMaxScenarioBytes));
  auto r = ParseScenario(text);
  if (!r.ok())
    return absl::Status(r.status().code(), absl::StrCat(path, ": ", r.status().message()));
  return r;
}

absl::StatusOr<std::vector<OptimalEntry>> ParseOptimalCsv(absl::string_view text) {
  if (text.size() > kMaxScenarioBytes) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "optimal.csv: ", text.size(), " bytes exceed the limit of ", kMaxScenarioBytes));
  }
  constexpr absl::string_view kFile = "optimal.csv";
  std::vector<OptimalEntry> out;
  bool header = false;
  const absl::Status st = ForEachLine(text, [&](int n, absl::string_view line) -> absl::Status {
    line = absl::StripAsciiWhitespace(line);
    if (line.empty()) return absl::OkStatus();
    if (!header) {
      if (line != "sx,sy,gx,gy,euclidean_optimal") {
        return LineError(kFile, n, "expected the header 'sx,sy,gx,gy,euclidean_optimal'");
      }
      header = true;
      return absl::OkStatus();
    }
    std::vector<absl::string_view> f = absl::StrSplit(line, ',');
    if (f.size() != 5) {
      return LineError(kFile, n, absl::StrCat("expected 5 fields, got ", f.size()));
    }
    double v[5];
    static constexpr const char* kNames[5] = {"sx", "sy", "gx", "gy", "euclidean_optimal"};
    for (int k = 0; k < 5; ++k) {
      DPNAV_ASSIGN_OR_RETURN(v[k], Number(kFile, n, kNames[k], absl::StripAsciiWhitespace(f[k])));
    }
    out.push_back(OptimalEntry{Vec2(v[0], v[1]), Vec2(v[2], v[3]), v[4]});
    return absl::OkStatus();
  });
  if (!st.ok()) return st;
  if (!header) return absl::InvalidArgumentError("optimal.csv: empty (no header)");
  return out;
}

absl::StatusOr<std::vector<OptimalEntry>> ReadOptimalCsv(const std::string& path) {
  DPNAV_ASSIGN_OR_RETURN(std::string text, ReadFileWithLimit(path, kMaxScenarioBytes));
  auto r = ParseOptimalCsv(text);
  if (!r.ok())
    return absl::Status(r.status().code(), absl::StrCat(path, ": ", r.status().message()));
  return r;
}

std::pair<Vec2, Vec2> QueryPoints(MapFormat format, const ScenarioQuery& query) {
  if (format == MapFormat::kMovingAi) {
    const Vec2 half(0.5, 0.5);
    return {query.start + half, query.goal + half};
  }
  return {query.start, query.goal};
}

}  // namespace dpnav
