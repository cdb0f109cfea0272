// The one definition of "free" in dpnav: every planner, the DP refinement, the
// path validator and the tests' brute-force checker agree with this file.
//
// The blocked set is the union of the closed obstacles and the outside of the
// map. A point is free when it lies in the map's closed bounds and not in the
// interior of that union, and is not a pinch (a point where the union's
// pieces touch only diagonally: two boxes, or two blocked cells, meeting at a
// corner). A segment is free when all its points are: it may touch and slide
// along the union's boundary, but not run along a seam (the shared edge of
// two touching boxes, or an edge of a box flush with the map's border) nor
// pass through a pinch. Obstacles that touch therefore form one wall, on
// rectangle worlds exactly as on grids (where the union is that of the closed
// blocked cells).
//
// Checkers are immutable after construction and safe to share across threads.
#ifndef DPNAV_CORE_PLANNING_COLLISION_H_
#define DPNAV_CORE_PLANNING_COLLISION_H_

#include <functional>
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
// query costs what lies near the segment. The union's interior is the open
// boxes plus the seams (maximal open pieces of box edges covered on both
// sides, the map's outside included) plus corners covered on all four sides;
// seams and blocked corners (those and the pinches) are found once at
// construction and indexed in the same buckets as the boxes.
class RectCollisionChecker final : public CollisionChecker {
 public:
  explicit RectCollisionChecker(const RectWorld& world);

  bool PointFree(const Vec2& p) const override;
  bool SegmentFree(const Vec2& a, const Vec2& b) const override;
  size_t BytesHeld() const override;

  const std::vector<Box>& obstacles() const { return obstacles_; }
  // Seams as degenerate boxes (min.x == max.x: vertical, x = min.x and
  // min.y < y < max.y; else horizontal), relatively open.
  const std::vector<Box>& seams() const { return seams_; }
  // Box corners that are not free: pinches and corners inside the union.
  const std::vector<Vec2>& blocked_corners() const { return blocked_corners_; }

 private:
  struct Buckets {
    std::vector<uint32_t> start;  // CSR: nx*ny + 1 offsets.
    std::vector<uint32_t> items;
  };
  // Every bucket the closed box [lo, hi] (grown by `margin` buckets) meets.
  void ForBuckets(const Vec2& lo, const Vec2& hi, double margin,
                  const std::function<void(size_t)>& f) const;
  Buckets Index(const std::vector<Box>& boxes, double margin) const;
  void FindSeamsAndCorners();
  // Bits of the quadrants around p (0 = +x+y, 1 = -x+y, 2 = -x-y, 3 = +x-y)
  // that some box or the map's outside covers near p.
  uint8_t CoveredQuadrants(const Vec2& p, const Box (&outside)[4]) const;
  bool MeetsFeature(const Vec2& a, const Vec2& b, uint32_t feature) const;

  std::vector<Box> obstacles_;
  std::vector<Box> seams_;
  std::vector<Vec2> blocked_corners_;
  Vec2 origin_{0, 0};  // Buckets count from the map's lower left corner.
  int nx_ = 1, ny_ = 1;
  double bucket_w_ = 1, bucket_h_ = 1;
  Buckets boxes_;
  // Seams first (ids 0 .. seams_.size() - 1), then blocked corners.
  Buckets features_;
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
