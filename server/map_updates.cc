#include "server/map_updates.h"

#include <cmath>

#include "absl/strings/str_format.h"
#include "server/request_validation.h"

namespace dpnav::server {
namespace {

absl::Status CheckBoxes(const google::protobuf::RepeatedPtrField<v1::Rectangle>& boxes,
                        const char* what) {
  for (int i = 0; i < boxes.size(); ++i) {
    const v1::Rectangle& r = boxes[i];
    if (!std::isfinite(r.min_x()) || !std::isfinite(r.min_y()) || !std::isfinite(r.max_x()) ||
        !std::isfinite(r.max_y())) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s[%d]: coordinates must be finite", what, i));
    }
    if (!(r.min_x() < r.max_x()) || !(r.min_y() < r.max_y())) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s[%d]: needs min_x < max_x and min_y < max_y (got %g,%g,%g,%g)", what,
                          i, r.min_x(), r.min_y(), r.max_x(), r.max_y()));
    }
  }
  return absl::OkStatus();
}

std::vector<Box> BoxesFromProto(const google::protobuf::RepeatedPtrField<v1::Rectangle>& boxes) {
  std::vector<Box> out;
  out.reserve(boxes.size());
  for (const v1::Rectangle& r : boxes) {
    out.push_back(Box{Vec2(r.min_x(), r.min_y()), Vec2(r.max_x(), r.max_y())});
  }
  return out;
}

void BoxesToProto(const std::vector<Box>& boxes,
                  google::protobuf::RepeatedPtrField<v1::Rectangle>* out) {
  for (const Box& b : boxes) {
    v1::Rectangle* r = out->Add();
    r->set_min_x(b.min.x());
    r->set_min_y(b.min.y());
    r->set_max_x(b.max.x());
    r->set_max_y(b.max.y());
  }
}

}  // namespace

absl::Status CheckUpdateMap(const v1::UpdateMapRequest& request) {
  if (absl::Status s = CheckMapId(request.map_id()); !s.ok()) return s;
  const size_t boxes = static_cast<size_t>(request.block_size() + request.clear_size());
  if (boxes == 0) {
    return absl::InvalidArgumentError("an update needs at least one block or clear box");
  }
  if (boxes > kMaxEditBoxes) {
    return absl::ResourceExhaustedError(
        absl::StrFormat("an update holds at most %d boxes (got %d)", kMaxEditBoxes, boxes));
  }
  if (absl::Status s = CheckBoxes(request.block(), "block"); !s.ok()) return s;
  if (absl::Status s = CheckBoxes(request.clear(), "clear"); !s.ok()) return s;
  const double ttl = request.ttl_seconds();
  if (!std::isfinite(ttl) || ttl < 0 || ttl > absl::ToDoubleSeconds(kMaxUpdateTtl)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("ttl_seconds must be finite, >= 0 and at most %g (got %g)",
                        absl::ToDoubleSeconds(kMaxUpdateTtl), ttl));
  }
  return absl::OkStatus();
}

MapEdit EditFromProto(const v1::UpdateMapRequest& request) {
  MapEdit edit;
  edit.block = BoxesFromProto(request.block());
  edit.clear = BoxesFromProto(request.clear());
  return edit;
}

absl::Duration TtlFromProto(const v1::UpdateMapRequest& request) {
  return absl::Seconds(request.ttl_seconds());
}

void ToProtoVersion(const MapVersion& version, v1::MapInfo* info) {
  if (!version.is_version()) return;
  info->set_parent_id(version.parent_id);
  info->set_base_id(version.base_id);
  info->set_version(version.number);
  BoxesToProto(version.changes.block, info->mutable_blocked());
  BoxesToProto(version.changes.clear, info->mutable_cleared());
  info->set_expires_unix_ms(version.expires_unix_ms);
}

}  // namespace dpnav::server
