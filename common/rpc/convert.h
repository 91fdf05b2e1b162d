// Proto ⇄ core conversions shared by the adapters and the client stubs.
#ifndef HELM_COMMON_RPC_CONVERT_H_
#define HELM_COMMON_RPC_CONVERT_H_

#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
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
// INVALID_ARGUMENT naming `field` unless both coordinates are finite metres within 1e6.
absl::Status CheckPoint(const Point2& p, absl::string_view field);
// CheckPoint for each item's position(item), named "field[i]".
template <typename T, typename Position>
absl::Status CheckPoints(const std::vector<T>& items, Position position, absl::string_view field) {
  for (size_t i = 0; i < items.size(); ++i) {
    if (absl::Status s = CheckPoint(position(items[i]), absl::StrCat(field, "[", i, "]"));
        !s.ok()) {
      return s;
    }
  }
  return absl::OkStatus();
}

void ToProto(const Grid& grid, v1::Grid* out);
// INVALID_ARGUMENT naming `field` if the sizes are not 1..4096, the cell bytes do not match them
// or hold other values than the protocol's, the origin is not finite, or the cell size is not
// 0.4 m (0: unset, the same).
absl::StatusOr<Grid> FromProto(const v1::Grid& grid, const char* field);

// Scans carry cell indices of a grid `width` cells wide; without `rays`, only the cells.
void ToProto(const Scan& scan, int width, v1::Scan* out, bool rays = true);
// INVALID_ARGUMENT naming `field` for indices outside a width × height grid or mismatched values.
absl::StatusOr<Scan> FromProto(const v1::Scan& scan, int width, int height, const char* field);

}  // namespace helm::rpc

#endif  // HELM_COMMON_RPC_CONVERT_H_
