#include "server/map_codec.h"

#include <openssl/evp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "core/io/map_io.h"
#include "core/planning/status_macros.h"
#include "server/byte_codec.h"

namespace dpnav::server {
namespace {

constexpr absl::string_view kCanonicalMagic = "DPNAVCM1";
constexpr absl::string_view kIdTag = "dpnav.map-id.v1";
constexpr uint8_t kKindRect = 1;
constexpr uint8_t kKindGrid = 2;

double Fold(double v) { return v == 0 ? 0.0 : v; }

absl::Status CheckCells(uint64_t width, uint64_t height, int64_t max_cells) {
  if (width == 0 || height == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid: width and height must be > 0 (got ", width, " x ", height, ")"));
  }
  // Compared in double so a 10^9 x 10^9 request cannot overflow.
  if (static_cast<double>(width) * static_cast<double>(height) > static_cast<double>(max_cells)) {
    return absl::ResourceExhaustedError(absl::StrCat("grid: ", width, " x ", height,
                                                     " cells exceed the server's limit of ",
                                                     max_cells, " cells"));
  }
  return absl::OkStatus();
}

absl::StatusOr<Map> FromRectWorld(const v1::RectWorld& in, const std::string& name) {
  if (static_cast<size_t>(in.obstacles_size()) > kMaxObstacles) {
    return absl::ResourceExhaustedError(absl::StrCat("rectangle world: ", in.obstacles_size(),
                                                     " obstacles exceed the limit of ",
                                                     kMaxObstacles));
  }
  RectWorld w;
  w.name = name.empty() ? in.name() : name;
  w.width = in.width();
  w.height = in.height();
  w.obstacles.reserve(in.obstacles_size());
  for (const v1::Rectangle& r : in.obstacles()) {
    w.obstacles.push_back(Box{Vec2(r.min_x(), r.min_y()), Vec2(r.max_x(), r.max_y())});
  }
  return Map(std::move(w));
}

absl::StatusOr<Map> FromGrid(const v1::OccupancyGrid& in, const std::string& name,
                             const MapLimits& limits) {
  DPNAV_RETURN_IF_ERROR(CheckCells(in.width(), in.height(), limits.max_cells));
  const uint64_t cells = uint64_t{in.width()} * in.height();
  if (in.cells().size() != cells) {
    return absl::InvalidArgumentError(absl::StrCat("grid: ", in.width(), " x ", in.height(),
                                                   " needs ", cells, " cells, got ",
                                                   in.cells().size()));
  }
  OccupancyGrid g;
  g.name = name;
  g.width = static_cast<int>(in.width());
  g.height = static_cast<int>(in.height());
  g.resolution = in.resolution();
  g.origin = Vec2(in.origin().x(), in.origin().y());
  g.blocked.assign(in.cells().begin(), in.cells().end());
  return Map(std::move(g));
}

absl::StatusOr<Map> FromEncoded(const v1::EncodedMap& in, const std::string& name,
                                const MapOptions& options, int64_t max_cells) {
  MapFormat format;
  switch (in.format()) {
    case v1::EncodedMap::FORMAT_MOVINGAI:
      format = MapFormat::kMovingAi;
      break;
    case v1::EncodedMap::FORMAT_ROS_YAML:
      format = MapFormat::kRosYaml;
      break;
    case v1::EncodedMap::FORMAT_RECT_WORLD_JSON:
      format = MapFormat::kRectWorldJson;
      break;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat("encoded map: unknown format ", static_cast<int>(in.format()),
                       " (expected FORMAT_MOVINGAI, FORMAT_ROS_YAML or FORMAT_RECT_WORLD_JSON)"));
  }
  if (in.data().empty()) return absl::InvalidArgumentError("encoded map: data is empty");
  MapReadOptions read;
  read.unknown_is_free = options.unknown_is_free;
  read.max_cells = max_cells;  // Against the header's declared size, before the body.
  return DecodeMap(format, in.data(), in.image(), read, name);
}

}  // namespace

std::string Sha256(absl::string_view bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(bytes.data(), bytes.size(), digest, &len, EVP_sha256(), nullptr);
  return std::string(reinterpret_cast<const char*>(digest), len);
}

std::string Sha256Hex(absl::string_view bytes) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (unsigned char c : Sha256(bytes)) {
    out.push_back(kHex[c >> 4]);
    out.push_back(kHex[c & 15]);
  }
  return out;
}

absl::StatusOr<MapOptions> DecodeOptions(const v1::PrepareOptions& in) {
  MapOptions o;
  if (!std::isfinite(in.robot_radius()) || in.robot_radius() < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.robot_radius must be finite and >= 0 (got ", in.robot_radius(), ")"));
  }
  if (!std::isfinite(in.raster_resolution()) || in.raster_resolution() < 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "options.raster_resolution must be finite and >= 0 (got ", in.raster_resolution(), ")"));
  }
  o.robot_radius = Fold(in.robot_radius());
  o.raster_resolution = Fold(in.raster_resolution());
  o.unknown_is_free = in.unknown_is_free();
  return o;
}

void EncodeOptions(const MapOptions& o, v1::PrepareOptions* out) {
  out->set_robot_radius(o.robot_radius);
  out->set_raster_resolution(o.raster_resolution);
  out->set_unknown_is_free(o.unknown_is_free);
}

void Canonicalize(Map* map) {
  if (auto* w = std::get_if<RectWorld>(map)) {
    w->width = Fold(w->width);
    w->height = Fold(w->height);
    for (Box& b : w->obstacles) {
      b = Box{Vec2(Fold(b.min.x()), Fold(b.min.y())), Vec2(Fold(b.max.x()), Fold(b.max.y()))};
    }
    auto key = [](const Box& b) {
      return std::make_tuple(b.min.x(), b.min.y(), b.max.x(), b.max.y());
    };
    std::sort(w->obstacles.begin(), w->obstacles.end(),
              [&](const Box& a, const Box& b) { return key(a) < key(b); });
    w->obstacles.erase(std::unique(w->obstacles.begin(), w->obstacles.end(),
                                   [&](const Box& a, const Box& b) { return key(a) == key(b); }),
                       w->obstacles.end());
    return;
  }
  auto& g = std::get<OccupancyGrid>(*map);
  g.resolution = Fold(g.resolution);
  g.origin = Vec2(Fold(g.origin.x()), Fold(g.origin.y()));
  for (uint8_t& c : g.blocked) c = c != 0 ? 1 : 0;
}

std::string EncodeCanonicalMap(const Map& map) {
  ByteWriter w;
  w.Raw(kCanonicalMagic);
  if (const auto* rect = std::get_if<RectWorld>(&map)) {
    w.U8(kKindRect);
    w.F64(rect->width);
    w.F64(rect->height);
    w.U64(rect->obstacles.size());
    for (const Box& b : rect->obstacles) {
      w.F64(b.min.x());
      w.F64(b.min.y());
      w.F64(b.max.x());
      w.F64(b.max.y());
    }
  } else {
    const auto& g = std::get<OccupancyGrid>(map);
    w.U8(kKindGrid);
    w.U32(static_cast<uint32_t>(g.width));
    w.U32(static_cast<uint32_t>(g.height));
    w.F64(g.resolution);
    w.F64(g.origin.x());
    w.F64(g.origin.y());
    w.Bytes(absl::string_view(reinterpret_cast<const char*>(g.blocked.data()), g.blocked.size()));
  }
  return w.Release();
}

absl::StatusOr<Map> DecodeCanonicalMap(absl::string_view bytes, std::string name) {
  ByteReader r(bytes);
  absl::string_view magic;
  uint8_t kind = 0;
  if (!r.Raw(kCanonicalMagic.size(), &magic) || magic != kCanonicalMagic || !r.U8(&kind)) {
    return absl::DataLossError("canonical map: bad header");
  }
  Map map;
  if (kind == kKindRect) {
    RectWorld w;
    w.name = std::move(name);
    uint64_t n = 0;
    r.F64(&w.width);
    r.F64(&w.height);
    if (!r.U64(&n) || n > kMaxObstacles || n * 32 > r.remaining()) {
      return absl::DataLossError("canonical map: bad obstacle count");
    }
    w.obstacles.resize(n);
    for (Box& b : w.obstacles) {
      double v[4];
      for (double& x : v) r.F64(&x);
      b = Box{Vec2(v[0], v[1]), Vec2(v[2], v[3])};
    }
    map = std::move(w);
  } else if (kind == kKindGrid) {
    OccupancyGrid g;
    g.name = std::move(name);
    uint32_t width = 0, height = 0;
    double ox = 0, oy = 0;
    std::string cells;
    r.U32(&width);
    r.U32(&height);
    r.F64(&g.resolution);
    r.F64(&ox);
    r.F64(&oy);
    if (!r.Bytes(&cells) || width > static_cast<uint32_t>(std::numeric_limits<int>::max()) ||
        height > static_cast<uint32_t>(std::numeric_limits<int>::max())) {
      return absl::DataLossError("canonical map: bad grid");
    }
    g.width = static_cast<int>(width);
    g.height = static_cast<int>(height);
    g.origin = Vec2(ox, oy);
    g.blocked.assign(cells.begin(), cells.end());
    map = std::move(g);
  } else {
    return absl::DataLossError(absl::StrCat("canonical map: unknown kind ", kind));
  }
  if (!r.done()) return absl::DataLossError("canonical map: truncated or trailing bytes");
  if (absl::Status s = ValidateMap(map); !s.ok()) {
    return absl::DataLossError(absl::StrCat("canonical map: ", s.message()));
  }
  return map;
}

std::string ComputeMapId(absl::string_view canonical_bytes, const MapOptions& options) {
  ByteWriter w;
  w.Bytes(kIdTag);
  w.Bytes(canonical_bytes);
  w.F64(options.robot_radius);
  w.F64(options.raster_resolution);
  return absl::StrCat("m_", Sha256Hex(w.data()).substr(0, 32));
}

bool IsWellFormedMapId(absl::string_view id) {
  if (id.size() != 34 || id.substr(0, 2) != "m_") return false;
  for (char c : id.substr(2)) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

SourceKind DefaultSourceKind(const Map& map) {
  return std::holds_alternative<RectWorld>(map) ? SourceKind::kRectWorld
                                                : SourceKind::kOccupancyGrid;
}

bool SourceKindFits(uint8_t kind, const Map& map) {
  if (std::holds_alternative<RectWorld>(map)) {
    return kind == static_cast<uint8_t>(SourceKind::kRectWorld);
  }
  return kind == static_cast<uint8_t>(SourceKind::kOccupancyGrid) ||
         kind == static_cast<uint8_t>(SourceKind::kMovingAi) ||
         kind == static_cast<uint8_t>(SourceKind::kRos);
}

v1::MapKind ToProtoMapKind(SourceKind kind) {
  switch (kind) {
    case SourceKind::kRectWorld:
      return v1::MAP_KIND_RECT_WORLD;
    case SourceKind::kOccupancyGrid:
      return v1::MAP_KIND_OCCUPANCY_GRID;
    case SourceKind::kMovingAi:
      return v1::MAP_KIND_MOVINGAI;
    case SourceKind::kRos:
      return v1::MAP_KIND_ROS;
  }
  return v1::MAP_KIND_UNSPECIFIED;
}

absl::string_view MapKindName(const Map& map) {
  return std::holds_alternative<RectWorld>(map) ? "rect_world" : "grid";
}

PrepareOptions ToPrepareOptions(const MapOptions& options, double robot_radius) {
  PrepareOptions p;
  p.robot_radius = robot_radius;
  p.raster_resolution = options.raster_resolution;
  return p;
}

absl::StatusOr<CanonicalMap> DecodeRegistration(const v1::Map& in,
                                                const v1::PrepareOptions& in_options,
                                                const MapLimits& limits) {
  DPNAV_ASSIGN_OR_RETURN(MapOptions options, DecodeOptions(in_options));
  Map map;
  switch (in.kind_case()) {
    case v1::Map::kRectWorld: {
      DPNAV_ASSIGN_OR_RETURN(map, FromRectWorld(in.rect_world(), in.name()));
      break;
    }
    case v1::Map::kGrid: {
      DPNAV_ASSIGN_OR_RETURN(map, FromGrid(in.grid(), in.name(), limits));
      break;
    }
    case v1::Map::kEncoded: {
      DPNAV_ASSIGN_OR_RETURN(map, FromEncoded(in.encoded(), in.name(), options, limits.max_cells));
      break;
    }
    default:
      return absl::InvalidArgumentError(
          "map: no map given (set one of rect_world, grid or encoded)");
  }
  DPNAV_RETURN_IF_ERROR(ValidateMap(map));
  if (const auto* g = std::get_if<OccupancyGrid>(&map)) {
    DPNAV_RETURN_IF_ERROR(CheckCells(g->width, g->height, limits.max_cells));
  } else if (options.raster_resolution > 0) {
    const auto& w = std::get<RectWorld>(map);
    const double cells = std::ceil(w.width / options.raster_resolution) *
                         std::ceil(w.height / options.raster_resolution);
    if (!(cells <= static_cast<double>(limits.max_cells))) {
      return absl::ResourceExhaustedError(
          absl::StrCat("rectangle world: raster resolution ", options.raster_resolution, " gives ",
                       cells, " raster cells, over the server's limit of ", limits.max_cells));
    }
  }
  SourceKind source = DefaultSourceKind(map);
  if (in.kind_case() == v1::Map::kEncoded) {
    if (in.encoded().format() == v1::EncodedMap::FORMAT_MOVINGAI) source = SourceKind::kMovingAi;
    if (in.encoded().format() == v1::EncodedMap::FORMAT_ROS_YAML) source = SourceKind::kRos;
  }
  Canonicalize(&map);
  // Grids are taken cell for cell: the raster resolution does not apply, so
  // it must not split one grid into several ids.
  if (std::holds_alternative<OccupancyGrid>(map)) options.raster_resolution = 0;
  CanonicalMap out;
  out.source = source;
  out.options = options;
  out.canonical_bytes = EncodeCanonicalMap(map);
  out.id = ComputeMapId(out.canonical_bytes, options);
  out.map = std::make_shared<const Map>(std::move(map));
  return out;
}

}  // namespace dpnav::server
