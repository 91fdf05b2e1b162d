// Proto ⇄ core conversions shared by the adapters and the client stubs.
#ifndef HELM_COMMON_RPC_CONVERT_H_
#define HELM_COMMON_RPC_CONVERT_H_

#include "absl/status/statusor.h"
#include "common/grid.h"
#include "common/scan.h"
#include "helm/v1/types.pb.h"

namespace helm::rpc {

inline v1::Point2 ToProto(const Point2& p) {
  v1::Point2 out;
  out.set_x(p.x);
  out.set_y(p.y);
  return out;
}
inline Point2 FromProto(const v1::Point2& p) { return {p.x(), p.y()}; }

void ToProto(const Grid& grid, v1::Grid* out);
// INVALID_ARGUMENT naming `field` if the sizes are not positive, the cell bytes do not match them,
// or the cell size is not 0.4 m.
absl::StatusOr<Grid> FromProto(const v1::Grid& grid, const char* field);

// Scans carry cell indices of a grid `width` cells wide; without `rays`, only the cells.
void ToProto(const Scan& scan, int width, v1::Scan* out, bool rays = true);
// INVALID_ARGUMENT naming `field` for indices outside a width × height grid or mismatched values.
absl::StatusOr<Scan> FromProto(const v1::Scan& scan, int width, int height, const char* field);

}  // namespace helm::rpc

#endif  // HELM_COMMON_RPC_CONVERT_H_
