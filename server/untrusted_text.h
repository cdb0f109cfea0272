// Text that may hold bytes from a request (a map's name, a parser's quote of
// a map file, an id) made safe for a log line or a status message: printable
// ASCII passes, a backslash doubles, everything else (newlines, control
// bytes, invalid or any non-ASCII UTF-8) becomes \n, \r, \t or \xNN. The
// result is one line of printable ASCII, so it is valid UTF-8 and cannot
// forge a log line; cut at `max_bytes` of input with a note of what was cut.
//
// Pure function: thread-safe.
#ifndef DPNAV_SERVER_UNTRUSTED_TEXT_H_
#define DPNAV_SERVER_UNTRUSTED_TEXT_H_

#include <cstddef>
#include <string>

#include "absl/strings/string_view.h"

namespace dpnav::server {

inline constexpr size_t kMaxEscapedInputBytes = 4096;

std::string EscapeUntrusted(absl::string_view text, size_t max_bytes = kMaxEscapedInputBytes);

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_UNTRUSTED_TEXT_H_
