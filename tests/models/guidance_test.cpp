#include <gtest/gtest.h>

#include <cmath>

#include "core/constants.hpp"
#include "core/frames.hpp"
#include "core/test_dual.hpp"
#include "models/guidance.hpp"

namespace trajopt::models {
namespace {
using constants::deg;
using testing::Dual;

Vec3<double> pad() { return frames::cartesian_from_spherical(21.0 * deg, 74.5 * deg, -600.0); }

void expect_vec(const Vec3<double>& a, const Vec3<double>& b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(Guidance, AnglesLawInLocalFrame) {
  const auto r = pad();
  const auto f = frames::local_neu(r);
  expect_vec(thrust_direction_angles(r, 90 * deg, 45 * deg), f.up, 1e-15);
  expect_vec(thrust_direction_angles(r, 0.0, 0.0), f.north, 1e-15);
  expect_vec(thrust_direction_angles(r, 0.0, 90 * deg), f.east, 1e-15);
  expect_vec(thrust_direction_angles(r, 0.0, 45 * deg), (f.north + f.east) / std::sqrt(2.0), 1e-15);
  expect_vec(thrust_direction_vertical(r), f.up, 1e-15);
  // Elevation 30°, azimuth 45°: the up component is sin 30°, the horizontal part NE.
  const auto u = thrust_direction_angles(r, 30 * deg, 45 * deg);
  EXPECT_NEAR(norm(u), 1.0, 1e-15);
  EXPECT_NEAR(dot(u, f.up), 0.5, 1e-15);
  EXPECT_NEAR(dot(u, f.north), dot(u, f.east), 1e-15);
  EXPECT_GT(dot(u, f.east), 0.0);  // clockwise from north: 45° is north-east
}

TEST(Guidance, AngleProgramPiecewiseLinear) {
  // V1 (docs/model.md §9): θ = 90° for t < 10 s; 90° − 1.5°/s (t − 10 s) until 30 s; 60° after.
  const AngleProgram p{{10.0, 30.0}, {90.0, 60.0}};
  p.validate("test");
  EXPECT_EQ(p.segment_at(5.0), 0);
  EXPECT_EQ(p.segment_at(10.0), 1);
  EXPECT_EQ(p.segment_at(30.0), 2);
  EXPECT_NEAR(p.value_rad(5.0, 0), 90 * deg, 1e-15);
  EXPECT_NEAR(p.value_rad(20.0, 1), 75 * deg, 1e-15);
  EXPECT_NEAR(p.value_rad(30.0, 1), 60 * deg, 1e-15);
  EXPECT_NEAR(p.value_rad(45.0, 2), 60 * deg, 1e-15);
  EXPECT_NEAR(p.value_rad(Dual(20.0, 1.0), 1).d, -1.5 * deg, 1e-15);
  EXPECT_NEAR(AngleProgram::constant(45.0).value_rad(1e3, AngleProgram::constant(45.0).segment_at(1e3)), 45 * deg, 1e-15);
  EXPECT_THROW((AngleProgram{{1.0, 1.0}, {0.0, 1.0}}.validate("x")), std::invalid_argument);
}

// Petrovic-T eq. 6.26: T_IB = T_z(−λ) T_y(π/2 + δ) T_z(−χ) T_y(−γ), written out.
Vec3<double> seed_T_IB_times(double lam, double del, double chi, double gam, const Vec3<double>& b) {
  const double cl = std::cos(lam), sl = std::sin(lam), cd = std::cos(del), sd = std::sin(del);
  const double cx = std::cos(chi), sx = std::sin(chi), cg = std::cos(gam), sg = std::sin(gam);
  const double m[3][3] = {
      {cl * (-sd * cx * cg + cd * sg) - sl * sx * cg, cl * sd * sx - sl * cx, cl * (-sd * cx * sg - cd * cg) - sl * sx * sg},
      {sl * (-sd * cx * cg + cd * sg) + cl * sx * cg, sl * sd * sx + cl * cx, sl * (-sd * cx * sg - cd * cg) + cl * sx * sg},
      {cd * cx * cg + sd * sg, -cd * sx, cd * cx * sg - sd * cg}};
  return {m[0][0] * b.x + m[0][1] * b.y + m[0][2] * b.z, m[1][0] * b.x + m[1][1] * b.y + m[1][2] * b.z,
          m[2][0] * b.x + m[2][1] * b.y + m[2][2] * b.z};
}

TEST(Guidance, GimbalLawEqualsSeedEulerChain) {
  // Case 2 with erratum PT-E4 (y_B ∝ V_G × r) must agree with case 1's T_IB T_BP (docs/model.md §12).
  for (double lat : {-30.0, 21.0, 50.0}) {
    for (double lon : {10.0, 74.5, 200.0}) {
      for (double chi : {-120.0, 0.0, 49.237, 170.0}) {
        for (double gam : {-10.0, 5.0, 60.0}) {
          const double eps = 5 * deg, psi = 10 * deg;
          const auto r = frames::cartesian_from_spherical(lat * deg, lon * deg, 1000.0);
          const auto f = frames::local_neu(r);
          const double V = 150.0;
          const auto vg = (f.north * (std::cos(gam * deg) * std::cos(chi * deg)) + f.east * (std::cos(gam * deg) * std::sin(chi * deg)) +
                           f.up * std::sin(gam * deg)) * V;
          const auto u = thrust_direction_gimbal(r, vg, norm(vg), eps, psi);
          const Vec3<double> tb{std::cos(psi) * std::cos(eps), std::sin(psi) * std::cos(eps), -std::sin(eps)};
          expect_vec(u, seed_T_IB_times(lon * deg, lat * deg, chi * deg, gam * deg, tb), 1e-14);
          // ε = ψ = 0 is the gravity turn: along V_G.
          expect_vec(thrust_direction_gimbal(r, vg, norm(vg), 0.0, 0.0), thrust_direction_along(vg, norm(vg)), 1e-15);
        }
      }
    }
  }
}

TEST(Guidance, BodyFrameOrientationErratumE4) {
  // Heading north, horizontal: y_B = East, z_B = −Up (down), as in case 1 (erratum E4).
  const auto r = pad();
  const auto f = frames::local_neu(r);
  const auto b = body_frame(r, f.north * 100.0, 100.0);
  expect_vec(b.x, f.north, 1e-15);
  expect_vec(b.y, f.east, 1e-15);
  expect_vec(b.z, -f.up, 1e-15);
  // Positive ε tilts the thrust up; positive ψ turns it to the right (east when heading north).
  const auto u = thrust_direction_gimbal(r, f.north * 100.0, 100.0, 10 * deg, 0.0);
  EXPECT_NEAR(dot(u, f.up), std::sin(10 * deg), 1e-15);
  const auto w = thrust_direction_gimbal(r, f.north * 100.0, 100.0, 0.0, 10 * deg);
  EXPECT_NEAR(dot(w, f.east), std::sin(10 * deg), 1e-15);
}

TEST(Guidance, DualDerivativesMatchFiniteDifferences) {
  const auto r0 = pad();
  const Vec3<double> vg0{40.0, -70.0, 120.0};
  const double s0 = 3.0;
  auto fd_component = [&](double s) {
    const Vec3<double> vg = vg0 + Vec3<double>{s, 0.5 * s, -s};
    return thrust_direction_gimbal(r0, vg, norm(vg), 0.1 + 0.01 * s, 0.2).y;
  };
  const Vec3<Dual> vgd{Dual(vg0.x + s0, 1.0), Dual(vg0.y + 0.5 * s0, 0.5), Dual(vg0.z - s0, -1.0)};
  const Vec3<Dual> rd{Dual(r0.x), Dual(r0.y), Dual(r0.z)};
  const Dual ud = thrust_direction_gimbal(rd, vgd, norm(vgd), Dual(0.1 + 0.01 * s0, 0.01), Dual(0.2)).y;
  EXPECT_NEAR(ud.d, testing::central_difference(fd_component, s0, 1e-3), 1e-9);
  auto fa = [&](double th) { return thrust_direction_angles(r0, th, 0.7).x; };
  EXPECT_NEAR(thrust_direction_angles(rd, Dual(0.4, 1.0), Dual(0.7)).x.d, testing::central_difference(fa, 0.4, 1e-5), 1e-9);
}

}  // namespace
}  // namespace trajopt::models
