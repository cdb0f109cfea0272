// Zhang-Suen thinning of a binary raster into a one-pixel-wide skeleton
// (paper III.1, Fig. 3).
//
// Variant: the original two-sub-iteration parallel algorithm of Zhang & Suen
// (CACM 1984): in sub-iteration 1 a foreground pixel P1 with neighbours
// P2..P9 (N, NE, E, SE, S, SW, W, NW) is marked when 2 <= B <= 6, A = 1,
// P2*P4*P6 = 0 and P4*P6*P8 = 0; sub-iteration 2 uses P2*P4*P8 = 0 and
// P2*P6*P8 = 0 (B = foreground neighbours, A = 0->1 transitions around the
// ring). Connectivity: 8-connected foreground, 4-connected background.
// Additions, all about topology and width:
// - Marked pixels are deleted one by one in raster order, each re-checked to
//   be 8-simple on the current image (its deletion keeps the topology). The
//   result is exactly that of full-image sub-iterations done this way (the
//   tests compare against such a reference). This only refuses
//   the deletions where parallel Zhang-Suen breaks topology (it erases 2 x 2
//   blocks entirely), so no component ever vanishes, splits or gains a hole.
// - A final clean-up deletes every remaining 8-simple pixel that is not an end
//   point (the 2-pixel-thick staircases Zhang-Suen leaves), so the skeleton is
//   exactly one pixel wide where topology permits.
// - `diagonal_pinch_blocked`: two foreground pixels that touch only at a
//   corner whose two other pixels are background in the INPUT image are not
//   adjacent (the exact test on grid maps forbids that passage), so the
//   skeleton never connects through such a corner.
// Speed: the image is held as 64-pixel words. The first two sub-iterations
// evaluate every word bit-parallel (the lookup table's conditions as boolean
// algebra on shifted row words); later ones only the pixels next to a deletion
// of the last two sub-iterations, word-parallel where a word has many such
// candidates and by the 256-entry lookup table where it has few. The
// raster-order deletion is resolved per word with the row above final and a
// fixpoint for the west-neighbour chain. The cost stays near the pixel count
// rather than pixels x iterations, and wide words make narrow free space
// (mazes) cheap.
//
// Pure functions: thread-safe.
#ifndef DPNAV_CORE_PLANNING_THINNING_H_
#define DPNAV_CORE_PLANNING_THINNING_H_

#include <cstdint>
#include <vector>

#include "core/planning/stop_condition.h"

namespace dpnav {

struct ThinningStats {
  int iterations = 0;            // Sub-iteration pairs until stable.
  uint64_t pixels_visited = 0;   // Neighbourhood evaluations.
  uint64_t pixels_deleted = 0;   // By Zhang-Suen.
  uint64_t cleanup_deleted = 0;  // By the one-pixel-width clean-up.
};

struct ThinningOptions {
  // See the file comment (true for rasters of grid maps).
  bool diagonal_pinch_blocked = false;
  // Run the one-pixel-width clean-up after Zhang-Suen.
  bool cleanup = true;
};

// Thins `image` (width * height, row-major, nonzero = foreground) in place;
// afterwards foreground pixels (value 1) are the skeleton. Pixels outside the
// image count as background. Returns false if `stop` fired (polled between
// sub-iterations; the image is then partial).
bool ThinZhangSuen(std::vector<uint8_t>* image, int width, int height,
                   ThinningStats* stats = nullptr, const StopCondition& stop = {});
bool ThinZhangSuen(std::vector<uint8_t>* image, int width, int height,
                   const ThinningOptions& options, ThinningStats* stats = nullptr,
                   const StopCondition& stop = {});

namespace thinning_internal {
// Neighbourhood bits as used by the lookup tables: bit k is set when ring
// pixel k (0 N, 1 NE, 2 E, 3 SE, 4 S, 5 SW, 6 W, 7 NW) is foreground.
// True when deleting the centre keeps the 8-connected topology (one
// 8-component of ring pixels adjacent to it, a background 4-neighbour) and
// the centre is not an end point (>= 2 neighbours). For tests.
bool IsRemovable(uint8_t neighbourhood);
// Clears the corner bits that are not adjacent to the centre because both
// orthogonal pixels beside them are background in `original`.
uint8_t MaskPinchedCorners(uint8_t neighbourhood, uint8_t original);
}  // namespace thinning_internal

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_THINNING_H_
