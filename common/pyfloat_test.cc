#include "common/pyfloat.h"

#include <cmath>
#include <limits>

#include "gtest/gtest.h"

namespace helm {
namespace {

// Expected values below are Python 3 / NumPy results (`a // b`, `a % b`, `np.rint`,
// `np.round(x, 1)`, `repr(x)`), worked out by hand from the protocol's §0 definitions.

TEST(PyFloatTest, FloorDivDiffersFromFloorOfQuotient) {
  // 48 / 0.4 rounds to exactly 120.0, but 0.4 is slightly more than 2/5, so 48 // 0.4 == 119.
  EXPECT_EQ(std::floor(48.0 / 0.4), 120.0);
  EXPECT_EQ(PyFloorDiv(48.0, 0.4), 119.0);
  EXPECT_DOUBLE_EQ(PyMod(48.0, 0.4), 0.39999999999999736);
  // 1.0 // 0.1 == 9.0 (1.0 / 0.1 == 10.0).
  EXPECT_EQ(1.0 / 0.1, 10.0);
  EXPECT_EQ(PyFloorDiv(1.0, 0.1), 9.0);
  // 0.3 // 0.1 == 2.0.
  EXPECT_EQ(PyFloorDiv(0.3, 0.1), 2.0);
}

TEST(PyFloatTest, FloorDivAndModWithNegativeDividend) {
  // -47.6 // 4 == -12.0 and -47.6 % 4 == 0.3999999999999986 (sign of the divisor).
  EXPECT_EQ(PyFloorDiv(-47.6, 4.0), -12.0);
  EXPECT_EQ(PyMod(-47.6, 4.0), 0.3999999999999986);
  EXPECT_GT(PyMod(-47.6, 4.0), 0.0);
  // The window arithmetic of §5: -48 // 0.4 == -120, -47.6 // 0.4 == -119.
  EXPECT_EQ(PyFloorDiv(-48.0, 0.4), -120.0);
  EXPECT_EQ(PyFloorDiv(-47.6, 0.4), -119.0);
  EXPECT_EQ(PyFloorDiv(-64.0, 0.4), -160.0);
  // -7 // 2 == -4, -7 % 2 == 1.
  EXPECT_EQ(PyFloorDiv(-7.0, 2.0), -4.0);
  EXPECT_EQ(PyMod(-7.0, 2.0), 1.0);
  // Exact multiple: -44 % 4 == 0, -44 // 4 == -11.
  EXPECT_EQ(PyMod(-44.0, 4.0), 0.0);
  EXPECT_EQ(PyFloorDiv(-44.0, 4.0), -11.0);
}

TEST(PyFloatTest, FloorDivAndModWithNegativeDivisor) {
  // 7 // -2 == -4, 7 % -2 == -1 (sign of the divisor).
  EXPECT_EQ(PyFloorDiv(7.0, -2.0), -4.0);
  EXPECT_EQ(PyMod(7.0, -2.0), -1.0);
  // -7 // -2 == 3, -7 % -2 == -1.
  EXPECT_EQ(PyFloorDiv(-7.0, -2.0), 3.0);
  EXPECT_EQ(PyMod(-7.0, -2.0), -1.0);
}

TEST(PyFloatTest, SignedZeros) {
  // 0.0 // -1.0 == -0.0 and 0.0 % -1.0 == -0.0; -0.0 // 1.0 == -0.0 and -0.0 % 1.0 == 0.0.
  EXPECT_EQ(PyFloorDiv(0.0, -1.0), 0.0);
  EXPECT_TRUE(std::signbit(PyFloorDiv(0.0, -1.0)));
  EXPECT_TRUE(std::signbit(PyMod(0.0, -1.0)));
  EXPECT_TRUE(std::signbit(PyFloorDiv(-0.0, 1.0)));
  EXPECT_FALSE(std::signbit(PyMod(-0.0, 1.0)));
  // An exact positive multiple gives +0.0 modulo with a positive divisor.
  EXPECT_FALSE(std::signbit(PyMod(-44.0, 4.0)));
}

TEST(PyFloatTest, PositiveModuloOfNonMultiple) {
  // 16.4 // 4 == 4.0, 16.4 % 4 == 0.3999999999999986.
  EXPECT_EQ(PyFloorDiv(16.4, 4.0), 4.0);
  EXPECT_EQ(PyMod(16.4, 4.0), 0.3999999999999986);
  const PyDivMod dm = PyDivmod(-47.6, 0.4);
  EXPECT_EQ(dm.div, -119.0);
  EXPECT_DOUBLE_EQ(dm.mod, 1.2212453270876722e-15);
}

TEST(PyFloatTest, RintTiesToEven) {
  EXPECT_EQ(Rint(0.5), 0.0);
  EXPECT_EQ(Rint(1.5), 2.0);
  EXPECT_EQ(Rint(2.5), 2.0);
  EXPECT_EQ(Rint(3.5), 4.0);
  EXPECT_EQ(Rint(-1.5), -2.0);
  EXPECT_EQ(Rint(-2.5), -2.0);
  EXPECT_EQ(Rint(-0.5), 0.0);
  EXPECT_TRUE(std::signbit(Rint(-0.5)));  // np.rint(-0.5) == -0.0
  EXPECT_EQ(Rint(2.5000000000000004), 3.0);
  EXPECT_EQ(Rint(0.49999999999999994), 0.0);
}

TEST(PyFloatTest, R1IsRintOfTenfold) {
  // 0.25 * 10 == 2.5 exactly → rint 2 → 0.2.
  EXPECT_EQ(R1(0.25), 0.2);
  // 0.35 * 10 == 3.5 in double → rint 4 → 0.4 (Python's round(0.35, 1) would give 0.3).
  EXPECT_EQ(R1(0.35), 0.4);
  // 0.15 * 10 == 1.5 → 2 → 0.2; 0.05 * 10 == 0.5 → 0 → 0.0.
  EXPECT_EQ(R1(0.15), 0.2);
  EXPECT_EQ(R1(0.05), 0.0);
  EXPECT_EQ(R1(-0.25), -0.2);
  EXPECT_EQ(R1(649.23732), 649.2);
  EXPECT_EQ(R1(2.675), 2.7);  // 26.75 → 27
  // World coordinates: 0.1 + 0.2 is not 0.3, r1 of it is.
  EXPECT_NE(0.1 + 0.2, 0.3);
  EXPECT_EQ(R1(0.1 + 0.2), 0.3);
  EXPECT_EQ(R1(47 * 0.4), 18.8);
}

TEST(PyFloatTest, RoundDecimalsAndTrunc) {
  EXPECT_EQ(RoundDecimals(std::sqrt(32.0), 2), 5.66);
  EXPECT_EQ(RoundDecimals(std::sqrt(80.0), 2), 8.94);
  EXPECT_EQ(RoundDecimals(std::sqrt(128.0), 2), 11.31);
  EXPECT_EQ(Trunc(2.9999999999999996), 2);
  EXPECT_EQ(Trunc(-2.9999999999999996), -2);
  EXPECT_EQ(Trunc(-0.75), 0);
  EXPECT_EQ(Trunc(4.8 / 1.6), 2);  // 4.8 / 1.6 == 2.9999999999999996
}

TEST(PyFloatTest, ReprFixedNotation) {
  EXPECT_EQ(PyRepr(0.0), "0.0");
  EXPECT_EQ(PyRepr(-0.0), "-0.0");
  EXPECT_EQ(PyRepr(-47.6), "-47.6");
  EXPECT_EQ(PyRepr(649.23732), "649.23732");
  EXPECT_EQ(PyRepr(4.0), "4.0");
  EXPECT_EQ(PyRepr(100.0), "100.0");
  EXPECT_EQ(PyRepr(0.1), "0.1");
  EXPECT_EQ(PyRepr(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(PyRepr(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(PyRepr(0.0001), "0.0001");
  EXPECT_EQ(PyRepr(1234567890123456.0), "1234567890123456.0");
}

TEST(PyFloatTest, ReprScientificNotation) {
  EXPECT_EQ(PyRepr(1e-5), "1e-05");
  EXPECT_EQ(PyRepr(1.5e-5), "1.5e-05");
  EXPECT_EQ(PyRepr(1e16), "1e+16");
  EXPECT_EQ(PyRepr(1e22), "1e+22");
  EXPECT_EQ(PyRepr(123456789012345678.0), "1.2345678901234568e+17");
  EXPECT_EQ(PyRepr(5e-324), "5e-324");
}

TEST(PyFloatTest, ReprNonFinite) {
  EXPECT_EQ(PyRepr(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(PyRepr(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(PyRepr(std::numeric_limits<double>::quiet_NaN()), "nan");
}

}  // namespace
}  // namespace helm
