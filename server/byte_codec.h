// A fixed, platform-independent byte encoding (little-endian integers, IEEE
// doubles with -0 folded into +0) used for the canonical map form that map
// ids hash and for the store's files. Unlike protobuf serialization it has
// exactly one encoding per value, so equal maps hash equally everywhere.
//
// Writer and Reader are plain values: thread-compatible.
#ifndef DPNAV_SERVER_BYTE_CODEC_H_
#define DPNAV_SERVER_BYTE_CODEC_H_

#include <cstdint>
#include <cstring>
#include <string>

#include "absl/strings/string_view.h"

namespace dpnav::server {

class ByteWriter {
 public:
  void U8(uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void U32(uint32_t v) {
    for (int k = 0; k < 4; ++k) out_.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
  }
  void U64(uint64_t v) {
    for (int k = 0; k < 8; ++k) out_.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
  }
  void F64(double v) {
    if (v == 0) v = 0;  // -0 and +0 are the same coordinate.
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    U64(bits);
  }
  void Bytes(absl::string_view s) {
    U64(s.size());
    out_.append(s.data(), s.size());
  }
  void Raw(absl::string_view s) { out_.append(s.data(), s.size()); }

  const std::string& data() const { return out_; }
  std::string Release() { return std::move(out_); }

 private:
  std::string out_;
};

// Reads what ByteWriter wrote. Every getter returns false (and leaves the
// reader failed) when the input is too short; callers check ok() at the end.
class ByteReader {
 public:
  explicit ByteReader(absl::string_view in) : in_(in) {}

  bool U8(uint8_t* v) {
    if (!Need(1)) return false;
    *v = static_cast<uint8_t>(in_[pos_++]);
    return true;
  }
  bool U32(uint32_t* v) {
    if (!Need(4)) return false;
    *v = 0;
    for (int k = 0; k < 4; ++k) *v |= uint32_t{static_cast<uint8_t>(in_[pos_++])} << (8 * k);
    return true;
  }
  bool U64(uint64_t* v) {
    if (!Need(8)) return false;
    *v = 0;
    for (int k = 0; k < 8; ++k) *v |= uint64_t{static_cast<uint8_t>(in_[pos_++])} << (8 * k);
    return true;
  }
  bool F64(double* v) {
    uint64_t bits;
    if (!U64(&bits)) return false;
    std::memcpy(v, &bits, sizeof bits);
    return true;
  }
  bool Bytes(std::string* s) {
    uint64_t n;
    if (!U64(&n) || !Need(n)) return false;
    s->assign(in_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  // A view of the next `n` bytes (valid while the input is).
  bool Raw(uint64_t n, absl::string_view* s) {
    if (!Need(n)) return false;
    *s = in_.substr(pos_, n);
    pos_ += n;
    return true;
  }

  bool ok() const { return ok_; }
  bool done() const { return ok_ && pos_ == in_.size(); }
  size_t remaining() const { return in_.size() - pos_; }

 private:
  bool Need(uint64_t n) {
    if (!ok_ || n > in_.size() - pos_) {
      ok_ = false;
      return false;
    }
    return true;
  }

  absl::string_view in_;
  size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_BYTE_CODEC_H_
