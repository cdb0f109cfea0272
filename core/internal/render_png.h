// SVG to PNG for `dpnav render --png` and scripts/make-figures.sh, through
// rsvg-convert (Debian package librsvg2-bin) run as a child process: it draws
// exactly what the SVG says, and keeps a rasteriser and font stack out of
// dpnav's own code. Thread-safe (no shared state; one child per call).
#ifndef DPNAV_CORE_INTERNAL_RENDER_PNG_H_
#define DPNAV_CORE_INTERNAL_RENDER_PNG_H_

#include <string>

#include "absl/status/status.h"

namespace dpnav::internal {

// The converter's program name, looked up on PATH.
inline constexpr const char* kSvgToPngTool = "rsvg-convert";

// Converts the SVG file `svg_path` to the PNG file `png_path` (overwritten).
// FAILED_PRECONDITION when rsvg-convert is not installed; INTERNAL when it
// fails (its exit status in the message).
absl::Status ConvertSvgFileToPng(const std::string& svg_path, const std::string& png_path);

}  // namespace dpnav::internal

#endif  // DPNAV_CORE_INTERNAL_RENDER_PNG_H_
