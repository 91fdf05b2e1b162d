// Python/NumPy float semantics that the benchmark protocol (§0) depends on.
//
// The original environment is Python; several of its results (window bounds, lattice bounds,
// voxel keys, world coordinates) depend on exactly how Python rounds and divides floats. These
// helpers reproduce that arithmetic bit for bit. All functions are pure and thread-safe.
#ifndef HELM_COMMON_PYFLOAT_H_
#define HELM_COMMON_PYFLOAT_H_

#include <cmath>
#include <cstdint>
#include <string>

namespace helm {

// Round to nearest, ties to even (NumPy's rint / np.round with 0 decimals).
inline double Rint(double v) { return std::nearbyint(v); }

// np.round(v, 1): multiply by ten, round half to even, divide by ten.
inline double R1(double v) { return std::nearbyint(v * 10.0) / 10.0; }

// np.round(v, n) for small positive n.
inline double RoundDecimals(double v, int n) {
  const double scale = std::pow(10.0, n);
  return std::nearbyint(v * scale) / scale;
}

// Round toward zero, as a C cast / numpy astype(int).
inline int64_t Trunc(double v) { return static_cast<int64_t>(v); }

// Python's float floor division and modulo (CPython float_divmod), which differ from
// floor(a / b): PyFloorDiv(48, 0.4) == 119 while floor(48 / 0.4) == 120.
struct PyDivMod {
  double div;
  double mod;
};
inline PyDivMod PyDivmod(double a, double b) {
  double mod = std::fmod(a, b);
  double div = (a - mod) / b;
  if (mod != 0.0) {
    if ((b < 0) != (mod < 0)) {
      mod += b;
      div -= 1.0;
    }
  } else {
    mod = std::copysign(0.0, b);
  }
  double floordiv;
  if (div != 0.0) {
    floordiv = std::floor(div);
    if (div - floordiv > 0.5) floordiv += 1.0;
  } else {
    floordiv = std::copysign(0.0, a / b);
  }
  return {floordiv, mod};
}
inline double PyFloorDiv(double a, double b) { return PyDivmod(a, b).div; }
inline double PyMod(double a, double b) { return PyDivmod(a, b).mod; }

// Python's repr() of a float ("0.0", "-47.6", "649.23732"): the shortest string that round-trips.
std::string PyRepr(double v);

}  // namespace helm

#endif  // HELM_COMMON_PYFLOAT_H_
