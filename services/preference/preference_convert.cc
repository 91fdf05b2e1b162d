#include "services/preference/preference_convert.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace helm {
namespace {

void RegionToProto(const PreferenceRegion& r, v1::WorldRegion* out) {
  out->set_name(r.name);
  out->set_weight(r.weight);
  if (r.shape == PreferenceRegion::Shape::kDisc) {
    v1::WorldDisc* d = out->mutable_disc();
    d->mutable_centre()->set_x(r.cx);
    d->mutable_centre()->set_y(r.cy);
    d->set_radius_m(r.radius);
  } else {
    v1::WorldBox* b = out->mutable_box();
    b->set_x0(r.x0);
    b->set_y0(r.y0);
    b->set_x1(r.x1);
    b->set_y1(r.y1);
  }
}

absl::StatusOr<PreferenceRegion> RegionFromProto(const v1::WorldRegion& p,
                                                 const std::string& field) {
  PreferenceRegion r;
  r.name = p.name();
  r.frame = PreferenceRegion::Frame::kWorld;
  r.weight = p.weight() == 0 ? 1.0 : p.weight();
  auto finite = [](std::initializer_list<double> vs) {
    for (double v : vs) {
      if (!std::isfinite(v)) return false;
    }
    return true;
  };
  if (p.has_box()) {
    const v1::WorldBox& b = p.box();
    if (!finite({b.x0(), b.y0(), b.x1(), b.y1()}) || b.x0() > b.x1() || b.y0() > b.y1()) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".box: needs finite metres with x0 <= x1 and y0 <= y1"));
    }
    r.shape = PreferenceRegion::Shape::kBox;
    r.x0 = b.x0();
    r.y0 = b.y0();
    r.x1 = b.x1();
    r.y1 = b.y1();
  } else if (p.has_disc()) {
    const v1::WorldDisc& d = p.disc();
    if (!finite({d.centre().x(), d.centre().y(), d.radius_m()}) || !(d.radius_m() > 0)) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".disc: needs a finite centre and a positive radius_m"));
    }
    r.shape = PreferenceRegion::Shape::kDisc;
    r.cx = d.centre().x();
    r.cy = d.centre().y();
    r.radius = d.radius_m();
  } else {
    return absl::InvalidArgumentError(absl::StrCat(field, ": give a box or a disc"));
  }
  return r;
}

}  // namespace

void ToProto(const StructuredPreference& world, v1::WorldPreference* out) {
  for (const PreferenceStage& s : world.stages) {
    v1::WorldStage* st = out->add_stages();
    for (const PreferenceRegion& r : s.regions) RegionToProto(r, st->add_regions());
  }
  for (const PreferenceRegion& r : world.avoid) RegionToProto(r, out->add_avoid());
  out->set_avoid_revisit(world.avoid_revisit);
  out->set_prioritize_unknown(world.prioritize_unknown);
  for (const std::string& w : world.unused) out->add_unused(w);
}

absl::StatusOr<StructuredPreference> FromProto(const v1::WorldPreference& p,
                                               const std::string& field) {
  StructuredPreference out;
  for (int i = 0; i < p.stages_size(); ++i) {
    const std::string stage = absl::StrCat(field, ".stages[", i, "]");
    if (p.stages(i).regions_size() == 0) {
      return absl::InvalidArgumentError(absl::StrCat(stage, ": a stage needs a region"));
    }
    PreferenceStage s;
    for (int k = 0; k < p.stages(i).regions_size(); ++k) {
      absl::StatusOr<PreferenceRegion> r =
          RegionFromProto(p.stages(i).regions(k), absl::StrCat(stage, ".regions[", k, "]"));
      if (!r.ok()) return r.status();
      s.regions.push_back(std::move(*r));
    }
    out.stages.push_back(std::move(s));
  }
  for (int k = 0; k < p.avoid_size(); ++k) {
    absl::StatusOr<PreferenceRegion> r =
        RegionFromProto(p.avoid(k), absl::StrCat(field, ".avoid[", k, "]"));
    if (!r.ok()) return r.status();
    out.avoid.push_back(std::move(*r));
  }
  out.avoid_revisit = p.avoid_revisit();
  out.prioritize_unknown = p.prioritize_unknown();
  out.unused.assign(p.unused().begin(), p.unused().end());
  return out;
}

absl::Status ReadPreferenceRegions(bool present, const v1::WorldPreference& p,
                                   const std::string& text,
                                   std::optional<StructuredPreference>* out) {
  out->reset();
  if (!present) return absl::OkStatus();
  absl::StatusOr<StructuredPreference> r = FromProto(p, "preference_regions");
  if (!r.ok()) return r.status();
  r->text = text;
  *out = std::move(*r);
  return absl::OkStatus();
}

}  // namespace helm
