#include "server/byte_size.h"

#include <cmath>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"

namespace dpnav::server {

bool ParseByteSize(absl::string_view text, uint64_t* bytes) {
  text = absl::StripAsciiWhitespace(text);
  struct Suffix {
    absl::string_view name;
    double factor;
  };
  static constexpr Suffix kSuffixes[] = {
      {"Ki", 1024.0}, {"Mi", 1048576.0}, {"Gi", 1073741824.0}, {"Ti", 1099511627776.0},
      {"k", 1e3},     {"K", 1e3},        {"M", 1e6},           {"G", 1e9},
      {"T", 1e12},    {"B", 1.0},
  };
  double factor = 1;
  for (const Suffix& s : kSuffixes) {
    if (text.size() > s.name.size() && text.substr(text.size() - s.name.size()) == s.name) {
      factor = s.factor;
      text.remove_suffix(s.name.size());
      break;
    }
  }
  double value = 0;
  if (!absl::SimpleAtod(text, &value) || !std::isfinite(value) || value < 0) return false;
  const double total = value * factor;
  if (total > 1.8e19) return false;
  *bytes = static_cast<uint64_t>(total);
  return true;
}

bool AbslParseFlag(absl::string_view text, ByteSize* size, std::string* error) {
  if (!ParseByteSize(text, &size->bytes)) {
    *error = absl::StrCat("'", text, "' is not a byte count (e.g. 1048576, 512Mi, 2G)");
    return false;
  }
  return true;
}

std::string AbslUnparseFlag(const ByteSize& size) { return absl::StrCat(size.bytes); }

}  // namespace dpnav::server
