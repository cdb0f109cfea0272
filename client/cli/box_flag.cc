#include "client/cli/box_flag.h"

#include <cmath>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace dpnav::cli {

absl::StatusOr<Box> ParseBoxFlag(absl::string_view flag, absl::string_view text) {
  std::vector<absl::string_view> parts = absl::StrSplit(text, ',');
  double v[4] = {0, 0, 0, 0};
  bool ok = parts.size() == 4;
  for (size_t k = 0; ok && k < 4; ++k) {
    ok = absl::SimpleAtod(absl::StripAsciiWhitespace(parts[k]), &v[k]) && std::isfinite(v[k]);
  }
  if (!ok || !(v[0] < v[2]) || !(v[1] < v[3])) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--", flag, " wants X0,Y0,X1,Y1 (four finite numbers, X0 < X1, Y0 < Y1), got '", text,
        "'"));
  }
  return Box{Vec2(v[0], v[1]), Vec2(v[2], v[3])};
}

}  // namespace dpnav::cli
