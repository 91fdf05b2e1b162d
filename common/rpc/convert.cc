#include "common/rpc/convert.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace helm::rpc {

void ToProto(const Grid& grid, v1::Grid* out) {
  out->set_width(grid.width());
  out->set_height(grid.height());
  out->set_origin_x(grid.origin_x());
  out->set_origin_y(grid.origin_y());
  out->set_cell_size_m(kCellSize);
  out->set_cells(reinterpret_cast<const char*>(grid.cells().data()), grid.cells().size());
}

absl::Status CheckPoint(const Point2& p, absl::string_view field) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || std::fabs(p.x) > 1e6 || std::fabs(p.y) > 1e6) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": (", p.x, ", ", p.y, ") must be finite metres within 1e6"));
  }
  return absl::OkStatus();
}

absl::StatusOr<Grid> FromProto(const v1::Grid& g, const char* field) {
  constexpr int kMaxSide = 4096;  // the simulation's largest map
  if (g.width() <= 0 || g.height() <= 0 || g.width() > kMaxSide || g.height() > kMaxSide) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": width and height must be 1..",
                                                   kMaxSide, " cells each, got ", g.width(), "x",
                                                   g.height()));
  }
  if (absl::Status s = CheckPoint({g.origin_x(), g.origin_y()}, absl::StrCat(field, ".origin"));
      !s.ok()) {
    return s;
  }
  if (static_cast<int64_t>(g.cells().size()) != static_cast<int64_t>(g.width()) * g.height()) {
    return absl::InvalidArgumentError(absl::StrCat(
        field, ".cells: ", g.cells().size(), " bytes for a ", g.width(), "x", g.height(), " grid"));
  }
  if (absl::Status s = CheckCellValues(reinterpret_cast<const uint8_t*>(g.cells().data()),
                                       g.cells().size(), absl::StrCat(field, ".cells"));
      !s.ok()) {
    return s;
  }
  if (g.cell_size_m() != 0 && !(std::fabs(g.cell_size_m() - kCellSize) <= 1e-9)) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ".cell_size_m: only 0.4 m cells are supported, got ", g.cell_size_m()));
  }
  Grid out(g.width(), g.height(), kUnknown, g.origin_x(), g.origin_y());
  std::copy(g.cells().begin(), g.cells().end(), out.mutable_cells().begin());
  return out;
}

void ToProto(const Scan& scan, int width, v1::Scan* out, bool rays) {
  out->mutable_origin()->set_col(scan.origin.c);
  out->mutable_origin()->set_row(scan.origin.r);
  out->mutable_cell_index()->Reserve(scan.cells.size());
  for (const Cell& c : scan.cells) out->add_cell_index(static_cast<uint32_t>(c.r * width + c.c));
  out->set_values(reinterpret_cast<const char*>(scan.values.data()), scan.values.size());
  if (!rays) return;
  out->mutable_ray_aim_col()->Reserve(scan.ray_aims.size());
  out->mutable_ray_aim_row()->Reserve(scan.ray_aims.size());
  for (const Cell& c : scan.ray_aims) {
    out->add_ray_aim_col(c.c);
    out->add_ray_aim_row(c.r);
  }
  out->mutable_ray_length()->Add(scan.ray_lengths.begin(), scan.ray_lengths.end());
  out->set_ray_hit(reinterpret_cast<const char*>(scan.ray_hit.data()), scan.ray_hit.size());
}

absl::StatusOr<Scan> FromProto(const v1::Scan& s, int width, int height, const char* field) {
  if (static_cast<int>(s.values().size()) != s.cell_index_size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        field, ": ", s.cell_index_size(), " cell indices but ", s.values().size(), " values"));
  }
  Scan out;
  out.origin = {s.origin().col(), s.origin().row()};
  out.cells.reserve(s.cell_index_size());
  const uint64_t n = static_cast<uint64_t>(width) * height;
  for (uint32_t idx : s.cell_index()) {
    if (idx >= n) {
      return absl::InvalidArgumentError(absl::StrCat(
          field, ".cell_index: ", idx, " is outside the ", width, "x", height, " map"));
    }
    out.cells.push_back({static_cast<int>(idx % width), static_cast<int>(idx / width)});
  }
  out.values.assign(s.values().begin(), s.values().end());
  const int rays = s.ray_aim_col_size();
  if (s.ray_aim_row_size() != rays || s.ray_length_size() != rays ||
      static_cast<int>(s.ray_hit().size()) != rays) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": ray_aim_col, ray_aim_row, ray_length and ray_hit differ in length"));
  }
  out.ray_aims.reserve(rays);
  for (int k = 0; k < rays; ++k) {
    if (s.ray_length(k) > 4u * (width + height)) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".ray_length[", k, "]: too long"));
    }
    out.ray_aims.push_back({s.ray_aim_col(k), s.ray_aim_row(k)});
  }
  out.ray_lengths.assign(s.ray_length().begin(), s.ray_length().end());
  out.ray_hit.assign(s.ray_hit().begin(), s.ray_hit().end());
  return out;
}

}  // namespace helm::rpc
