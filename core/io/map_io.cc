#include "core/io/map_io.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <system_error>
#include <utility>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/io/internal/pgm.h"
#include "core/planning/status_macros.h"
#include "dpnav/v1/dpnav.pb.h"
#include "google/protobuf/util/json_util.h"
#include "yaml-cpp/yaml.h"

namespace dpnav {
namespace {

namespace fs = std::filesystem;

absl::Status TooLarge(absl::string_view what, size_t size, size_t limit) {
  return absl::ResourceExhaustedError(
      absl::StrCat(what, ": ", size, " bytes exceed the limit of ", limit, " bytes"));
}

// ---- MovingAI ------------------------------------------------------------

// Yields the lines of `text` one by one (without '\n' or a trailing '\r').
class LineReader {
 public:
  explicit LineReader(absl::string_view text) : text_(text) {}
  bool Next(absl::string_view* line) {
    if (pos_ >= text_.size()) return false;
    size_t end = text_.find('\n', pos_);
    if (end == absl::string_view::npos) end = text_.size();
    absl::string_view l = text_.substr(pos_, end - pos_);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    pos_ = end + 1;
    ++number_;
    *line = l;
    return true;
  }
  int number() const { return number_; }

 private:
  absl::string_view text_;
  size_t pos_ = 0;
  int number_ = 0;
};

absl::StatusOr<int64_t> ParseDimension(absl::string_view key, absl::string_view value, int line) {
  int64_t v = 0;
  if (!absl::SimpleAtoi(value, &v)) {
    return absl::InvalidArgumentError(
        absl::StrCat("MovingAI map line ", line, ": ", key, " '", value, "' is not an integer"));
  }
  if (v <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("MovingAI map line ", line, ": ", key, " must be > 0 (got ", v, ")"));
  }
  if (v > kMaxGridCells) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "MovingAI map: ", key, " ", v, " exceeds the limit of ", kMaxGridCells, " cells"));
  }
  return v;
}

bool MovingAiPassable(char c) { return c == '.' || c == 'G' || c == 'S'; }

// ---- ROS -----------------------------------------------------------------

enum class RosMode { kTrinary, kScale, kRaw };

struct RosMeta {
  std::string image;
  double resolution = 0;
  Vec2 origin{0, 0};
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  RosMode mode = RosMode::kTrinary;
};

absl::StatusOr<YAML::Node> LoadYaml(absl::string_view yaml) {
  if (yaml.size() > kMaxRosYamlBytes) return TooLarge("ROS YAML", yaml.size(), kMaxRosYamlBytes);
  try {
    YAML::Node root = YAML::Load(std::string(yaml));
    if (!root.IsMap()) return absl::InvalidArgumentError("ROS YAML: expected a mapping of keys");
    return root;
  } catch (const YAML::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("ROS YAML: ", e.what()));
  }
}

absl::StatusOr<double> YamlDouble(const YAML::Node& node, absl::string_view what) {
  double v = 0;
  try {
    if (!node.IsScalar()) throw YAML::BadConversion(node.Mark());
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    return absl::InvalidArgumentError(absl::StrCat("ROS YAML: ", what, " is not a number"));
  }
  if (!std::isfinite(v)) {
    return absl::InvalidArgumentError(absl::StrCat("ROS YAML: ", what, " must be finite"));
  }
  return v;
}

absl::StatusOr<std::string> YamlImage(const YAML::Node& root) {
  const YAML::Node n = root["image"];
  if (!n) return absl::InvalidArgumentError("ROS YAML: missing key 'image'");
  std::string image;
  try {
    if (!n.IsScalar()) throw YAML::BadConversion(n.Mark());
    image = n.as<std::string>();
  } catch (const YAML::Exception&) {
    return absl::InvalidArgumentError("ROS YAML: 'image' must be a file name");
  }
  if (image.empty()) return absl::InvalidArgumentError("ROS YAML: 'image' is empty");
  return image;
}

// `origin: [x, y]` or `[x, y, yaw]` with yaw 0 (dpnav grids are
// axis-aligned).
absl::StatusOr<Vec2> YamlOrigin(const YAML::Node& root) {
  const YAML::Node origin = root["origin"];
  if (!origin) return absl::InvalidArgumentError("ROS YAML: missing key 'origin'");
  if (!origin.IsSequence() || (origin.size() != 3 && origin.size() != 2)) {
    return absl::InvalidArgumentError("ROS YAML: 'origin' must be [x, y, yaw]");
  }
  DPNAV_ASSIGN_OR_RETURN(double ox, YamlDouble(origin[0], "origin x"));
  DPNAV_ASSIGN_OR_RETURN(double oy, YamlDouble(origin[1], "origin y"));
  if (origin.size() == 3) {
    DPNAV_ASSIGN_OR_RETURN(double yaw, YamlDouble(origin[2], "origin yaw"));
    if (yaw != 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("ROS YAML: origin yaw ", yaw,
                       " is not supported (dpnav grids are axis-aligned; "
                       "rotate the start and goal instead)"));
    }
  }
  return Vec2(ox, oy);
}

// `negate`: 0, 1, true or false.
absl::StatusOr<bool> YamlNegate(const YAML::Node& n) {
  bool negate = false;
  bool ok = false;
  try {
    if (n.IsScalar()) {
      int v = 0;
      if (YAML::convert<int>::decode(n, v) && (v == 0 || v == 1)) {
        negate = v == 1;
        ok = true;
      } else {
        bool b = false;
        if (YAML::convert<bool>::decode(n, b)) {
          negate = b;
          ok = true;
        }
      }
    }
  } catch (const YAML::Exception&) {
    ok = false;
  }
  if (!ok) return absl::InvalidArgumentError("ROS YAML: 'negate' must be 0, 1, true or false");
  return negate;
}

// `mode`: trinary, scale or raw.
absl::StatusOr<RosMode> YamlMode(const YAML::Node& n) {
  std::string mode;
  try {
    if (!n.IsScalar()) throw YAML::BadConversion(n.Mark());
    mode = n.as<std::string>();
  } catch (const YAML::Exception&) {
    return absl::InvalidArgumentError("ROS YAML: 'mode' must be trinary, scale or raw");
  }
  if (mode == "trinary") return RosMode::kTrinary;
  if (mode == "scale") return RosMode::kScale;
  if (mode == "raw") return RosMode::kRaw;
  return absl::InvalidArgumentError(
      absl::StrCat("ROS YAML: unknown mode '", mode, "' (expected trinary, scale or raw)"));
}

absl::StatusOr<RosMeta> ParseRosYaml(absl::string_view yaml) {
  DPNAV_ASSIGN_OR_RETURN(YAML::Node root, LoadYaml(yaml));
  RosMeta m;
  DPNAV_ASSIGN_OR_RETURN(m.image, YamlImage(root));

  const YAML::Node res = root["resolution"];
  if (!res) return absl::InvalidArgumentError("ROS YAML: missing key 'resolution'");
  DPNAV_ASSIGN_OR_RETURN(m.resolution, YamlDouble(res, "resolution"));
  if (m.resolution <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("ROS YAML: resolution must be > 0 (got ", m.resolution, ")"));
  }

  DPNAV_ASSIGN_OR_RETURN(m.origin, YamlOrigin(root));

  if (const YAML::Node n = root["negate"]) {
    DPNAV_ASSIGN_OR_RETURN(m.negate, YamlNegate(n));
  }
  if (const YAML::Node n = root["occupied_thresh"]) {
    DPNAV_ASSIGN_OR_RETURN(m.occupied_thresh, YamlDouble(n, "occupied_thresh"));
  }
  if (const YAML::Node n = root["free_thresh"]) {
    DPNAV_ASSIGN_OR_RETURN(m.free_thresh, YamlDouble(n, "free_thresh"));
  }
  if (m.free_thresh < 0 || m.occupied_thresh > 1 || m.free_thresh > m.occupied_thresh) {
    return absl::InvalidArgumentError(
        absl::StrCat("ROS YAML: need 0 <= free_thresh <= occupied_thresh <= 1 (got free_thresh ",
                     m.free_thresh, ", occupied_thresh ", m.occupied_thresh, ")"));
  }
  if (const YAML::Node n = root["mode"]) {
    DPNAV_ASSIGN_OR_RETURN(m.mode, YamlMode(n));
  }
  return m;
}

// An image path a YAML may name: relative and inside the YAML's folder.
absl::Status CheckImagePath(const std::string& image) {
  const fs::path p(image);
  if (p.is_absolute() || p.has_root_name() || p.has_root_directory()) {
    return absl::PermissionDeniedError(
        absl::StrCat("ROS YAML: image path '", image,
                     "' is absolute; it must be relative to the YAML's "
                     "folder"));
  }
  const fs::path norm = p.lexically_normal();
  if (norm.empty() || *norm.begin() == ".." || norm == ".") {
    return absl::PermissionDeniedError(
        absl::StrCat("ROS YAML: image path '", image, "' escapes the YAML's folder"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::string_view MapFormatName(MapFormat format) {
  switch (format) {
    case MapFormat::kRectWorldJson:
      return "rect_world_json";
    case MapFormat::kMovingAi:
      return "movingai";
    case MapFormat::kRosYaml:
      return "ros_yaml";
  }
  return "unknown";
}

absl::StatusOr<MapFormat> MapFormatFromPath(absl::string_view path) {
  const std::string ext = absl::AsciiStrToLower(fs::path(std::string(path)).extension().string());
  if (ext == ".json") return MapFormat::kRectWorldJson;
  if (ext == ".map") return MapFormat::kMovingAi;
  if (ext == ".yaml" || ext == ".yml") return MapFormat::kRosYaml;
  return absl::InvalidArgumentError(absl::StrCat(
      "map file '", path, "': unknown extension (expected .json, .map, .yaml or .yml)"));
}

absl::StatusOr<RectWorld> ParseRectWorldJson(absl::string_view json) {
  if (json.size() > kMaxRectWorldJsonBytes) {
    return TooLarge("rectangle world JSON", json.size(), kMaxRectWorldJsonBytes);
  }
  dpnav::v1::RectWorld proto;
  google::protobuf::util::JsonParseOptions opts;
  opts.ignore_unknown_fields = false;
  const auto st = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), &proto, opts);
  if (!st.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("rectangle world JSON: ", std::string(st.message())));
  }
  if (static_cast<size_t>(proto.obstacles_size()) > kMaxObstacles) {
    return absl::ResourceExhaustedError(absl::StrCat("rectangle world: ", proto.obstacles_size(),
                                                     " obstacles exceed the limit of ",
                                                     kMaxObstacles));
  }
  RectWorld w;
  w.name = proto.name();
  w.width = proto.width();
  w.height = proto.height();
  w.obstacles.reserve(proto.obstacles_size());
  for (const auto& r : proto.obstacles()) {
    w.obstacles.push_back(Box{Vec2(r.min_x(), r.min_y()), Vec2(r.max_x(), r.max_y())});
  }
  DPNAV_RETURN_IF_ERROR(ValidateMap(Map(w)));
  return w;
}

std::string RectWorldToJson(const RectWorld& world) {
  dpnav::v1::RectWorld proto;
  proto.set_name(world.name);
  proto.set_width(world.width);
  proto.set_height(world.height);
  for (const Box& b : world.obstacles) {
    auto* r = proto.add_obstacles();
    r->set_min_x(b.min.x());
    r->set_min_y(b.min.y());
    r->set_max_x(b.max.x());
    r->set_max_y(b.max.y());
  }
  google::protobuf::util::JsonPrintOptions opts;
  opts.preserve_proto_field_names = true;
  opts.always_print_primitive_fields = true;
  std::string out;
  // Printing a well-formed message cannot fail.
  (void)google::protobuf::util::MessageToJsonString(proto, &out, opts);
  return out;
}

namespace {

// The size a MovingAI map's header gives ("type octile", "height H",
// "width W", in any order, then the line "map").
struct MovingAiSize {
  int64_t width = 0;
  int64_t height = 0;
};

absl::StatusOr<MovingAiSize> ParseMovingAiHeader(LineReader* reader) {
  LineReader& lines = *reader;
  absl::string_view line;
  std::optional<int64_t> width, height;
  bool have_type = false, have_map = false;
  while (lines.Next(&line)) {
    const absl::string_view l = absl::StripAsciiWhitespace(line);
    if (l.empty()) continue;
    if (l == "map") {
      have_map = true;
      break;
    }
    std::vector<absl::string_view> f = absl::StrSplit(l, absl::ByAnyChar(" \t"), absl::SkipEmpty());
    if (f.size() != 2) {
      return absl::InvalidArgumentError(absl::StrCat("MovingAI map line ", lines.number(),
                                                     ": expected 'key value' in the header"));
    }
    if (f[0] == "type") {
      if (have_type) return absl::InvalidArgumentError("MovingAI map: duplicate 'type'");
      if (f[1] != "octile") {
        return absl::InvalidArgumentError(
            absl::StrCat("MovingAI map: unsupported type '", f[1], "' (expected octile)"));
      }
      have_type = true;
    } else if (f[0] == "height" || f[0] == "width") {
      std::optional<int64_t>& slot = f[0] == "height" ? height : width;
      if (slot)
        return absl::InvalidArgumentError(absl::StrCat("MovingAI map: duplicate '", f[0], "'"));
      DPNAV_ASSIGN_OR_RETURN(slot, ParseDimension(f[0], f[1], lines.number()));
    } else {
      return absl::InvalidArgumentError(
          absl::StrCat("MovingAI map line ", lines.number(), ": unknown header key '", f[0], "'"));
    }
  }
  if (!have_type) return absl::InvalidArgumentError("MovingAI map: missing 'type octile'");
  if (!height || !width) return absl::InvalidArgumentError("MovingAI map: missing height or width");
  if (!have_map) return absl::InvalidArgumentError("MovingAI map: missing the 'map' line");
  return MovingAiSize{*width, *height};
}

}  // namespace

absl::StatusOr<OccupancyGrid> ParseMovingAiMap(absl::string_view text, std::string name,
                                               int64_t max_cells) {
  max_cells = std::min(max_cells, kMaxGridCells);
  if (text.size() > kMaxMapInputBytes)
    return TooLarge("MovingAI map", text.size(), kMaxMapInputBytes);
  LineReader lines(text);
  absl::string_view line;
  DPNAV_ASSIGN_OR_RETURN(const MovingAiSize size, ParseMovingAiHeader(&lines));
  const int64_t width = size.width, height = size.height;
  if (width * height > max_cells) {
    return absl::ResourceExhaustedError(absl::StrCat("MovingAI map: ", width, " x ", height,
                                                     " cells exceed the limit of ", max_cells,
                                                     " cells"));
  }
  // Every row needs at least width + 1 bytes (but the last may lack '\n').
  const size_t rest = text.size();  // Coarse upper bound, checked before allocating.
  if (static_cast<uint64_t>(width) * static_cast<uint64_t>(height) > rest) {
    return absl::InvalidArgumentError(absl::StrCat("MovingAI map: truncated: ", height, " rows of ",
                                                   width, " cells do not fit in ", rest, " bytes"));
  }
  OccupancyGrid g;
  g.name = std::move(name);
  g.width = static_cast<int>(width);
  g.height = static_cast<int>(height);
  g.resolution = 1.0;
  g.origin = Vec2(0, 0);
  g.blocked.resize(static_cast<size_t>(width * height));
  for (int j = 0; j < g.height; ++j) {
    if (!lines.Next(&line)) {
      return absl::InvalidArgumentError(
          absl::StrCat("MovingAI map: truncated: ", j, " of ", g.height, " rows"));
    }
    if (line.size() != static_cast<size_t>(g.width)) {
      return absl::InvalidArgumentError(absl::StrCat("MovingAI map line ", lines.number(), ": row ",
                                                     j, " has ", line.size(), " cells, expected ",
                                                     g.width));
    }
    uint8_t* row = g.blocked.data() + static_cast<size_t>(j) * g.width;
    for (int i = 0; i < g.width; ++i) row[i] = MovingAiPassable(line[i]) ? 0 : 1;
  }
  while (lines.Next(&line)) {
    if (!absl::StripAsciiWhitespace(line).empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("MovingAI map line ", lines.number(), ": more rows than height ", g.height));
    }
  }
  DPNAV_RETURN_IF_ERROR(ValidateMap(Map(g)));
  return g;
}

absl::StatusOr<std::string> RosYamlImagePath(absl::string_view yaml) {
  DPNAV_ASSIGN_OR_RETURN(YAML::Node root, LoadYaml(yaml));
  return YamlImage(root);
}

absl::StatusOr<OccupancyGrid> ParseRosMap(absl::string_view yaml, absl::string_view pgm_bytes,
                                          const MapReadOptions& options, std::string name) {
  DPNAV_ASSIGN_OR_RETURN(RosMeta meta, ParseRosYaml(yaml));
  if (pgm_bytes.size() > kMaxMapInputBytes) {
    return TooLarge("PGM image", pgm_bytes.size(), kMaxMapInputBytes);
  }
  auto img_or = io_internal::ParsePgm(pgm_bytes, std::min(options.max_cells, kMaxGridCells));
  if (!img_or.ok()) {
    return absl::Status(img_or.status().code(),
                        absl::StrCat("image '", meta.image, "': ", img_or.status().message()));
  }
  const io_internal::PgmImage& img = *img_or;

  // Cell state per pixel value: 0 free, 1 occupied, 2 unknown.
  std::vector<uint8_t> state(static_cast<size_t>(img.maxval) + 1);
  for (int v = 0; v <= img.maxval; ++v) {
    uint8_t s = 2;
    if (meta.mode == RosMode::kRaw) {
      const int occ = meta.negate ? img.maxval - v : v;
      s = occ == 0 ? 0 : occ <= 100 ? 1 : 2;
    } else {
      const double p = meta.negate ? static_cast<double>(v) / img.maxval
                                   : static_cast<double>(img.maxval - v) / img.maxval;
      if (p > meta.occupied_thresh) {
        s = 1;
      } else if (p < meta.free_thresh) {
        s = 0;
      } else {
        s = meta.mode == RosMode::kScale ? 1 : 2;
      }
    }
    state[v] = s;
  }
  const uint8_t unknown_blocked = options.unknown_is_free ? 0 : 1;

  OccupancyGrid g;
  g.name = std::move(name);
  g.width = img.width;
  g.height = img.height;
  g.resolution = meta.resolution;
  g.origin = meta.origin;
  g.blocked.resize(img.pixels.size());
  for (int r = 0; r < img.height; ++r) {
    const uint16_t* src = img.pixels.data() + static_cast<size_t>(r) * img.width;
    uint8_t* dst = g.blocked.data() + static_cast<size_t>(img.height - 1 - r) * img.width;
    for (int i = 0; i < img.width; ++i) {
      const uint8_t s = state[src[i]];
      dst[i] = s == 0 ? 0 : s == 1 ? 1 : unknown_blocked;
    }
  }
  DPNAV_RETURN_IF_ERROR(ValidateMap(Map(g)));
  return g;
}

absl::StatusOr<Map> DecodeMap(MapFormat format, absl::string_view data, absl::string_view image,
                              const MapReadOptions& options, std::string name) {
  if (data.size() > kMaxMapInputBytes) return TooLarge("map data", data.size(), kMaxMapInputBytes);
  if (format != MapFormat::kRosYaml && !image.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "map image bytes are only used with ROS YAML maps, not ", MapFormatName(format)));
  }
  switch (format) {
    case MapFormat::kRectWorldJson: {
      DPNAV_ASSIGN_OR_RETURN(RectWorld w, ParseRectWorldJson(data));
      if (!name.empty()) w.name = std::move(name);
      return Map(std::move(w));
    }
    case MapFormat::kMovingAi: {
      DPNAV_ASSIGN_OR_RETURN(OccupancyGrid g,
                             ParseMovingAiMap(data, std::move(name), options.max_cells));
      return Map(std::move(g));
    }
    case MapFormat::kRosYaml: {
      if (image.empty())
        return absl::InvalidArgumentError("ROS map: the PGM image bytes are empty");
      DPNAV_ASSIGN_OR_RETURN(OccupancyGrid g, ParseRosMap(data, image, options, std::move(name)));
      return Map(std::move(g));
    }
  }
  return absl::InvalidArgumentError("unknown map format");
}

absl::StatusOr<std::string> ReadFileWithLimit(const std::string& path, size_t max_bytes) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) {
    return absl::NotFoundError(absl::StrCat("cannot read '", path, "': no such file"));
  }
  if (fs::is_directory(st)) {
    return absl::InvalidArgumentError(absl::StrCat("cannot read '", path, "': is a directory"));
  }
  if (fs::is_regular_file(st)) {
    const uintmax_t size = fs::file_size(path, ec);
    if (!ec && size > max_bytes) {
      return TooLarge(absl::StrCat("file '", path, "'"), static_cast<size_t>(size), max_bytes);
    }
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    return absl::PermissionDeniedError(
        absl::StrCat("cannot open '", path, "': ", std::strerror(err)));
  }
  // Read in chunks so a non-regular file (a pipe) is capped too.
  std::string out;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof(buf));
    const std::streamsize got = in.gcount();
    if (got <= 0) break;
    if (out.size() + static_cast<size_t>(got) > max_bytes) {
      return TooLarge(absl::StrCat("file '", path, "'"), out.size() + got, max_bytes);
    }
    out.append(buf, static_cast<size_t>(got));
  }
  if (in.bad()) return absl::DataLossError(absl::StrCat("error reading '", path, "'"));
  return out;
}

absl::StatusOr<Map> ReadMapFile(const std::string& path, const MapReadOptions& options) {
  DPNAV_ASSIGN_OR_RETURN(MapFormat format, MapFormatFromPath(path));
  const fs::path p(path);
  std::string stem = p.stem().string();
  auto with_path = [&](const absl::Status& s) {
    return absl::Status(s.code(), absl::StrCat(path, ": ", s.message()));
  };
  switch (format) {
    case MapFormat::kRectWorldJson: {
      auto data = ReadFileWithLimit(path, kMaxRectWorldJsonBytes);
      if (!data.ok()) return data.status();
      auto m = DecodeMap(format, *data, "", options, std::move(stem));
      if (!m.ok()) return with_path(m.status());
      return m;
    }
    case MapFormat::kMovingAi: {
      auto data = ReadFileWithLimit(path, kMaxMapInputBytes);
      if (!data.ok()) return data.status();
      auto m = DecodeMap(format, *data, "", options, std::move(stem));
      if (!m.ok()) return with_path(m.status());
      return m;
    }
    case MapFormat::kRosYaml: {
      auto yaml = ReadFileWithLimit(path, kMaxRosYamlBytes);
      if (!yaml.ok()) return yaml.status();
      auto image = RosYamlImagePath(*yaml);
      if (!image.ok()) return with_path(image.status());
      if (!options.allow_any_image_path) {
        const absl::Status s = CheckImagePath(*image);
        if (!s.ok()) return with_path(s);
      }
      const fs::path img_path =
          fs::path(*image).is_absolute() ? fs::path(*image) : p.parent_path() / fs::path(*image);
      auto pgm = ReadFileWithLimit(img_path.string(), kMaxMapInputBytes);
      if (!pgm.ok()) return with_path(pgm.status());
      auto m = DecodeMap(format, *yaml, *pgm, options, std::move(stem));
      if (!m.ok()) return with_path(m.status());
      return m;
    }
  }
  return absl::InvalidArgumentError("unknown map format");
}

}  // namespace dpnav
