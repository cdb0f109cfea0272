// PLACEHOLDER (owner: skeleton helper) until the real rasteriser lands.
#include "core/raster.h"
namespace dpnav {
void Raster::CellOf(const Vec2&, int* i, int* j) const { *i = *j = 0; }
double DefaultRasterResolution(const RectWorld& w) { return std::max(w.width, w.height) / 1024; }
absl::StatusOr<Raster> RasterizeMap(const Map&, double) { return absl::UnimplementedError("raster"); }
}  // namespace dpnav
