#include "server/map_store.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <ctime>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"
#include "core/planning/status_macros.h"
#include "server/byte_codec.h"

namespace dpnav::server {
namespace {

constexpr absl::string_view kFileMagic = "DPNAVMS1";
constexpr uint32_t kFileVersion = 1;
// Header flags. Files written before flags were defined have none.
// kFlagExtended: the payload ends with the source kind and the preparation's
// parts (PrepareStats' *_ms and corner_graph_bytes).
constexpr uint32_t kFlagExtended = 1;
// kFlagVersion: after the extension, a live map's version (MapVersion:
// parent and base ids, number, expiry, the boxes blocked and cleared).
constexpr uint32_t kFlagVersion = 2;
constexpr uint32_t kKnownFlags = kFlagExtended | kFlagVersion;
// Boxes a version file may hold (kMaxEditBoxes, with room to spare).
constexpr uint32_t kMaxStoredBoxes = 1u << 16;
constexpr absl::string_view kSuffix = ".dpmap";
// Largest store file read (a maximal grid is well below this).
constexpr uint64_t kMaxFileBytes = uint64_t{1} << 30;

absl::Status Errno(absl::string_view what, const std::string& path) {
  const int e = errno;
  std::string text = absl::StrCat("map store: ", what, " ", path, ": ", std::strerror(e));
  if (e == ENOENT) return absl::NotFoundError(text);
  if (e == ENOSPC || e == EDQUOT) return absl::ResourceExhaustedError(text);
  return absl::InternalError(text);
}

absl::Status FsyncDir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return Errno("open directory", dir);
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) return Errno("fsync directory", dir);
  return absl::OkStatus();
}

absl::Status WriteAll(int fd, absl::string_view bytes, const std::string& path) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return Errno("write", path);
    }
    bytes.remove_prefix(static_cast<size_t>(n));
  }
  return absl::OkStatus();
}

void PutStats(ByteWriter* w, const PrepareStats& s) {
  w->U32(static_cast<uint32_t>(s.raster_width));
  w->U32(static_cast<uint32_t>(s.raster_height));
  w->U64(s.skeleton_vertices);
  w->U64(s.skeleton_arcs);
  w->F64(s.prepare_ms);
  w->U64(s.bytes_held);
}

bool GetStats(ByteReader* r, PrepareStats* s) {
  uint32_t rw = 0, rh = 0;
  uint64_t v = 0, a = 0, b = 0;
  const bool ok = r->U32(&rw) && r->U32(&rh) && r->U64(&v) && r->U64(&a) &&
                  r->F64(&s->prepare_ms) && r->U64(&b);
  s->raster_width = static_cast<int>(rw);
  s->raster_height = static_cast<int>(rh);
  s->skeleton_vertices = v;
  s->skeleton_arcs = a;
  s->bytes_held = b;
  return ok;
}

bool GetExtension(ByteReader* r, uint8_t* source, PrepareStats* s) {
  uint64_t corner_bytes = 0;
  const bool ok = r->U8(source) && r->F64(&s->inflate_ms) && r->F64(&s->raster_ms) &&
                  r->F64(&s->skeleton_ms) && r->F64(&s->corner_graph_ms) && r->U64(&corner_bytes);
  s->corner_graph_bytes = corner_bytes;
  return ok;
}

void PutBoxes(ByteWriter* w, const std::vector<Box>& boxes) {
  w->U32(static_cast<uint32_t>(boxes.size()));
  for (const Box& b : boxes) {
    w->F64(b.min.x());
    w->F64(b.min.y());
    w->F64(b.max.x());
    w->F64(b.max.y());
  }
}

bool GetBoxes(ByteReader* r, std::vector<Box>* boxes) {
  uint32_t n = 0;
  if (!r->U32(&n) || n > kMaxStoredBoxes) return false;
  boxes->resize(n);
  for (Box& b : *boxes) {
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    if (!(r->F64(&x0) && r->F64(&y0) && r->F64(&x1) && r->F64(&y1))) return false;
    b = Box{Vec2(x0, y0), Vec2(x1, y1)};
  }
  return true;
}

void PutVersion(ByteWriter* w, const MapVersion& v) {
  w->Bytes(v.parent_id);
  w->Bytes(v.base_id);
  w->U32(v.number);
  w->U64(static_cast<uint64_t>(v.expires_unix_ms));
  PutBoxes(w, v.changes.block);
  PutBoxes(w, v.changes.clear);
}

bool GetVersion(ByteReader* r, MapVersion* v) {
  uint64_t expires = 0;
  const bool ok = r->Bytes(&v->parent_id) && r->Bytes(&v->base_id) && r->U32(&v->number) &&
                  r->U64(&expires) && GetBoxes(r, &v->changes.block) &&
                  GetBoxes(r, &v->changes.clear);
  v->expires_unix_ms = static_cast<int64_t>(expires);
  return ok && v->number > 0 && IsWellFormedMapId(v->parent_id) && IsWellFormedMapId(v->base_id) &&
         v->expires_unix_ms >= 0;
}

}  // namespace

absl::StatusOr<std::unique_ptr<MapStore>> MapStore::Open(const std::string& dir) {
  if (dir.empty()) return absl::InvalidArgumentError("map store: empty directory name");
  if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) return Errno("create", dir);
  struct stat st;
  if (::stat(dir.c_str(), &st) != 0) return Errno("stat", dir);
  if (!S_ISDIR(st.st_mode)) {
    return absl::InvalidArgumentError(absl::StrCat("map store: ", dir, " is not a directory"));
  }
  if (::access(dir.c_str(), W_OK | R_OK | X_OK) != 0) return Errno("access", dir);
  auto store = std::unique_ptr<MapStore>(new MapStore(dir));
  // Clean up temporaries of writers that died mid-write.
  if (DIR* d = ::opendir(dir.c_str())) {
    const time_t now = ::time(nullptr);
    while (struct dirent* e = ::readdir(d)) {
      const absl::string_view name = e->d_name;
      if (!absl::StartsWith(name, ".") || !absl::EndsWith(name, ".tmp")) continue;
      const std::string path = absl::StrCat(dir, "/", name);
      struct stat ts;
      if (::stat(path.c_str(), &ts) == 0 && now - ts.st_mtime > 600) ::unlink(path.c_str());
    }
    ::closedir(d);
  }
  return store;
}

std::string MapStore::PathOf(absl::string_view id) const {
  return absl::StrCat(dir_, "/", id, kSuffix);
}

std::string MapStore::EncodeFile(const StoredMap& m) {
  ByteWriter p;
  p.Bytes(m.id);
  p.Bytes(MapName(*m.map));
  p.F64(m.options.robot_radius);
  p.F64(m.options.raster_resolution);
  p.U8(m.options.unknown_is_free ? 1 : 0);
  PutStats(&p, m.stats);
  p.U64(static_cast<uint64_t>(m.registered_unix_ms));
  p.Bytes(EncodeCanonicalMap(*m.map));
  p.U8(static_cast<uint8_t>(m.source));
  p.F64(m.stats.inflate_ms);
  p.F64(m.stats.raster_ms);
  p.F64(m.stats.skeleton_ms);
  p.F64(m.stats.corner_graph_ms);
  p.U64(m.stats.corner_graph_bytes);
  const bool versioned = m.version.is_version();
  if (versioned) PutVersion(&p, m.version);
  ByteWriter f;
  f.Raw(kFileMagic);
  f.U32(kFileVersion);
  f.U32(kFlagExtended | (versioned ? kFlagVersion : 0));
  f.U64(p.data().size());
  f.Raw(Sha256(p.data()));
  f.Raw(p.data());
  return f.Release();
}

absl::StatusOr<StoredMap> MapStore::DecodeFile(absl::string_view bytes) {
  ByteReader h(bytes);
  absl::string_view magic, checksum, payload;
  uint32_t version = 0, flags = 0;
  uint64_t length = 0;
  if (!h.Raw(kFileMagic.size(), &magic) || magic != kFileMagic) {
    return absl::DataLossError("not a dpnav map file (bad magic)");
  }
  if (!h.U32(&version) || version != kFileVersion || !h.U32(&flags)) {
    return absl::DataLossError(absl::StrCat("unsupported map file version ", version));
  }
  // The checksum covers the payload only; every header field is checked
  // instead, so a bit set that no writer sets is damage.
  if ((flags & ~kKnownFlags) != 0) {
    return absl::DataLossError(absl::StrCat("unknown header flags 0x", absl::Hex(flags)));
  }
  if (!h.U64(&length) || !h.Raw(32, &checksum)) return absl::DataLossError("truncated header");
  if (length != h.remaining()) {
    return absl::DataLossError(absl::StrCat("torn file: header says ", length,
                                            " payload bytes, file has ", h.remaining()));
  }
  h.Raw(length, &payload);
  if (Sha256(payload) != checksum) return absl::DataLossError("checksum mismatch");

  ByteReader r(payload);
  StoredMap m;
  std::string name, canonical;
  uint8_t unknown_is_free = 0;
  uint8_t source = 0;
  uint64_t registered = 0;
  if (!(r.Bytes(&m.id) && r.Bytes(&name) && r.F64(&m.options.robot_radius) &&
        r.F64(&m.options.raster_resolution) && r.U8(&unknown_is_free) && GetStats(&r, &m.stats) &&
        r.U64(&registered) && r.Bytes(&canonical) &&
        ((flags & kFlagExtended) == 0 || GetExtension(&r, &source, &m.stats)) &&
        ((flags & kFlagVersion) == 0 || GetVersion(&r, &m.version)) && r.done())) {
    return absl::DataLossError("malformed payload");
  }
  m.options.unknown_is_free = unknown_is_free != 0;
  m.registered_unix_ms = static_cast<int64_t>(registered);
  DPNAV_ASSIGN_OR_RETURN(Map map, DecodeCanonicalMap(canonical, std::move(name)));
  if ((flags & kFlagExtended) == 0) {
    m.source = DefaultSourceKind(map);
  } else if (SourceKindFits(source, map)) {
    m.source = static_cast<SourceKind>(source);
  } else {
    return absl::DataLossError(absl::StrCat("source kind ", source, " does not fit the map"));
  }
  // The id is a function of the content: recomputing it catches a file that
  // is intact but not what its name claims.
  if (ComputeMapId(canonical, m.options) != m.id) {
    return absl::DataLossError("map id does not match the map's content");
  }
  m.map = std::make_shared<const Map>(std::move(map));
  return m;
}

absl::Status MapStore::Put(const StoredMap& m) const {
  static std::atomic<uint64_t> counter{0};
  const std::string bytes = EncodeFile(m);
  const std::string path = PathOf(m.id);
  const std::string tmp =
      absl::StrCat(dir_, "/.", m.id, ".", ::getpid(), ".", counter.fetch_add(1), ".tmp");
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return Errno("create", tmp);
  absl::Status s = WriteAll(fd, bytes, tmp);
  if (s.ok() && ::fsync(fd) != 0) s = Errno("fsync", tmp);
  if (::close(fd) != 0 && s.ok()) s = Errno("close", tmp);
  if (s.ok() && ::rename(tmp.c_str(), path.c_str()) != 0) s = Errno("rename", path);
  if (!s.ok()) {
    ::unlink(tmp.c_str());
    return s;
  }
  return FsyncDir(dir_);
}

absl::StatusOr<StoredMap> MapStore::Get(absl::string_view id) const {
  if (!IsWellFormedMapId(id)) return absl::NotFoundError(absl::StrCat("no map ", id));
  const std::string path = PathOf(id);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return absl::NotFoundError(absl::StrCat("no map ", id, " in the store"));
    return Errno("open", path);
  }
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    absl::Status s = Errno("stat", path);
    ::close(fd);
    return s;
  }
  if (static_cast<uint64_t>(st.st_size) > kMaxFileBytes) {
    ::close(fd);
    return absl::DataLossError(absl::StrCat(path, ": file too large"));
  }
  std::string bytes(static_cast<size_t>(st.st_size), '\0');
  size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<size_t>(n);
  }
  ::close(fd);
  bytes.resize(got);
  auto decoded = DecodeFile(bytes);
  if (!decoded.ok()) {
    return absl::DataLossError(absl::StrCat(path, ": ", decoded.status().message()));
  }
  if (decoded->id != id) {
    return absl::DataLossError(absl::StrCat(path, ": holds map ", decoded->id));
  }
  return decoded;
}

bool MapStore::Contains(absl::string_view id) const {
  if (!IsWellFormedMapId(id)) return false;
  struct stat st;
  return ::stat(PathOf(id).c_str(), &st) == 0;
}

absl::Status MapStore::Remove(absl::string_view id) const {
  if (!IsWellFormedMapId(id)) return absl::NotFoundError(absl::StrCat("no map ", id));
  const std::string path = PathOf(id);
  if (::unlink(path.c_str()) != 0) {
    if (errno == ENOENT) return absl::NotFoundError(absl::StrCat("no map ", id, " in the store"));
    return Errno("remove", path);
  }
  return FsyncDir(dir_);
}

std::vector<std::string> MapStore::ListIds() const {
  std::vector<std::string> ids;
  if (DIR* d = ::opendir(dir_.c_str())) {
    while (struct dirent* e = ::readdir(d)) {
      absl::string_view name = e->d_name;
      if (!absl::ConsumeSuffix(&name, kSuffix)) continue;
      if (IsWellFormedMapId(name)) ids.emplace_back(name);
    }
    ::closedir(d);
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

}  // namespace dpnav::server
