// Reading map files into dpnav.v1.EncodedMap (the server decodes them, so the
// client library needs no planning code).
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "dpnav/client.h"
#include "yaml-cpp/yaml.h"

namespace dpnav {
namespace {

namespace fs = std::filesystem;

// Larger files cannot be sent anyway (the server's message limit is far
// below this); refusing early avoids reading a huge file into memory.
constexpr uintmax_t kMaxMapFileBytes = uintmax_t{1} << 30;

absl::StatusOr<std::string> ReadFile(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    return absl::NotFoundError(absl::StrCat("no such file: ", path.string()));
  }
  if (!fs::is_regular_file(path, ec)) {
    return absl::InvalidArgumentError(absl::StrCat("not a regular file: ", path.string()));
  }
  uintmax_t size = fs::file_size(path, ec);
  if (ec) return absl::InvalidArgumentError(absl::StrCat("cannot stat ", path.string()));
  if (size > kMaxMapFileBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat(path.string(), " is too large (", size, " bytes)"));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::PermissionDeniedError(absl::StrCat("cannot open ", path.string()));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return absl::DataLossError(absl::StrCat("error reading ", path.string()));
  return buffer.str();
}

}  // namespace

absl::StatusOr<v1::Map> ReadEncodedMapFile(const std::string& path_string) {
  const fs::path path(path_string);
  const std::string ext = absl::AsciiStrToLower(path.extension().string());
  v1::Map map;
  map.set_name(path.stem().string());
  v1::EncodedMap* encoded = map.mutable_encoded();
  if (ext == ".json") {
    encoded->set_format(v1::EncodedMap::FORMAT_RECT_WORLD_JSON);
  } else if (ext == ".map") {
    encoded->set_format(v1::EncodedMap::FORMAT_MOVINGAI);
  } else if (ext == ".yaml" || ext == ".yml") {
    encoded->set_format(v1::EncodedMap::FORMAT_ROS_YAML);
  } else {
    return absl::InvalidArgumentError(
        absl::StrCat("unknown map file type '", ext, "' (", path_string,
                     "): expected .json (rectangle world), .map (MovingAI) or .yaml (ROS map)"));
  }
  auto data = ReadFile(path);
  if (!data.ok()) return data.status();
  encoded->set_data(*std::move(data));
  if (encoded->format() != v1::EncodedMap::FORMAT_ROS_YAML) return map;

  // A ROS map: the YAML names its image, relative to the YAML's folder.
  std::string image;
  try {
    YAML::Node root = YAML::Load(encoded->data());
    if (!root.IsMap() || !root["image"] || !root["image"].IsScalar()) {
      return absl::InvalidArgumentError(
          absl::StrCat(path_string, ": a ROS map YAML needs an 'image' entry"));
    }
    image = root["image"].as<std::string>();
  } catch (const YAML::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(path_string, ": bad YAML: ", e.what()));
  }
  if (image.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(path_string, ": empty 'image' entry"));
  }
  fs::path image_path(image);
  // As core's map reader (README "Maps by extension"): the image lives in
  // the YAML's folder, so a YAML from elsewhere cannot make this client read
  // (and send to a server) an arbitrary file.
  if (image_path.is_absolute() || image_path.has_root_name() || image_path.has_root_directory()) {
    return absl::PermissionDeniedError(absl::StrCat(
        path_string, ": image path '", image, "' is absolute; it must be relative to the YAML"));
  }
  const fs::path normal = image_path.lexically_normal();
  if (normal.empty() || normal == "." || *normal.begin() == "..") {
    return absl::PermissionDeniedError(
        absl::StrCat(path_string, ": image path '", image, "' escapes the YAML's folder"));
  }
  image_path = path.parent_path() / image_path;
  auto image_bytes = ReadFile(image_path);
  if (!image_bytes.ok()) {
    return absl::Status(image_bytes.status().code(), absl::StrCat("image of ", path_string, ": ",
                                                                  image_bytes.status().message()));
  }
  encoded->set_image(*std::move(image_bytes));
  return map;
}

}  // namespace dpnav
