#include "server/untrusted_text.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace dpnav::server {

std::string EscapeUntrusted(absl::string_view text, size_t max_bytes) {
  static constexpr char kHex[] = "0123456789abcdef";
  const size_t n = std::min(text.size(), max_bytes);
  std::string out;
  out.reserve(n + 16);
  for (size_t k = 0; k < n; ++k) {
    const unsigned char c = static_cast<unsigned char>(text[k]);
    switch (c) {
      case '\\':
        out += "\\\\";
        continue;
      case '\n':
        out += "\\n";
        continue;
      case '\r':
        out += "\\r";
        continue;
      case '\t':
        out += "\\t";
        continue;
      default:
        break;
    }
    if (c >= 0x20 && c < 0x7f) {
      out.push_back(static_cast<char>(c));
    } else {
      out += "\\x";
      out.push_back(kHex[c >> 4]);
      out.push_back(kHex[c & 15]);
    }
  }
  if (n < text.size()) absl::StrAppend(&out, "...(", text.size() - n, " more bytes)");
  return out;
}

}  // namespace dpnav::server
