#include "client/cli_server/render_remote.h"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "client/cli/cli_util.h"
#include "client/cli/commands.h"
#include "client/cli_server/connection_flags.h"
#include "client/cli_server/plan_order_flags.h"

namespace dpnav::cli {
namespace {

constexpr absl::string_view kLabel = "--server render";  // PrintError adds "dpnav ".

// A non-negative integer flag no larger than `max` (0 when absent).
absl::StatusOr<uint32_t> GetCount(const ParsedFlags& flags, absl::string_view name, int64_t max) {
  auto v = flags.GetInt(name, 0);
  if (!v.ok()) return v.status();
  if (*v < 0 || *v > max) {
    return absl::InvalidArgumentError(absl::StrCat("--", name, " must be in 0..", max));
  }
  return static_cast<uint32_t>(*v);
}

}  // namespace

std::vector<FlagSpec> RemoteRenderFlagSpecs() {
  return {
      {"map-id", "ID", "the map id (from `register`); --map ID works too"},
      {"map", "ID", "same as --map-id"},
      {"from", "X,Y", "start, in world coordinates"},
      {"to", "X,Y", "goal"},
      {"planner", "P[,P]",
       "planners drawn after the skeleton path: dp_plus, dp, visibility (default dp,dp_plus)"},
      {"out", "FILE", "the picture: .svg or .png (the server converts; needs its rsvg-convert)"},
      {"window", "W", "DP window (odd; 0: default)"},
      {"cell", "C", "DP cell size (0: default)"},
      {"max-iterations", "N", "DP iteration limit (0: default)"},
      {"robot-radius", "R", "plan and draw for this robot radius instead of the map's"},
      {"iterations", "", "draw the paper's DP iterations from the skeleton path"},
      {"iterations-drawn", "N", "draw at most N of them (default 40, at most 200)"},
      {"no-skeleton", "", "do not draw the skeleton graph"},
      {"no-vertices", "", "draw the skeleton's arcs but not its vertices"},
      {"size", "PX", "longer side of the map area in pixels (default 1000, 16..4096)"},
      {"y-down", "", "draw y down (MovingAI maps: as the file)"},
      {"units", "U", "length unit in the legend (mm, m, cells)"},
      {"title", "TEXT", "the picture's title (default: the map's name)"},
      {"via", "X,Y[,R]",
       "a waypoint (R: allowed deviation; X,Y,RX,RY an ellipse); the tour through them is drawn "
       "last; repeatable",
       true},
      {"turning-radius", "R", "draw the last path's arcs of radius R (its driven curve)"},
      {"start-heading", "DEG", "the heading at the start, degrees (with --turning-radius)"},
      {"goal-heading", "DEG", "the heading at the goal, degrees (with --turning-radius)"},
      {"show-clearance", "", "mark the last path's least-clearance point"},
      {"min-clearance", "C",
       "plan the drawn planners' paths keeping C off obstacles where the map allows; narrower "
       "passages drawn as a band"},
      {"clearance-weight", "W",
       "plan them with the clearance/length dial W in [0, 1] (W times the skeleton route's "
       "greatest clearance); not with --min-clearance"},
  };
}

namespace {

// --planner P[,P...] into the request.
absl::Status AddPlanners(const ParsedFlags& flags, v1::RenderPathRequest* request) {
  auto planners = flags.Get("planner");
  if (!planners) return absl::OkStatus();
  for (absl::string_view name : absl::StrSplit(*planners, ',', absl::SkipEmpty())) {
    auto p = PlannerFromName(std::string(name));
    if (!p.ok()) return p.status();
    request->add_planners(*p);
  }
  if (request->planners_size() == 0)
    return absl::InvalidArgumentError("--planner: no planner named");
  return absl::OkStatus();
}

// The DP and picture numbers: window, iterations, size, cell, robot radius.
absl::Status AddNumbers(const ParsedFlags& flags, v1::RenderPathRequest* request) {
  auto window = GetCount(flags, "window", 1000001);
  if (!window.ok()) return window.status();
  request->set_window(*window);
  auto iterations = GetCount(flags, "max-iterations", 1000000000);
  if (!iterations.ok()) return iterations.status();
  request->set_max_iterations(*iterations);
  auto drawn = GetCount(flags, "iterations-drawn", 1000000);
  if (!drawn.ok()) return drawn.status();
  request->set_iterations_drawn(*drawn);
  auto size = GetCount(flags, "size", 1000000);
  if (!size.ok()) return size.status();
  request->set_size_px(*size);
  auto cell = flags.GetDouble("cell", 0);
  if (!cell.ok()) return cell.status();
  if (!(*cell >= 0)) return absl::InvalidArgumentError("--cell must be >= 0");
  request->set_cell_size(*cell);
  if (flags.Has("robot-radius")) {
    auto radius = flags.GetDouble("robot-radius", 0);
    if (!radius.ok()) return radius.status();
    if (!(*radius >= 0)) return absl::InvalidArgumentError("--robot-radius must be >= 0");
    request->set_robot_radius(*radius);
  }
  return absl::OkStatus();
}

// The request the flags describe, and in *out the file to write; every
// error is a usage error.
absl::Status BuildRequest(const ParsedFlags& flags, v1::RenderPathRequest* request,
                          std::string* out) {
  if (flags.Has("map-id") && flags.Has("map")) {
    return absl::InvalidArgumentError("give --map-id or --map, not both");
  }
  auto map = flags.GetRequired(flags.Has("map") ? "map" : "map-id");
  if (!map.ok()) return map.status();
  request->set_map_id(*map);
  for (const char* name : {"from", "to"}) {
    auto text = flags.GetRequired(name);
    if (!text.ok()) return text.status();
    auto p = ParsePointFlag(name, *text);
    if (!p.ok()) return p.status();
    *(name[0] == 'f' ? request->mutable_start() : request->mutable_goal()) = *p;
  }
  auto out_flag = flags.GetRequired("out");
  if (!out_flag.ok()) return out_flag.status();
  *out = *out_flag;
  if (absl::EndsWithIgnoreCase(*out, ".png")) {
    request->set_format(v1::IMAGE_FORMAT_PNG);
  } else if (absl::EndsWithIgnoreCase(*out, ".svg")) {
    request->set_format(v1::IMAGE_FORMAT_SVG);
  } else {
    return absl::InvalidArgumentError(absl::StrCat("--out '", *out, "' must end in .svg or .png"));
  }
  if (absl::Status s = AddPlanners(flags, request); !s.ok()) return s;
  if (absl::Status s = AddNumbers(flags, request); !s.ok()) return s;
  if (absl::Status s = AddRenderOrderFlags(flags, request); !s.ok()) return s;
  request->set_show_iterations(flags.Has("iterations"));
  if (flags.Has("no-skeleton")) request->set_show_skeleton(false);
  if (flags.Has("no-vertices")) request->set_show_vertices(false);
  request->set_y_down(flags.Has("y-down"));
  request->set_units(flags.Get("units").value_or(""));
  request->set_title(flags.Get("title").value_or(""));
  return absl::OkStatus();
}

// The JSON line about the picture and its paths.
nlohmann::ordered_json RenderInfo(const v1::RenderPathRequest& request, const std::string& out,
                                  const v1::RenderPathResponse& response) {
  nlohmann::ordered_json info;
  info["map_id"] = request.map_id();
  info["out"] = out;
  info["content_type"] = response.content_type();
  info["bytes"] = response.image().size();
  nlohmann::ordered_json paths = nlohmann::ordered_json::array();
  for (const v1::RenderedPath& p : response.paths()) {
    nlohmann::ordered_json j;
    j["label"] = p.label();
    j["status"] = OutcomeName(p.outcome());
    if (p.outcome() == v1::OUTCOME_OK) {
      j["length"] = p.length();
      j["points"] = p.points();
      if (request.min_clearance() > 0 || request.clearance_weight() > 0) {
        j["clearance_target"] = p.clearance_target();
        j["min_clearance"] = p.min_clearance();
        j["clearance_fallbacks"] = p.clearance_fallbacks();
      }
    } else {
      j["message"] = p.message();
    }
    paths.push_back(std::move(j));
  }
  info["paths"] = std::move(paths);
  if (response.iteration_lengths_size() > 0) {
    info["iteration_lengths"] = std::vector<double>(response.iteration_lengths().begin(),
                                                    response.iteration_lengths().end());
  }
  info["render_us"] = response.render_us();
  return info;
}

}  // namespace

int RunRemoteRender(Client& client, const ParsedFlags& flags, const std::vector<std::string>&) {
  v1::RenderPathRequest request;
  std::string out;
  if (absl::Status s = BuildRequest(flags, &request, &out); !s.ok()) {
    return PrintError(kLabel, s.message(), kExitUsage);
  }
  auto response = client.RenderPath(request);
  if (!response.ok()) return PrintError(kLabel, response.status(), kExitError);
  if (absl::Status s = WriteFileBytes(out, response->image()); !s.ok()) {
    return PrintError(kLabel, s, kExitError);
  }
  WriteJsonLine(stdout, RenderInfo(request, out, *response));
  std::fflush(stdout);
  if (std::ferror(stdout)) return PrintError(kLabel, "error writing stdout", kExitError);
  return kExitOk;
}

}  // namespace dpnav::cli
