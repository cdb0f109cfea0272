#include "client/cli_server/live_map_commands.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "client/cli/box_flag.h"
#include "client/cli/cli_util.h"
#include "client/cli/commands.h"
#include "nlohmann/json.hpp"

namespace dpnav::cli {
namespace {

const char* KindName(v1::WatchMapEvent::Kind kind) {
  switch (kind) {
    case v1::WatchMapEvent::KIND_WATCHING:
      return "watching";
    case v1::WatchMapEvent::KIND_NEW_VERSION:
      return "new_version";
    case v1::WatchMapEvent::KIND_EXPIRED:
      return "expired";
    case v1::WatchMapEvent::KIND_DELETED:
      return "deleted";
    default:
      return "unknown";
  }
}

nlohmann::ordered_json BoxesJson(const google::protobuf::RepeatedPtrField<v1::Rectangle>& boxes) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const v1::Rectangle& r : boxes) out.push_back({r.min_x(), r.min_y(), r.max_x(), r.max_y()});
  return out;
}

absl::StatusOr<std::vector<v1::Point>> ReadPathFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read ", path));
  std::vector<v1::Point> points;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const absl::string_view text = absl::StripAsciiWhitespace(line);
    if (text.empty() || text[0] == '#') continue;
    std::vector<absl::string_view> parts =
        absl::StrSplit(text, absl::ByAnyChar(", \t"), absl::SkipEmpty());
    double x = 0, y = 0;
    if (parts.size() != 2 || !absl::SimpleAtod(parts[0], &x) || !absl::SimpleAtod(parts[1], &y) ||
        !std::isfinite(x) || !std::isfinite(y)) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ":", number, ": want X,Y (two finite numbers)"));
    }
    v1::Point p;
    p.set_x(x);
    p.set_y(y);
    points.push_back(p);
  }
  if (points.empty()) return absl::InvalidArgumentError(absl::StrCat(path, ": no points"));
  return points;
}

}  // namespace

namespace {

// A --block/--clear box as the proto's rectangle.
absl::StatusOr<v1::Rectangle> ParseBoxRectangle(absl::string_view flag, absl::string_view text) {
  auto box = ParseBoxFlag(flag, text);
  if (!box.ok()) return box.status();
  v1::Rectangle r;
  r.set_min_x(box->min.x());
  r.set_min_y(box->min.y());
  r.set_max_x(box->max.x());
  r.set_max_y(box->max.y());
  return r;
}

}  // namespace

std::vector<FlagSpec> UpdateFlagSpecs() {
  return {{"map", "ID", "the map (or version) to change"},
          {"block", "X0,Y0,X1,Y1", "a box to block (repeatable)", true},
          {"clear", "X0,Y0,X1,Y1", "a box to clear (repeatable)", true},
          {"ttl", "SECONDS", "the version expires after this long (0: never)"}};
}

std::vector<FlagSpec> WatchFlagSpecs() {
  return {{"map", "ID", "the map to watch"},
          {"count", "N", "stop after N events after the first (0: never)"},
          {"for-ms", "MS", "stop after this long (default: one day)"}};
}

std::vector<FlagSpec> ValidateFlagSpecs() {
  return {{"map", "ID", "the map (or version) to check against"},
          {"path", "FILE", "one X,Y point per line"},
          {"robot-radius", "R", "check for this robot radius instead of the map's"}};
}

int RunUpdate(Client& client, const ParsedFlags& flags, const std::vector<std::string>&) {
  const std::string label = "dpnav update";
  auto map = flags.GetRequired("map");
  if (!map.ok()) return PrintError(label, map.status().message(), kExitUsage);
  v1::UpdateMapRequest request;
  request.set_map_id(*map);
  for (const std::string& b : flags.GetAll("block")) {
    auto box = ParseBoxRectangle("block", b);
    if (!box.ok()) return PrintError(label, box.status().message(), kExitUsage);
    *request.add_block() = *box;
  }
  for (const std::string& c : flags.GetAll("clear")) {
    auto box = ParseBoxRectangle("clear", c);
    if (!box.ok()) return PrintError(label, box.status().message(), kExitUsage);
    *request.add_clear() = *box;
  }
  if (request.block_size() + request.clear_size() == 0) {
    return PrintError(label, "give at least one --block or --clear box", kExitUsage);
  }
  auto ttl = flags.GetDouble("ttl", 0);
  if (!ttl.ok()) return PrintError(label, ttl.status().message(), kExitUsage);
  if (!std::isfinite(*ttl) || *ttl < 0) return PrintError(label, "--ttl must be >= 0", kExitUsage);
  request.set_ttl_seconds(*ttl);
  auto live = LiveMapClient::Create(client.options());
  if (!live.ok()) return PrintError(label, live.status(), kExitUsage);
  auto response = (*live)->UpdateMap(request);
  if (!response.ok()) return PrintError(label, response.status(), kExitError);
  std::printf("%s\n", response->map_id().c_str());
  return kExitOk;
}

int RunWatch(Client& client, const ParsedFlags& flags, const std::vector<std::string>&) {
  const std::string label = "dpnav watch";
  auto map = flags.GetRequired("map");
  if (!map.ok()) return PrintError(label, map.status().message(), kExitUsage);
  auto count = flags.GetInt("count", 0);
  if (!count.ok() || *count < 0) return PrintError(label, "--count must be >= 0", kExitUsage);
  auto for_ms = flags.GetInt("for-ms", int64_t{86400} * 1000);
  if (!for_ms.ok() || *for_ms < 1) return PrintError(label, "--for-ms must be >= 1", kExitUsage);
  auto live = LiveMapClient::Create(client.options());
  if (!live.ok()) return PrintError(label, live.status(), kExitUsage);
  int64_t seen = 0;
  const absl::Status s = (*live)->WatchMap(
      *map,
      [&](const v1::WatchMapEvent& e) {
        nlohmann::ordered_json j;
        j["kind"] = KindName(e.kind());
        j["map_id"] = e.map_id();
        j["watched_id"] = e.watched_id();
        if (e.has_info()) {
          j["parent_id"] = e.info().parent_id();
          j["base_id"] = e.info().base_id();
          j["version"] = e.info().version();
          j["blocked"] = BoxesJson(e.info().blocked());
          j["cleared"] = BoxesJson(e.info().cleared());
          j["expires_unix_ms"] = e.info().expires_unix_ms();
        }
        j["unix_ms"] = e.unix_ms();
        WriteJsonLine(stdout, j);
        std::fflush(stdout);
        if (e.kind() == v1::WatchMapEvent::KIND_WATCHING) return true;
        return *count == 0 || ++seen < *count;
      },
      absl::Milliseconds(*for_ms));
  if (s.ok() || absl::IsDeadlineExceeded(s)) return kExitOk;
  return PrintError(label, s, kExitError);
}

int RunValidate(Client& client, const ParsedFlags& flags, const std::vector<std::string>&) {
  const std::string label = "dpnav validate";
  auto map = flags.GetRequired("map");
  if (!map.ok()) return PrintError(label, map.status().message(), kExitUsage);
  auto file = flags.GetRequired("path");
  if (!file.ok()) return PrintError(label, file.status().message(), kExitUsage);
  auto points = ReadPathFile(*file);
  if (!points.ok()) return PrintError(label, points.status(), kExitUsage);
  v1::ValidatePathRequest request;
  request.set_map_id(*map);
  for (const v1::Point& p : *points) *request.add_path() = p;
  if (flags.Has("robot-radius")) {
    auto r = flags.GetDouble("robot-radius", 0);
    if (!r.ok() || *r < 0) return PrintError(label, "--robot-radius must be >= 0", kExitUsage);
    request.set_robot_radius(*r);
  }
  auto response = client.ValidatePath(request);
  if (!response.ok()) return PrintError(label, response.status(), kExitError);
  nlohmann::ordered_json j;
  j["map_id"] = *map;
  j["valid"] = response->valid();
  j["first_invalid_index"] = response->first_invalid_index();
  j["first_invalid_element"] =
      response->first_invalid_element() == v1::ValidatePathResponse::INVALID_ELEMENT_POINT ? "point"
      : response->first_invalid_element() == v1::ValidatePathResponse::INVALID_ELEMENT_SEGMENT
          ? "segment"
          : "none";
  j["length"] = response->length();
  j["message"] = response->message();
  WriteJsonLine(stdout, j);
  return response->valid() ? kExitOk : kExitError;
}

}  // namespace dpnav::cli
