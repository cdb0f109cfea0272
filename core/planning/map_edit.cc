#include "core/planning/map_edit.h"

#include <algorithm>
#include <cmath>
#include <variant>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"

namespace dpnav {
namespace {

bool Finite(const Box& b) {
  return std::isfinite(b.min.x()) && std::isfinite(b.min.y()) && std::isfinite(b.max.x()) &&
         std::isfinite(b.max.y());
}

// Closed boxes meet (share at least a point).
bool MeetClosed(const Box& a, const Box& b) {
  return a.min.x() <= b.max.x() && b.min.x() <= a.max.x() && a.min.y() <= b.max.y() &&
         b.min.y() <= a.max.y();
}

absl::Status CheckBox(const Box& box, const Box& bounds, const char* what, size_t index) {
  if (!Finite(box)) {
    return absl::InvalidArgumentError(absl::StrFormat("%s box %d is not finite", what, index));
  }
  if (!(box.min.x() < box.max.x()) || !(box.min.y() < box.max.y())) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s box %d is empty: it needs x0 < x1 and y0 < y1 (got %g,%g,%g,%g)", what,
                        index, box.min.x(), box.min.y(), box.max.x(), box.max.y()));
  }
  // Open interiors must meet the map's extent: a box only touching its border
  // changes nothing and is most likely a coordinate mistake.
  if (!(box.min.x() < bounds.max.x() && bounds.min.x() < box.max.x() &&
        box.min.y() < bounds.max.y() && bounds.min.y() < box.max.y())) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s box %d (%g,%g,%g,%g) does not meet the map [%g,%g]x[%g,%g]", what,
                        index, box.min.x(), box.min.y(), box.max.x(), box.max.y(), bounds.min.x(),
                        bounds.max.x(), bounds.min.y(), bounds.max.y()));
  }
  return absl::OkStatus();
}

Box Intersect(const Box& a, const Box& b) {
  return Box{Vec2(std::max(a.min.x(), b.min.x()), std::max(a.min.y(), b.min.y())),
             Vec2(std::min(a.max.x(), b.max.x()), std::min(a.max.y(), b.max.y()))};
}

absl::StatusOr<Map> EditRectWorld(RectWorld world, const MapEdit& edit) {
  const Box bounds{world.origin, world.origin + Vec2(world.width, world.height)};
  for (const Box& c : edit.clear) {
    std::vector<Box> next;
    next.reserve(world.obstacles.size() + 4);
    for (const Box& o : world.obstacles) {
      SubtractBox(o, c, &next);
      if (next.size() > kMaxObstacles) {
        return absl::ResourceExhaustedError(
            absl::StrFormat("the edited map would have more than %d obstacles", kMaxObstacles));
      }
    }
    world.obstacles = std::move(next);
  }
  for (const Box& b : edit.block) {
    world.obstacles.push_back(Intersect(b, bounds));
  }
  if (world.obstacles.size() > kMaxObstacles) {
    return absl::ResourceExhaustedError(
        absl::StrFormat("the edited map would have more than %d obstacles", kMaxObstacles));
  }
  return Map(std::move(world));
}

Map EditGrid(OccupancyGrid grid, const MapEdit& edit) {
  auto fill = [&grid](const Box& box, uint8_t value) {
    const CellRange r = CellsOverlapping(grid, box);
    for (int j = r.j0; j < r.j1; ++j) {
      std::fill_n(grid.blocked.begin() + static_cast<size_t>(j) * grid.width + r.i0, r.i1 - r.i0,
                  value);
    }
  };
  for (const Box& c : edit.clear) fill(c, 0);
  for (const Box& b : edit.block) fill(b, 1);
  return Map(std::move(grid));
}

}  // namespace

void SubtractBox(const Box& o, const Box& c, std::vector<Box>* out) {
  if (!MeetClosed(o, c)) {
    out->push_back(o);
    return;
  }
  // Left and right of the box take the obstacle's full height; below and
  // above take the x range the box and the obstacle share. Each piece is a
  // closure, so a piece is kept only where the obstacle reaches strictly past
  // the box's side.
  if (o.min.x() < c.min.x()) {
    out->push_back(Box{o.min, Vec2(std::min(o.max.x(), c.min.x()), o.max.y())});
  }
  if (c.max.x() < o.max.x()) {
    out->push_back(Box{Vec2(std::max(o.min.x(), c.max.x()), o.min.y()), o.max});
  }
  const double x0 = std::max(o.min.x(), c.min.x());
  const double x1 = std::min(o.max.x(), c.max.x());
  if (o.min.y() < c.min.y()) {
    out->push_back(Box{Vec2(x0, o.min.y()), Vec2(x1, std::min(o.max.y(), c.min.y()))});
  }
  if (c.max.y() < o.max.y()) {
    out->push_back(Box{Vec2(x0, std::max(o.min.y(), c.max.y())), Vec2(x1, o.max.y())});
  }
}

CellRange CellsOverlapping(const OccupancyGrid& grid, const Box& box) {
  const double r = grid.resolution;
  // Cell i's open interval (ox + i r, ox + (i + 1) r) meets (x0, x1) exactly
  // when (x0 - ox) / r - 1 < i < (x1 - ox) / r.
  auto lo = [r](double v, double origin) {
    return static_cast<int64_t>(std::floor((v - origin) / r));
  };
  auto hi = [r](double v, double origin) {
    return static_cast<int64_t>(std::ceil((v - origin) / r));
  };
  auto clamp = [](int64_t v, int n) { return static_cast<int>(std::clamp<int64_t>(v, 0, n)); };
  CellRange range;
  range.i0 = clamp(lo(box.min.x(), grid.origin.x()), grid.width);
  range.i1 = clamp(hi(box.max.x(), grid.origin.x()), grid.width);
  range.j0 = clamp(lo(box.min.y(), grid.origin.y()), grid.height);
  range.j1 = clamp(hi(box.max.y(), grid.origin.y()), grid.height);
  return range;
}

absl::Status ValidateMapEdit(const Map& map, const MapEdit& edit) {
  if (edit.block.size() + edit.clear.size() > kMaxEditBoxes) {
    return absl::ResourceExhaustedError(absl::StrFormat("an edit holds at most %d boxes (got %d)",
                                                        kMaxEditBoxes,
                                                        edit.block.size() + edit.clear.size()));
  }
  const Box bounds = MapBounds(map);
  for (size_t i = 0; i < edit.block.size(); ++i) {
    if (absl::Status s = CheckBox(edit.block[i], bounds, "block", i); !s.ok()) return s;
  }
  for (size_t i = 0; i < edit.clear.size(); ++i) {
    if (absl::Status s = CheckBox(edit.clear[i], bounds, "clear", i); !s.ok()) return s;
  }
  return absl::OkStatus();
}

absl::StatusOr<Map> ApplyMapEdit(const Map& map, const MapEdit& edit) {
  if (absl::Status s = ValidateMapEdit(map, edit); !s.ok()) return s;
  if (const auto* world = std::get_if<RectWorld>(&map)) return EditRectWorld(*world, edit);
  return EditGrid(std::get<OccupancyGrid>(map), edit);
}

}  // namespace dpnav
