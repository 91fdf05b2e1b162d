#include "services/preference/preference_proto.h"

#include <string>

#include "absl/strings/str_cat.h"

namespace helm {
namespace {

void RegionToProto(const PreferenceRegion& r, v1::PreferenceRegion* out) {
  out->set_name(r.name);
  out->set_frame(r.frame == PreferenceRegion::Frame::kWorld ? v1::PreferenceRegion::FRAME_WORLD
                                                            : v1::PreferenceRegion::FRAME_EXTENT);
  if (r.shape == PreferenceRegion::Shape::kDisc) {
    out->set_shape(v1::PreferenceRegion::SHAPE_DISC);
    out->set_cx(r.cx);
    out->set_cy(r.cy);
    out->set_radius(r.radius);
  } else {
    out->set_shape(v1::PreferenceRegion::SHAPE_BOX);
    out->set_x0(r.x0);
    out->set_y0(r.y0);
    out->set_x1(r.x1);
    out->set_y1(r.y1);
  }
  out->set_weight(r.weight);
}

absl::StatusOr<PreferenceRegion> RegionFromProto(const v1::PreferenceRegion& r,
                                                 const std::string& path) {
  PreferenceRegion out;
  out.name = r.name();
  switch (r.frame()) {
    case v1::PreferenceRegion::FRAME_UNSPECIFIED:
    case v1::PreferenceRegion::FRAME_EXTENT:
      out.frame = PreferenceRegion::Frame::kExtent;
      break;
    case v1::PreferenceRegion::FRAME_WORLD:
      out.frame = PreferenceRegion::Frame::kWorld;
      break;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat(path, ".frame: unknown value ", r.frame(), "; FRAME_EXTENT or FRAME_WORLD"));
  }
  switch (r.shape()) {
    case v1::PreferenceRegion::SHAPE_UNSPECIFIED:
    case v1::PreferenceRegion::SHAPE_BOX:
      out.shape = PreferenceRegion::Shape::kBox;
      out.x0 = r.x0();
      out.y0 = r.y0();
      out.x1 = r.x1();
      out.y1 = r.y1();
      break;
    case v1::PreferenceRegion::SHAPE_DISC:
      out.shape = PreferenceRegion::Shape::kDisc;
      out.cx = r.cx();
      out.cy = r.cy();
      out.radius = r.radius();
      break;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat(path, ".shape: unknown value ", r.shape(), "; SHAPE_BOX or SHAPE_DISC"));
  }
  out.weight = r.weight() == 0 ? 1.0 : r.weight();
  return out;
}

}  // namespace

void ToProto(const StructuredPreference& p, v1::StructuredPreference* out) {
  out->set_text(p.text);
  for (const PreferenceStage& s : p.stages) {
    v1::PreferenceStage* stage = out->add_stages();
    for (const PreferenceRegion& r : s.regions) RegionToProto(r, stage->add_regions());
  }
  for (const PreferenceRegion& r : p.avoid) RegionToProto(r, out->add_avoid());
  out->set_avoid_revisit(p.avoid_revisit);
  out->set_prioritize_unknown(p.prioritize_unknown);
  for (const std::string& w : p.unused) out->add_unused(w);
}

absl::StatusOr<StructuredPreference> FromProto(const v1::StructuredPreference& p,
                                               const char* field) {
  StructuredPreference out;
  if (absl::Status s = CheckPreferenceText(p.text()); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".text: ", s.message()));
  }
  out.text = p.text();
  for (int i = 0; i < p.stages_size(); ++i) {
    PreferenceStage& stage = out.stages.emplace_back();
    for (int k = 0; k < p.stages(i).regions_size(); ++k) {
      absl::StatusOr<PreferenceRegion> r = RegionFromProto(
          p.stages(i).regions(k), absl::StrCat(field, ".stages[", i, "].regions[", k, "]"));
      if (!r.ok()) return r.status();
      stage.regions.push_back(std::move(*r));
    }
  }
  for (int k = 0; k < p.avoid_size(); ++k) {
    absl::StatusOr<PreferenceRegion> r =
        RegionFromProto(p.avoid(k), absl::StrCat(field, ".avoid[", k, "]"));
    if (!r.ok()) return r.status();
    out.avoid.push_back(std::move(*r));
  }
  out.avoid_revisit = p.avoid_revisit();
  out.prioritize_unknown = p.prioritize_unknown();
  // The unused words are the text's words: no more of them, nor longer ones, than it can hold.
  int64_t unused_bytes = 0;
  for (const std::string& w : p.unused()) unused_bytes += static_cast<int64_t>(w.size());
  if (unused_bytes > static_cast<int64_t>(kMaxPreferenceTextBytes)) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".unused: ", unused_bytes,
                                                   " bytes of words; at most ",
                                                   kMaxPreferenceTextBytes, " (the text's limit)"));
  }
  out.unused.assign(p.unused().begin(), p.unused().end());
  return out;
}

absl::Status ReadOptionalPreference(bool present, const v1::StructuredPreference& p,
                                    const char* field, std::optional<StructuredPreference>* out) {
  out->reset();
  if (!present) return absl::OkStatus();
  absl::StatusOr<StructuredPreference> r = FromProto(p, field);
  if (!r.ok()) return r.status();
  *out = std::move(*r);
  return absl::OkStatus();
}

absl::Status ReadPreferenceRegions(bool present, const v1::StructuredPreference& p,
                                   const std::string& text,
                                   std::optional<StructuredPreference>* out) {
  constexpr char kField[] = "preference_regions";
  out->reset();
  if (absl::Status s = CheckPreferenceText(text); !s.ok()) return s;
  std::optional<StructuredPreference> r;
  if (absl::Status s = ReadOptionalPreference(present, p, kField, &r); !s.ok() || !r) return s;
  if (absl::Status valid = ValidatePreference(*r); !valid.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(kField, ".", valid.message()));
  }
  auto world = [&](const std::vector<PreferenceRegion>& rs, const std::string& path) {
    for (size_t k = 0; k < rs.size(); ++k) {
      if (rs[k].frame != PreferenceRegion::Frame::kWorld) {
        return absl::InvalidArgumentError(
            absl::StrCat(kField, ".", path, "[", k,
                         "]: regions here are resolved to world metres; set frame FRAME_WORLD"));
      }
    }
    return absl::OkStatus();
  };
  for (size_t i = 0; i < r->stages.size(); ++i) {
    if (absl::Status s = world(r->stages[i].regions, absl::StrCat("stages[", i, "].regions"));
        !s.ok()) {
      return s;
    }
  }
  if (absl::Status s = world(r->avoid, "avoid"); !s.ok()) return s;
  r->text = text;
  *out = std::move(*r);
  return absl::OkStatus();
}

}  // namespace helm
