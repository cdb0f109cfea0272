// Which obstacle corners lie where dp_plus looks for bends: an ObstacleView
// answers, per query, which corners lie in a triangle of three consecutive via
// points, near a path or inside a length ellipse, and whether a segment is
// free (with the obstacle that blocks it). The taut pull (dp_taut.h), the
// corner-graph search (dp_vis.h) and the corridor search (dp_corridor.h) ask
// it.
//
// An ObstacleView is built per query from the map's collision checker (rect
// worlds: its boxes; grids: its blocked cells); it is read-only after Focus()
// and used by one thread. EllipseBounds is pure.
#ifndef DPNAV_CORE_PLANNING_INTERNAL_OBSTACLE_VIEW_H_
#define DPNAV_CORE_PLANNING_INTERNAL_OBSTACLE_VIEW_H_

#include <cstdint>
#include <utility>
#include <vector>

#include "core/planning/collision.h"
#include "core/planning/geometry.h"

namespace dpnav::planning_internal {

// An obstacle corner where a shortest path may bend: its position and the
// quadrant (sx, sy) in which the obstacle lies beside it (the obstacle holds
// the points q + (sx * e, sy * f) for small e, f > 0).
struct Corner {
  Vec2 p;
  int8_t sx = 0;
  int8_t sy = 0;
};

class ObstacleView {
 public:
  explicit ObstacleView(const CollisionChecker& checker);

  // False for a checker kind the view does not know (then no taut steps).
  bool supported() const { return rect_ != nullptr || grid_ != nullptr; }

  // Rect worlds: keeps only the boxes that meet `region` (every later query
  // must lie inside it; until called, no box is kept). Grids: nothing to do.
  void Focus(const Box& region);

  // Appends to *out the corners of every obstacle whose open interior meets
  // the open triangle (a, b, c) and that lie in the closed triangle strictly
  // on b's side of the line a-c. Returns how many obstacles (boxes, or runs
  // of blocked grid cells) meet the triangle; 0 means its interior is free,
  // so the chord a-c is free whenever a-b and b-c are.
  int TriangleCorners(const Vec2& a, const Vec2& b, const Vec2& c, std::vector<Vec2>* out) const;

  // Appends the convex obstacle corners (box corners that are free points;
  // grid vertices with exactly one blocked cell around them) that lie within
  // `radius` of `path` and inside the ellipse |s - q| + |q - g| < `bound`
  // (s, g the path's ends): every bend of a path shorter than `bound` that
  // stays within `radius` of `path` is one of them.
  void CornersNearPath(const Polyline& path, double radius, double bound,
                       std::vector<Corner>* out) const;

  // Appends the convex obstacle corners inside the ellipse
  // |s - q| + |q - g| < `bound`: every bend of every path from s to g shorter
  // than `bound` is one of them. Rect worlds: only the focused boxes.
  void CornersInEllipse(const Vec2& s, const Vec2& g, double bound, std::vector<Corner>* out) const;

  // True when a sample point of a-b lies strictly inside a blocked grid cell
  // (then the segment is certainly not free; false says nothing). Grids
  // only; a few cell lookups instead of a full traversal.
  // With `blocker`, also the run of blocked cells holding that sample (its
  // open interior is blocked).
  bool SurelyBlocked(const Vec2& a, const Vec2& b, Box* blocker = nullptr) const;

  // Rect worlds: the index of a focused box whose open interior a-b enters,
  // or -1; and the test against one such box (the primitive the checker
  // uses). Grids: always -1 / false.
  int BlockingBox(const Vec2& a, const Vec2& b) const;
  bool is_rect() const { return rect_ != nullptr; }

  // The checker's answer. When it is no and `blocker` is given, an obstacle
  // box that the segment enters (rect worlds: the box; grids: a run of
  // blocked cells it passes through, when one is found) is written to
  // *blocker and *found set.
  bool SegmentFree(const Vec2& a, const Vec2& b, Box* blocker = nullptr,
                   bool* found = nullptr) const;
  bool is_grid() const { return grid_ != nullptr; }

 private:
  // The index range of the sorted boxes that may meet the slab [x0, x1].
  std::pair<size_t, size_t> BoxRange(double x0, double x1) const;
  int RectCorners(const Vec2 t[3], const Vec2& a, const Vec2& c, double side,
                  std::vector<Vec2>* out) const;
  int GridCorners(const Vec2 t[3], const Vec2& a, const Vec2& c, double side,
                  std::vector<Vec2>* out) const;

  void GridCornersNearPath(const Polyline& path, double radius, double bound,
                           std::vector<Corner>* out) const;
  void GridCornersInEllipse(const Vec2& s, const Vec2& g, double bound,
                            std::vector<Corner>* out) const;

  // The longer of the horizontal and vertical runs of blocked cells through
  // cell (i, j) (capped), shrunk a hair, in world coordinates.
  Box RunBox(int i, int j) const;

  const RectCollisionChecker* rect_ = nullptr;
  const GridCollisionChecker* grid_ = nullptr;
  std::vector<Box> boxes_;  // Rect worlds: the focused boxes, by min.x.
  double max_box_width_ = 0;
};

// The bounding box of the ellipse |p - s| + |p - g| < bound.
Box EllipseBounds(const Vec2& s, const Vec2& g, double bound);

}  // namespace dpnav::planning_internal

#endif  // DPNAV_CORE_PLANNING_INTERNAL_OBSTACLE_VIEW_H_
