// SVG to PNG for `dpnav render --png`, the RenderPath RPC and
// scripts/make-figures.sh, through rsvg-convert (Debian package librsvg2-bin)
// run as a child process: it draws exactly what the SVG says, and keeps a
// rasteriser and font stack out of dpnav's own code. Thread-safe (no shared
// state; one child and, for SvgToPng, one private temporary folder per call).
#ifndef DPNAV_CORE_RENDER_RENDER_PNG_H_
#define DPNAV_CORE_RENDER_RENDER_PNG_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/planning/stop_condition.h"

namespace dpnav {

// The converter's program name, looked up on PATH.
inline constexpr const char* kSvgToPngTool = "rsvg-convert";

// Converts the SVG file `svg_path` to the PNG file `png_path` (overwritten).
// FAILED_PRECONDITION when rsvg-convert is not installed; INTERNAL when it
// fails (its exit status in the message). When `stop` fires the converter is
// killed: DEADLINE_EXCEEDED / CANCELLED.
absl::Status ConvertSvgFileToPng(const std::string& svg_path, const std::string& png_path,
                                 const StopCondition& stop = {});

// The SVG document `svg` as PNG bytes, converted in a fresh folder under
// $TMPDIR (or /tmp) that is removed afterwards. Errors as above, plus
// INTERNAL when the temporary files cannot be written or read.
absl::StatusOr<std::string> SvgToPng(absl::string_view svg, const StopCondition& stop = {});

}  // namespace dpnav

#endif  // DPNAV_CORE_RENDER_RENDER_PNG_H_
