#include "common/pyfloat.h"

#include <charconv>
#include <cmath>

namespace helm {

std::string PyRepr(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const double a = std::fabs(v);
  const bool scientific = a != 0.0 && (a >= 1e16 || a < 1e-4);
  auto res = std::to_chars(buf, buf + sizeof(buf), v,
                           scientific ? std::chars_format::scientific : std::chars_format::fixed);
  std::string s(buf, res.ptr);
  if (!scientific && s.find('.') == std::string::npos) s += ".0";
  return s;
}

}  // namespace helm
