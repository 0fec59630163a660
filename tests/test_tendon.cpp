// The tendon command against hand-computed values and the driver's inverse.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "slicegrasp/tendon.hpp"

using namespace slicegrasp;

namespace {
constexpr Real kPi = Real(3.141592653589793);
// The host driver's reading of a raw count (drivers/gripper: open + wrap(raw - zero) 2 pi / 16384).
Real angle_of(std::uint16_t raw, std::uint16_t zero, Real open) {
  int d = (static_cast<int>(raw) - static_cast<int>(zero)) % 16384;
  if (d >= 8192) d -= 16384;
  if (d < -8192) d += 16384;
  return open + Real(d) * 2 * kPi / 16384;
}
}  // namespace

TEST_CASE("tendon: displacement, motor angle, holding tension and encoder targets") {
  const GripperModel g = default_gripper();
  // default: r1 = 8 mm, r2 = 5 mm, open -20 / 0 deg, spool 6 mm, k1 0.02, k2 0.05,
  // preloads 0.005 / 0.01 N m at the lower limits -20 / 0 deg
  const Real th[2][2] = {{30 * kPi / 180, 40 * kPi / 180}, {-20 * kPi / 180, 0}};
  EncoderCalibration cal;
  cal.zero_raw[0] = 16000;  // wraps past 16383
  cal.zero_raw[1] = 5;
  cal.zero_raw[2] = 8191;
  cal.zero_raw[3] = 0;
  TendonCommand c;
  REQUIRE(tendon_command(g, th, cal, &c) == Status::kOk);
  const Real x0 = Real(0.008) * (50 * kPi / 180) + Real(0.005) * (40 * kPi / 180);
  CHECK(c.displacement_m[0] == doctest::Approx(x0).epsilon(1e-12));
  CHECK(c.displacement_m[1] == doctest::Approx(0).epsilon(1e-12));  // the open finger
  CHECK(c.motor_rad[0] == doctest::Approx(x0 / Real(0.006)).epsilon(1e-12));
  const Real hold1 = (Real(0.005) + Real(0.02) * (50 * kPi / 180)) / Real(0.008);
  const Real hold2 = (Real(0.01) + Real(0.05) * (40 * kPi / 180)) / Real(0.005);
  CHECK(c.holding_tension_n[0] == doctest::Approx(std::max(hold1, hold2)).epsilon(1e-12));
  CHECK(c.holding_tension_n[1] == doctest::Approx(std::max(Real(0.005) / Real(0.008),
                                                          Real(0.01) / Real(0.005))).epsilon(1e-12));
  // 50 deg = 2275.55 counts -> 2276; 16000 + 2276 = 18276 -> 1892
  CHECK(c.encoder_counts[0] == 1892);
  CHECK(c.encoder_counts[1] == static_cast<std::uint16_t>(5 + std::lround(40.0 * 16384 / 360)));
  CHECK(c.encoder_counts[2] == 8191);
  CHECK(c.encoder_counts[3] == 0);
  // the driver reads the targets back as the angles, within half a count
  const Real open[2] = {g.finger.open_proximal, g.finger.open_distal};
  for (int f = 0; f < 2; ++f)
    for (int j = 0; j < 2; ++j)
      CHECK(std::abs(angle_of(c.encoder_counts[2 * f + j], cal.zero_raw[2 * f + j], open[j]) - th[f][j]) <=
            kPi / 16384 + 1e-12);
}

TEST_CASE("tendon: angles outside the limits and bad calibration are rejected") {
  const GripperModel g = default_gripper();
  TendonCommand c;
  c.motor_rad[0] = 123;
  Real th[2][2] = {{0, 0}, {0, 0}};
  EncoderCalibration cal;
  th[0][1] = g.finger.distal_limits.hi + Real(0.01);
  CHECK(tendon_command(g, th, cal, &c) == Status::kInvalidArgument);
  th[0][1] = std::nan("");
  CHECK(tendon_command(g, th, cal, &c) == Status::kInvalidArgument);
  th[0][1] = 0;
  cal.zero_raw[3] = 16384;
  CHECK(tendon_command(g, th, cal, &c) == Status::kInvalidArgument);
  CHECK(c.motor_rad[0] == 123);  // untouched
  cal.zero_raw[3] = 0;
  CHECK(tendon_command(g, th, cal, nullptr) == Status::kInvalidArgument);
  CHECK(tendon_command(g, th, cal, &c) == Status::kOk);
}

TEST_CASE("tendon: a gripper whose command would overflow does not validate; one just inside does") {
  // The closed form of the largest command, in long double (it holds every
  // value here finitely): the motor angle at the joint limits and the holding
  // tension of each joint there.
  const auto worst = [](const GripperModel& g) {
    const auto L = [](Real v) { return static_cast<long double>(v); };
    const TendonModel& t = g.tendon;
    const long double s1 = L(g.finger.proximal_limits.hi) - L(g.finger.proximal_limits.lo);
    const long double s2 = L(g.finger.distal_limits.hi) - L(g.finger.distal_limits.lo);
    const long double motor = (L(t.proximal_pulley_radius) * s1 + L(t.distal_pulley_radius) * s2) / L(t.spool_radius);
    const long double h1 = (L(t.proximal_preload) + L(t.proximal_stiffness) * s1) / L(t.proximal_pulley_radius);
    const long double h2 = (L(t.distal_preload) + L(t.distal_stiffness) * s2) / L(t.distal_pulley_radius);
    return std::max({motor, h1, h2});
  };
  const long double top = std::numeric_limits<Real>::max();
  const Real big = std::numeric_limits<Real>::max() / 4;
  const GripperModel d = default_gripper();
  struct Case {
    const char* what;
    GripperModel g;
  };
  Case cases[4] = {{"k2 near max", d}, {"k1, k2 near max", d}, {"preload near max", d}, {"spool denormal", d}};
  cases[0].g.tendon.distal_stiffness = big;  // (0.01 + big 1.75) / 0.005
  cases[1].g.tendon.proximal_stiffness = big / 2;
  cases[1].g.tendon.distal_stiffness = big;
  cases[2].g.tendon.proximal_preload = big;  // big / 0.008
  cases[3].g.tendon.spool_radius = std::numeric_limits<Real>::denorm_min();  // 0.0227 / denorm_min
  const Real th[2][2] = {{d.finger.proximal_limits.hi, d.finger.distal_limits.hi}, {0, 0}};
  TendonCommand c;
  for (const Case& k : cases) {
    CAPTURE(k.what);
    REQUIRE(worst(k.g) > top);  // the command is beyond the type: it overflowed to inf before
    const char* why = nullptr;
    CHECK(k.g.validate(&why) == Status::kInvalidArgument);
    REQUIRE(why != nullptr);
    CHECK(std::string(why).find("overflows") != std::string::npos);
    CHECK(tendon_command(k.g, th, EncoderCalibration{}, &c) == Status::kInvalidArgument);
  }
  // Large but representable: validates, and the command at the limits equals the closed form.
  GripperModel g = d;
  g.tendon.distal_stiffness = std::numeric_limits<Real>::max() / Real(1000);
  g.tendon.spool_radius = std::numeric_limits<Real>::min();
  REQUIRE(worst(g) < top);
  CHECK(g.validate() == Status::kOk);
  REQUIRE(tendon_command(g, th, EncoderCalibration{}, &c) == Status::kOk);
  CHECK(std::isfinite(c.motor_rad[0]));
  CHECK(std::isfinite(c.holding_tension_n[0]));
  // finger 0 at both upper limits: r1 (hi1 - open1) + r2 (hi2 - open2) over the spool radius
  const long double x = static_cast<long double>(d.tendon.proximal_pulley_radius) *
                            (static_cast<long double>(d.finger.proximal_limits.hi) - d.finger.open_proximal) +
                        static_cast<long double>(d.tendon.distal_pulley_radius) *
                            (static_cast<long double>(d.finger.distal_limits.hi) - d.finger.open_distal);
  const long double motor = x / static_cast<long double>(std::numeric_limits<Real>::min());
  CHECK(std::abs(static_cast<long double>(c.motor_rad[0]) / motor - 1) < 1e-5L);
}

TEST_CASE("joint limits: contains() is the closed interval, in the caller's precision") {
  const JointLimits l{Real(-0.25), Real(1.5)};
  CHECK(l.contains(Real(-0.25)));
  CHECK(l.contains(Real(1.5)));
  CHECK(l.contains(Real(0)));
  CHECK_FALSE(l.contains(std::nextafter(Real(1.5), Real(2))));
  CHECK_FALSE(l.contains(std::nextafter(Real(-0.25), Real(-1))));
  CHECK_FALSE(l.contains(std::nan("")));
  CHECK_FALSE(l.contains(static_cast<Real>(std::nan(""))));
  // A double just past hi is outside, whatever Real is (1.5 is exact in float and double).
  CHECK_FALSE(l.contains(std::nextafter(1.5, 2.0)));
  CHECK(l.contains(1.5));
}

TEST_CASE("tendon: encoder_target() is defined for every angle: whole turns wrap") {
  // Ten whole turns more or less give the same count (to one count: 2 pi of
  // rounding at 63 rad is far below a count, 0.38 mrad, in float and double).
  const auto near = [](int a, int b) {
    const int d = std::abs(a - b);
    return d <= 1 || d >= 16383;  // 16383 and 0 are neighbours
  };
  for (const Real theta : {Real(0.3), Real(-1.2), Real(0.0001)}) {
    const int base = encoder_target(theta, Real(0.1), 1000);
    CHECK(near(encoder_target(theta + 10 * 2 * kPi, Real(0.1), 1000), base));
    CHECK(near(encoder_target(theta - 10 * 2 * kPi, Real(0.1), 1000), base));
  }
  // Huge angles (lround of 1e30 rad in counts overflowed long, giving one
  // fixed count for every angle): the count of the angle's remainder after
  // whole turns of the encoder's 2 pi, found here in long double (fmod is
  // exact in any precision, so both take the same remainder).
  const Real two_pi = Real(6.283185307179586);
  const Real huge = std::numeric_limits<Real>::max();
  for (const Real theta : {huge, -huge, Real(1e30), Real(-1e30), Real(3e20), Real(7.5e12)}) {
    INFO(theta);
    const long double rem = std::fmod(static_cast<long double>(theta), static_cast<long double>(two_pi));
    long want = (5 + std::lround(rem * 16384.0L / static_cast<long double>(two_pi))) % 16384;
    if (want < 0) want += 16384;
    CHECK(near(encoder_target(theta, 0, 5), static_cast<int>(want)));
  }
  // No angle at all: the zero.
  CHECK(encoder_target(std::numeric_limits<Real>::quiet_NaN(), 0, 5) == 5);
  CHECK(encoder_target(std::numeric_limits<Real>::infinity(), 0, 5) == 5);
}
