#include <gtest/gtest.h>

#include <cmath>

#include "core/constants.hpp"
#include "core/test_dual.hpp"
#include "models/aerodynamics.hpp"
#include "models/gravity.hpp"
#include "models/propulsion.hpp"

namespace trajopt::models {
namespace {
using testing::Dual;

TEST(DragCoefficient, SeedCurveKnotsSegmentsAndEnds) {
  const DragCoefficient cd;
  EXPECT_EQ(cd.num_segments(), 6);  // the thesis's 6 sections (Petrovic-T eq. 6.21)
  // Knots of docs/model.md §5.
  EXPECT_DOUBLE_EQ(cd.value(0.5), 0.2);
  EXPECT_DOUBLE_EQ(cd.value(1.0), 0.4);
  EXPECT_DOUBLE_EQ(cd.value(1.3), 0.57);
  EXPECT_DOUBLE_EQ(cd.value(2.5), 0.4);
  EXPECT_DOUBLE_EQ(cd.value(4.0), 0.3);
  // Constant outside.
  EXPECT_DOUBLE_EQ(cd.value(0.0), 0.2);
  EXPECT_DOUBLE_EQ(cd.value(0.49), 0.2);
  EXPECT_DOUBLE_EQ(cd.value(30.0), 0.3);
  // Linear inside: midpoints.
  EXPECT_NEAR(cd.value(0.75), 0.3, 1e-15);
  EXPECT_NEAR(cd.value(1.15), 0.485, 1e-15);
  EXPECT_NEAR(cd.value(1.9), 0.485, 1e-15);
  EXPECT_NEAR(cd.value(3.25), 0.35, 1e-15);
  // Continuity at every knot: both adjacent segments give the same value.
  for (int seg = 1; seg < cd.num_segments(); ++seg) {
    const double m = cd.lower_mach(seg);
    EXPECT_NEAR(cd.value(m, seg - 1), cd.value(m, seg), 1e-15) << m;
  }
  // The seed's rounded Table 7.5 slopes agree with the breakpoint curve to their printed digits.
  const double slopes[] = {0.400, 0.567, -0.142, -0.0667};
  for (int seg = 1; seg <= 4; ++seg) {
    const Dual d = cd.value(Dual(0.5 * (cd.lower_mach(seg) + cd.upper_mach(seg)), 1.0), seg);
    EXPECT_NEAR(d.d, slopes[seg - 1], 1e-3) << seg;
  }
  EXPECT_EQ(cd.segment_at(0.4999), 0);
  EXPECT_EQ(cd.segment_at(0.5), 1);
  EXPECT_EQ(cd.segment_at(4.0), 5);
  EXPECT_TRUE(cd.is_constant(0));
  EXPECT_TRUE(cd.is_constant(5));
  EXPECT_FALSE(cd.is_constant(3));
}

TEST(DragCoefficient, CustomTableAndValidation) {
  const DragCoefficient one({{1.0}, {0.5}});
  EXPECT_EQ(one.num_segments(), 2);
  EXPECT_DOUBLE_EQ(one.value(0.2), 0.5);
  EXPECT_DOUBLE_EQ(one.value(3.0), 0.5);
  EXPECT_THROW(DragCoefficient({{1.0, 1.0}, {0.2, 0.3}}), std::invalid_argument);
  EXPECT_THROW(DragCoefficient({{1.0, 2.0}, {0.2}}), std::invalid_argument);
}

TEST(Drag, ZeroAtZeroGroundVelocityAndOpposesMotion) {
  const Vec3<double> zero{0, 0, 0};
  const auto a0 = drag_acceleration(zero, 0.0, 0.0163, 0.2, 0.091, 227.0);
  EXPECT_EQ(a0.x, 0.0);
  EXPECT_EQ(a0.y, 0.0);
  EXPECT_EQ(a0.z, 0.0);
  EXPECT_FALSE(std::isnan(a0.x));
  const Vec3<double> vg{30, -40, 120};
  const double V = norm(vg), rho = 0.01, cdv = 0.4, S = 0.091, m = 200;
  const auto a = drag_acceleration(vg, V, rho, cdv, S, m);
  // |a| = ½ ρ V² C_D S / m, along −V_G.
  EXPECT_NEAR(norm(a), 0.5 * rho * V * V * cdv * S / m, 1e-15);
  EXPECT_NEAR(dot(a, vg) / (norm(a) * V), -1.0, 1e-15);
}

TEST(Propulsion, MassFlowAndRocketEquation) {
  // ṁ = T/(g0 Isp) for the baseline stage 1 (5300 N, 328.6 s).
  EXPECT_NEAR(mass_flow(5300.0, 328.6), 5300.0 / (9.80665 * 328.6), 1e-15);
  // Petrovic-LS eq. 6.15 test vector: ΔV = 421.11 m/s, m2 = 100 kg → Δm_b = 12.250 kg.
  EXPECT_NEAR(propellant_for_delta_v(100.0, 421.11, 328.6), 12.250, 5e-4);
  // The inverse relation.
  const double m1 = 100.0 - propellant_for_delta_v(100.0, 421.11, 328.6);
  EXPECT_NEAR(delta_v_from_masses(100.0, m1, 328.6), 421.11, 1e-10);
}

TEST(Propulsion, ThrustTableInterpolationAndIntervals) {
  Stage s;
  s.name = "srm";
  s.isp_s = 290.0;
  s.table = {{0.0, 2.0, 10.0, 12.0}, {0.0, 6000.0, 5000.0, 0.0}, {}};
  validate_stage(s);
  EXPECT_EQ(thrust_interval_at(s, -0.1), -1);
  EXPECT_EQ(thrust_interval_at(s, 0.0), 0);
  EXPECT_EQ(thrust_interval_at(s, 2.0), 1);
  EXPECT_EQ(thrust_interval_at(s, 11.9), 2);
  EXPECT_EQ(thrust_interval_at(s, 12.0), -1);
  EXPECT_DOUBLE_EQ(stage_thrust(s, 1.0, 0), 3000.0);
  EXPECT_DOUBLE_EQ(stage_thrust(s, 6.0, 1), 5500.0);
  EXPECT_DOUBLE_EQ(stage_thrust(s, 11.0, 2), 2500.0);
  EXPECT_DOUBLE_EQ(stage_thrust(s, 13.0, -1), 0.0);
  EXPECT_DOUBLE_EQ(stage_isp(s, 6.0, 1), 290.0);
  s.table.isp_s = {280.0, 300.0, 300.0, 290.0};
  EXPECT_DOUBLE_EQ(stage_isp(s, 1.0, 0), 290.0);
  // Derivative of thrust in time is the table slope.
  EXPECT_DOUBLE_EQ(stage_thrust(s, Dual(6.0, 1.0), 1).d, -125.0);
  Stage bad = s;
  bad.table.time_s = {0.0, 2.0, 2.0, 12.0};
  EXPECT_THROW(validate_stage(bad), std::invalid_argument);
  Stage noisp;
  noisp.thrust_n = 100;
  EXPECT_THROW(validate_stage(noisp), std::invalid_argument);
}

TEST(Gravity, PointMassAndJ2AgainstPotentialGradient) {
  GravityModel g;
  const Vec3<double> r{1.2e6, -2.5e6, 2.0e6};
  const auto a = gravity_acceleration(r, g);
  EXPECT_NEAR(norm(a), g.mu / squared_norm(r), 1e-15 * norm(a));
  EXPECT_NEAR(dot(a, r) / (norm(a) * norm(r)), -1.0, 1e-15);
  g.use_j2 = true;
  const auto aj = gravity_acceleration(r, g);
  // a = ∇Φ, checked by central differences of the potential (independent formula).
  const double h = 1.0;
  auto phi = [&](Vec3<double> p) { return gravity_potential(p, g); };
  const double gx = (phi({r.x + h, r.y, r.z}) - phi({r.x - h, r.y, r.z})) / (2 * h);
  const double gy = (phi({r.x, r.y + h, r.z}) - phi({r.x, r.y - h, r.z})) / (2 * h);
  const double gz = (phi({r.x, r.y, r.z + h}) - phi({r.x, r.y, r.z - h})) / (2 * h);
  EXPECT_NEAR(aj.x, gx, 1e-8);
  EXPECT_NEAR(aj.y, gy, 1e-8);
  EXPECT_NEAR(aj.z, gz, 1e-8);
  // J2 is a ~1e-3 relative perturbation.
  EXPECT_NEAR(norm(aj) / norm(a), 1.0, 5e-3);
  // Dual derivative of a_z along x matches the finite difference.
  const Vec3<Dual> rd{Dual(r.x, 1.0), Dual(r.y), Dual(r.z)};
  auto az = [&](double x) { return gravity_acceleration(Vec3<double>{x, r.y, r.z}, g).z; };
  EXPECT_NEAR(gravity_acceleration(rd, g).z.d, testing::central_difference(az, r.x, 10.0), 1e-12);
}

TEST(Gravity, J2AccelerationMatchesClosedFormPointwise) {
  // Closed form written out here (Petrovic-LS §3.2 J2 = 1960.45e-6; docs/model.md §3 μ = 4.2828314e13,
  // R = 3396.0 km), symmetric about +z:
  //   a_J2 = −(3/2) J2 μ R²/r⁵ · (x(1 − 5z²/r²), y(1 − 5z²/r²), z(3 − 5z²/r²)).
  // Catches: a wrong J2 value or reference radius in the defaults, a wrong sign, a wrong power of r,
  // the symmetry axis on x or y instead of z, swapped 1/3 factors between the xy and z components
  // (a check against a gradient of a potential from the same header would not be independent).
  const double mu = 4.2828314e13, R = 3396.0e3, J2 = 1960.45e-6;
  GravityModel pm;  // defaults: point mass
  GravityModel g;
  g.use_j2 = true;
  const Vec3<double> pts[] = {{R + 400e3, 0.0, 0.0},                 // equator
                              {0.0, 0.0, R + 300e3},                 // north pole
                              {0.0, 0.0, -(R - 600.0)},              // south pole, below the sphere
                              {1.2e6, -2.5e6, 2.0e6},                // mid latitude
                              {-2.9e6, 1.1e6, -1.9e6},               // southern hemisphere
                              {2.0e6, 2.0e6, 2.0e6 * std::sqrt(0.5)},  // 5z²/r² = 1: a_J2,xy = 0
                              {4.0e6, 1.5e6, -2.0e6}};               // 1300 km up
  for (const auto& r : pts) {
    const double r2 = r.x * r.x + r.y * r.y + r.z * r.z, rn = std::sqrt(r2);
    const double k = -1.5 * J2 * mu * R * R / (r2 * r2 * rn);
    const double q = 5.0 * r.z * r.z / r2;
    const double ej[3] = {k * r.x * (1.0 - q), k * r.y * (1.0 - q), k * r.z * (3.0 - q)};
    const double epm[3] = {-mu * r.x / (r2 * rn), -mu * r.y / (r2 * rn), -mu * r.z / (r2 * rn)};
    const auto a = gravity_acceleration(r, g);
    const auto a0 = gravity_acceleration(r, pm);
    const double aj[3] = {a.x - a0.x, a.y - a0.y, a.z - a0.z};
    const double got[3] = {a.x, a.y, a.z};
    const double ejn = std::sqrt(ej[0] * ej[0] + ej[1] * ej[1] + ej[2] * ej[2]);
    const double atot = std::sqrt(squared_norm(a));
    for (int i = 0; i < 3; ++i) {
      // J2 part (total − point mass) against the closed form: 1e-12 of |a_J2| (measured ≤ 2.2e-14;
      // the subtraction costs |a|/|a_J2| ≈ 1e3 ulps).
      EXPECT_NEAR(aj[i], ej[i], 1e-12 * ejn) << i << " at " << r.x << "," << r.y << "," << r.z;
      // Total against point mass + J2, both typed here: 1e-14 of |a| (measured 3.2e-16).
      EXPECT_NEAR(got[i], epm[i] + ej[i], 1e-14 * atot) << i;
    }
  }
  // The J2 term vanishes exactly where 5z²/r² = 1 in xy, and is purely along z on the pole.
  const auto on_cone = gravity_acceleration(pts[5], g);
  const auto on_cone0 = gravity_acceleration(pts[5], pm);
  EXPECT_NEAR(on_cone.x - on_cone0.x, 0.0, 1e-15 * norm(on_cone));
  const auto pole = gravity_acceleration(pts[1], g);
  EXPECT_EQ(pole.x, 0.0);
  EXPECT_EQ(pole.y, 0.0);
  // Φ = μ/r − (J2 μ R²/(2r³))(3z²/r² − 1) by hand: on the pole (z = r) J2 weakens gravity by
  // 3 J2 μ R²/r⁴, on the equator (z = 0) it strengthens it by (3/2) J2 μ R²/r⁴ (oblate body).
  const double rp = R + 300e3, re = R + 400e3;
  EXPECT_NEAR(pole.z, -mu / (rp * rp) + 3.0 * J2 * mu * R * R / (rp * rp * rp * rp), 1e-14 * mu / (rp * rp));
  EXPECT_NEAR(gravity_acceleration(pts[0], g).x, -mu / (re * re) - 1.5 * J2 * mu * R * R / (re * re * re * re),
              1e-14 * mu / (re * re));
}

}  // namespace
}  // namespace trajopt::models
