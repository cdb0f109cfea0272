// The one definition of "free" in dpnav: every planner, the DP refinement, the
// path validator and the tests' brute-force checker agree with this file.
//
// A point is free when it lies in the map's closed bounds and not in the open
// interior of an obstacle. A segment is free when it stays in the bounds and
// no part of positive length enters an obstacle's open interior (touching and
// sliding along boundaries is allowed). On grids the obstacle is the union of
// the closed blocked cells (the map's outside counts as blocked), so a segment
// may not run between two blocked cells that share an edge, and no free point
// or segment may touch a vertex where two blocked cells meet only diagonally.
//
// Checkers are immutable after construction and safe to share across threads.
#ifndef DPNAV_CORE_PLANNING_COLLISION_H_
#define DPNAV_CORE_PLANNING_COLLISION_H_

#include <memory>
#include <vector>

#include "core/planning/geometry.h"
#include "core/planning/map.h"

namespace dpnav {

class CollisionChecker {
 public:
  virtual ~CollisionChecker() = default;

  const Box& bounds() const { return bounds_; }
  bool Inside(const Vec2& p) const { return IsFinite(p) && bounds_.ContainsClosed(p); }

  virtual bool PointFree(const Vec2& p) const = 0;
  virtual bool SegmentFree(const Vec2& a, const Vec2& b) const = 0;

  // Every segment of `path` free (a single point: that point free).
  bool PathFree(const Polyline& path) const;
  // Index of the first segment of `path` that is not free, or -1.
  int FirstBlockedSegment(const Polyline& path) const;

  // Bytes held by the checker's index.
  virtual size_t BytesHeld() const = 0;

 protected:
  explicit CollisionChecker(Box bounds) : bounds_(bounds) {}

 private:
  Box bounds_;
};

// Exact test for rectangle worlds, accelerated by a uniform bucket grid so a
// query costs what lies near the segment.
class RectCollisionChecker final : public CollisionChecker {
 public:
  explicit RectCollisionChecker(const RectWorld& world);

  bool PointFree(const Vec2& p) const override;
  bool SegmentFree(const Vec2& a, const Vec2& b) const override;
  size_t BytesHeld() const override;

  const std::vector<Box>& obstacles() const { return obstacles_; }

 private:
  std::vector<Box> obstacles_;
  int nx_ = 1, ny_ = 1;
  double bucket_w_ = 1, bucket_h_ = 1;
  std::vector<uint32_t> bucket_start_;  // CSR: nx*ny + 1 offsets.
  std::vector<uint32_t> bucket_items_;
};

// Exact test for occupancy grids by walking the cells the segment crosses.
class GridCollisionChecker final : public CollisionChecker {
 public:
  explicit GridCollisionChecker(const OccupancyGrid& grid);

  bool PointFree(const Vec2& p) const override;
  bool SegmentFree(const Vec2& a, const Vec2& b) const override;
  size_t BytesHeld() const override;

  const OccupancyGrid& grid() const { return grid_; }

 private:
  // In cell units (u = (p - origin) / resolution).
  bool PointFreeCells(double u, double v) const;
  bool VertexFree(int i, int j) const;
  bool Blocked(int i, int j) const { return grid_.Blocked(i, j); }

  OccupancyGrid grid_;
};

std::unique_ptr<CollisionChecker> MakeCollisionChecker(const Map& map);

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_COLLISION_H_
