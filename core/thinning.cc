// PLACEHOLDER (owner: skeleton helper).
#include "core/thinning.h"
namespace dpnav {
bool ThinZhangSuen(std::vector<uint8_t>*, int, int, ThinningStats*, const StopCondition&) { return false; }
}  // namespace dpnav
