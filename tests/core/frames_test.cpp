#include <gtest/gtest.h>

#include <cmath>

#include "core/constants.hpp"
#include "core/elements.hpp"
#include "core/frames.hpp"
#include "core/test_dual.hpp"

namespace trajopt {
namespace {
using constants::deg;
constexpr double R = constants::mars::reference_radius;
constexpr double W = constants::mars::rotation_rate;

Vec3<double> site(double lat_deg, double lon_deg, double alt_m) {
  return frames::cartesian_from_spherical(lat_deg * deg, lon_deg * deg, alt_m);
}

TEST(Frames, LocalNeuIsOrthonormalWithNorthTowardThePole) {
  for (double lat : {-60.0, -21.0, 0.0, 21.0, 80.0}) {
    for (double lon : {-170.0, 0.0, 74.5, 200.0}) {
      const auto f = frames::local_neu(site(lat, lon, -600.0));
      EXPECT_NEAR(norm(f.north), 1.0, 1e-15);
      EXPECT_NEAR(norm(f.east), 1.0, 1e-15);
      EXPECT_NEAR(norm(f.up), 1.0, 1e-15);
      EXPECT_NEAR(dot(f.north, f.east), 0.0, 1e-15);
      EXPECT_NEAR(dot(f.north, f.up), 0.0, 1e-15);
      EXPECT_NEAR(dot(f.east, f.up), 0.0, 1e-15);
      EXPECT_NEAR(f.east.z, 0.0, 1e-15);  // East ∝ ẑ × Up is horizontal in the equatorial plane
      // North's z component is cos(lat) (it points toward the +z pole along the meridian).
      EXPECT_NEAR(f.north.z, std::cos(lat * deg), 1e-15);
      // East is the direction of increasing longitude: (−sin λ, cos λ, 0).
      EXPECT_NEAR(f.east.x, -std::sin(lon * deg), 1e-15);
      EXPECT_NEAR(f.east.y, std::cos(lon * deg), 1e-15);
      // The NEU triad is left-handed: North × East = −Up.
      const auto ne = cross(f.north, f.east);
      EXPECT_NEAR(ne.x, -f.up.x, 1e-15);
      EXPECT_NEAR(ne.z, -f.up.z, 1e-15);
    }
  }
}

TEST(Frames, PadVelocityIsEastwardSurfaceSpeedAndZeroGroundVelocity) {
  const Vec3<double> r = site(21.0, 74.5, -600.0);
  const Vec3<double> v = frames::rotation_velocity(r, W);
  // Independent value: eastward surface speed Ω (R + h) cos δ (Petrovic-LS eqs. 6.16–6.17).
  const double expected = W * (R - 600.0) * std::cos(21.0 * deg);
  EXPECT_NEAR(norm(v), expected, 1e-12 * expected);
  EXPECT_NEAR(expected, 7.088e-5 * 3395.4e3 * 0.9335804264972017, 1e-9);  // ≈ 224.68 m/s
  const auto f = frames::local_neu(r);
  EXPECT_NEAR(dot(v, f.east), expected, 1e-12 * expected);
  EXPECT_NEAR(norm(frames::ground_velocity(r, v, W)), 0.0, 1e-12);
}

TEST(Frames, InertialFixedRotationRoundTripAndCoincidenceAtEpoch) {
  const Vec3<double> w{1.2e6, -3.4e6, 2.2e6};
  const auto w0 = frames::inertial_to_fixed(w, 0.0, W);
  EXPECT_EQ(w0.x, w.x);
  EXPECT_EQ(w0.y, w.y);
  for (double t : {1.0, 600.0, 86400.0}) {
    const auto back = frames::fixed_to_inertial(frames::inertial_to_fixed(w, t, W), t, W);
    EXPECT_NEAR(back.x, w.x, 1e-9);
    EXPECT_NEAR(back.y, w.y, 1e-9);
    EXPECT_NEAR(back.z, w.z, 1e-9);
  }
  // A Mars-fixed point seen from I moves with velocity Ω × r_I (central difference in t).
  const Vec3<double> rR = site(21.0, 74.5, 0.0);
  const double t = 1000.0, h = 1e-3;
  const auto vfd = (frames::fixed_to_inertial(rR, t + h, W) - frames::fixed_to_inertial(rR, t - h, W)) / (2 * h);
  const auto vex = frames::rotation_velocity(frames::fixed_to_inertial(rR, t, W), W);
  EXPECT_NEAR(vfd.x, vex.x, 1e-6);
  EXPECT_NEAR(vfd.y, vex.y, 1e-6);
  // The state transform agrees: fixed point has zero Mars-fixed velocity.
  const auto st = frames::state_inertial_to_fixed(frames::fixed_to_inertial(rR, t, W), vex, t, W);
  EXPECT_NEAR(norm(st.v), 0.0, 1e-9);
  EXPECT_NEAR(st.r.x, rR.x, 1e-6);
  // And the longitude of a fixed point drifts westward in I by Ω t.
  const auto sI = frames::spherical_from_cartesian(frames::fixed_to_inertial(rR, t, W));
  EXPECT_NEAR(sI.longitude_rad, 74.5 * deg + W * t, 1e-12);
}

TEST(Frames, SphericalPositionRoundTrip) {
  for (double lat : {-89.0, -21.0, 0.0, 45.0}) {
    for (double lon : {-179.0, 0.0, 74.5, 179.0}) {
      const auto r = site(lat, lon, 12345.0);
      const auto s = frames::spherical_from_cartesian(r);
      EXPECT_NEAR(s.latitude_rad, lat * deg, 1e-14);
      EXPECT_NEAR(s.longitude_rad, lon * deg, 1e-14);
      EXPECT_NEAR(s.altitude_m, 12345.0, 1e-8);
    }
  }
}

TEST(Frames, DualDerivativeOfLocalFrameMatchesFiniteDifference) {
  using testing::Dual;
  const Vec3<double> r0 = site(21.0, 74.5, 1000.0);
  const Vec3<double> dir{0.3, -0.5, 0.8};
  const double s0 = 10.0;
  auto f = [&](double s) { return frames::local_neu(r0 + s * dir).north.x; };
  const Vec3<Dual> rd{Dual(r0.x + s0 * dir.x, dir.x), Dual(r0.y + s0 * dir.y, dir.y), Dual(r0.z + s0 * dir.z, dir.z)};
  const auto fd = frames::local_neu(rd);
  EXPECT_NEAR(fd.north.x.d, testing::central_difference(f, s0, 1.0), 1e-12);
  auto g = [&](double s) { return elements::flight_path_angle(r0 + s * dir, Vec3<double>{10.0, 20.0, 30.0 + s}); };
  const Vec3<Dual> vd{Dual(10.0), Dual(20.0), Dual(30.0 + s0, 1.0)};
  EXPECT_NEAR(elements::flight_path_angle(rd, vd).d, testing::central_difference(g, s0, 1e-3), 1e-9);
}

}  // namespace
}  // namespace trajopt
