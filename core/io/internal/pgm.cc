#include "core/io/internal/pgm.h"

#include <limits>

#include "absl/strings/str_cat.h"

namespace dpnav::io_internal {
namespace {

bool IsPgmSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

// Walks the header (and P2 data): whitespace and comments, then decimal
// numbers, never reading past the end.
class Cursor {
 public:
  explicit Cursor(absl::string_view s) : s_(s) {}

  void SkipSpaceAndComments() {
    while (pos_ < s_.size()) {
      const char c = s_[pos_];
      if (IsPgmSpace(c)) {
        ++pos_;
      } else if (c == '#') {
        while (pos_ < s_.size() && s_[pos_] != '\n' && s_[pos_] != '\r') ++pos_;
      } else {
        break;
      }
    }
  }

  // A non-negative decimal number <= limit; `what` names it in errors.
  absl::StatusOr<int64_t> Number(absl::string_view what, int64_t limit) {
    SkipSpaceAndComments();
    if (pos_ >= s_.size()) {
      return absl::InvalidArgumentError(absl::StrCat("PGM: truncated before ", what));
    }
    if (s_[pos_] < '0' || s_[pos_] > '9') {
      return absl::InvalidArgumentError(
          absl::StrCat("PGM: expected a non-negative number for ", what));
    }
    int64_t v = 0;
    while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9') {
      v = v * 10 + (s_[pos_] - '0');
      if (v > limit) {
        return absl::InvalidArgumentError(absl::StrCat("PGM: ", what, " exceeds ", limit));
      }
      ++pos_;
    }
    if (pos_ < s_.size() && !IsPgmSpace(s_[pos_]) && s_[pos_] != '#') {
      return absl::InvalidArgumentError(absl::StrCat("PGM: malformed ", what));
    }
    return v;
  }

  size_t pos() const { return pos_; }
  void Advance(size_t n) { pos_ += n; }
  bool AtEnd() const { return pos_ >= s_.size(); }
  char Peek() const { return s_[pos_]; }

 private:
  absl::string_view s_;
  size_t pos_ = 0;
};

// Dimensions are capped well above any real map but low enough that the
// product below cannot overflow.
constexpr int64_t kMaxDimension = int64_t{1} << 30;

}  // namespace

absl::StatusOr<PgmImage> ParsePgm(absl::string_view bytes, int64_t max_pixels) {
  if (bytes.size() < 2 || bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '2')) {
    return absl::InvalidArgumentError(
        "PGM: bad magic (expected P5 or P2; only grey-scale PGM images are read)");
  }
  const bool binary = bytes[1] == '5';
  if (bytes.size() > 2 && !IsPgmSpace(bytes[2]) && bytes[2] != '#') {
    return absl::InvalidArgumentError("PGM: bad magic");
  }
  Cursor cur(bytes);
  cur.Advance(2);
  auto width = cur.Number("width", kMaxDimension);
  if (!width.ok()) return width.status();
  auto height = cur.Number("height", kMaxDimension);
  if (!height.ok()) return height.status();
  if (*width <= 0 || *height <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("PGM: width and height must be > 0 (got ", *width, " x ", *height, ")"));
  }
  const int64_t pixels = *width * *height;
  if (pixels > max_pixels) {
    return absl::ResourceExhaustedError(
        absl::StrCat("PGM: ", *width, " x ", *height, " pixels exceed the limit of ", max_pixels));
  }
  auto maxval = cur.Number("maxval", 65535);
  if (!maxval.ok()) return maxval.status();
  if (*maxval <= 0) return absl::InvalidArgumentError("PGM: maxval must be in 1..65535");

  PgmImage img;
  img.width = static_cast<int>(*width);
  img.height = static_cast<int>(*height);
  img.maxval = static_cast<int>(*maxval);
  const size_t n = static_cast<size_t>(pixels);

  if (binary) {
    // Exactly one whitespace byte separates maxval from the raster.
    if (cur.AtEnd()) return absl::InvalidArgumentError("PGM: truncated after the header");
    if (!IsPgmSpace(cur.Peek())) return absl::InvalidArgumentError("PGM: malformed header");
    cur.Advance(1);
    const size_t bpp = img.maxval < 256 ? 1 : 2;
    const size_t avail = bytes.size() - cur.pos();
    if (avail / bpp < n) {
      return absl::InvalidArgumentError(absl::StrCat("PGM: truncated data: ", avail, " bytes for ",
                                                     n, " pixels of ", bpp, " byte(s)"));
    }
    img.pixels.resize(n);
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + cur.pos());
    for (size_t k = 0; k < n; ++k) {
      const int v = bpp == 1 ? p[k] : (p[2 * k] << 8) | p[2 * k + 1];
      if (v > img.maxval) {
        return absl::InvalidArgumentError(
            absl::StrCat("PGM: pixel ", k, " has value ", v, " above maxval ", img.maxval));
      }
      img.pixels[k] = static_cast<uint16_t>(v);
    }
    return img;
  }

  // P2: every value takes at least two bytes ("0 "), except perhaps the last.
  if ((bytes.size() - cur.pos() + 1) / 2 < n) {
    return absl::InvalidArgumentError(
        absl::StrCat("PGM: truncated data: too few bytes for ", n, " pixels"));
  }
  img.pixels.resize(n);
  for (size_t k = 0; k < n; ++k) {
    auto v = cur.Number("pixel value", img.maxval);
    if (!v.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat(v.status().message(), " (pixel ", k, " of ", n, ")"));
    }
    img.pixels[k] = static_cast<uint16_t>(*v);
  }
  return img;
}

}  // namespace dpnav::io_internal
