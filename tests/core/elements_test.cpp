#include <gtest/gtest.h>

#include <cmath>

#include "core/constants.hpp"
#include "core/elements.hpp"

namespace trajopt {
namespace {
using constants::deg;
constexpr double mu = constants::mars::mu;

void expect_rel(double a, double b, double rel) { EXPECT_NEAR(a, b, rel * std::max(1.0, std::abs(b))) << a << " vs " << b; }

TEST(Kepler, EquationSolverResidualIsTinyForAllEccentricities) {
  // The seed's printed Newton numerator (M − E − e sinE) does not converge to a root; the
  // corrected step must give E − e sinE = M to machine precision (erratum PL-13).
  for (double e : {0.0, 0.01, 0.3, 0.7, 0.9, 0.99}) {
    for (double M : {-3.0, -1.0, 0.0, 0.1, 1.0, 2.5, 3.1, 10.0}) {
      const double E = elements::solve_kepler(M, e);
      EXPECT_NEAR(E - e * std::sin(E), M, 1e-13) << "e=" << e << " M=" << M;
    }
  }
}

TEST(Kepler, AnomalyConversionsRoundTrip) {
  for (double e : {0.0, 0.1, 0.6, 0.95}) {
    for (double th : {-3.0, -1.0, 0.0, 0.5, 2.0, 3.1}) {
      const double E = elements::eccentric_from_true_anomaly(th, e);
      EXPECT_NEAR(elements::true_from_eccentric_anomaly(E, e), th, 1e-13);
      // Independent relation: r = a(1 − e cos E) = a(1 − e²)/(1 + e cos θ).
      EXPECT_NEAR(1.0 - e * std::cos(E), (1.0 - e * e) / (1.0 + e * std::cos(th)), 1e-14);
    }
  }
}

TEST(Kepler, CartesianRoundTripTo1e12) {
  // A sample orbit of Petrovic-LS §8.3 and a few others.
  const elements::KeplerElements cases[] = {
      {3909.5e3, 0.05, 45 * deg, 30 * deg, 40 * deg, 25 * deg},
      {3909.5e3, 0.015347, 45 * deg, -100 * deg, 170 * deg, -120 * deg},
      {20000e3, 0.7, 100 * deg, 250 * deg - 360 * deg, -60 * deg, 3.0},
      {4000e3, 0.3, 5 * deg, 10 * deg, 20 * deg, 1.0},
  };
  for (const auto& el : cases) {
    const auto st = elements::cartesian_from_kepler(el, mu);
    // Independent checks of the forward map: vis-viva, angular momentum, radius.
    const double rn = norm(st.r);
    expect_rel(squared_norm(st.v), mu * (2 / rn - 1 / el.semi_major_axis_m), 1e-13);
    expect_rel(rn, el.semi_major_axis_m * (1 - el.eccentricity * el.eccentricity) / (1 + el.eccentricity * std::cos(el.true_anomaly_rad)), 1e-14);
    const auto h = cross(st.r, st.v);
    EXPECT_NEAR(h.z / norm(h), std::cos(el.inclination_rad), 1e-14);
    // z = r sin i sin(ω + θ) (eq. 8.17): this is what the n1/n2 erratum breaks.
    expect_rel(st.r.z, rn * std::sin(el.inclination_rad) * std::sin(el.argument_of_periapsis_rad + el.true_anomaly_rad), 1e-13);
    const auto back = elements::kepler_from_cartesian(st.r, st.v, mu);
    expect_rel(back.semi_major_axis_m, el.semi_major_axis_m, 1e-12);
    expect_rel(back.eccentricity, el.eccentricity, 1e-12);
    EXPECT_NEAR(back.inclination_rad, el.inclination_rad, 1e-12);
    EXPECT_NEAR(std::remainder(back.raan_rad - el.raan_rad, constants::two_pi), 0.0, 1e-12);
    EXPECT_NEAR(std::remainder(back.argument_of_periapsis_rad - el.argument_of_periapsis_rad, constants::two_pi), 0.0, 1e-11);
    EXPECT_NEAR(std::remainder(back.true_anomaly_rad - el.true_anomaly_rad, constants::two_pi), 0.0, 1e-11);
    const auto again = elements::cartesian_from_kepler(back, mu);
    for (double d : {again.r.x - st.r.x, again.r.y - st.r.y, again.r.z - st.r.z}) EXPECT_NEAR(d, 0.0, 1e-12 * rn);
    for (double d : {again.v.x - st.v.x, again.v.y - st.v.y, again.v.z - st.v.z}) EXPECT_NEAR(d, 0.0, 1e-12 * norm(st.v));
  }
}

TEST(Kepler, InverseHandlesCircularEquatorial) {
  const double r = 3800e3, v = std::sqrt(mu / r);
  const auto el = elements::kepler_from_cartesian({r, 0, 0}, {0, v, 0}, mu);
  EXPECT_NEAR(el.eccentricity, 0.0, 1e-14);
  EXPECT_NEAR(el.inclination_rad, 0.0, 1e-14);
  expect_rel(el.semi_major_axis_m, r, 1e-14);
  EXPECT_TRUE(std::isfinite(el.true_anomaly_rad));
}

TEST(Spherical, HeadingUsesAtan2AndRoundTrips) {
  const double r = 3400e3;
  // Due west at the equator: the seed's arccos form would return +90°; atan2 gives −90°.
  {
    const auto s = elements::spherical_from_cartesian({r, 0, 0}, {0, -100, 0});
    EXPECT_NEAR(s.heading_rad, -90 * deg, 1e-14);
    EXPECT_NEAR(s.flight_path_angle_rad, 0.0, 1e-14);
  }
  // Due north: χ = 0; the seed's swapped rate labels would put this motion in λ̇.
  {
    const auto s = elements::spherical_from_cartesian({r, 0, 0}, {0, 0, 100});
    EXPECT_NEAR(s.heading_rad, 0.0, 1e-14);
  }
  // Up: γ = 90°.
  {
    const auto s = elements::spherical_from_cartesian({0, r, 0}, {0, 50, 0});
    EXPECT_NEAR(s.flight_path_angle_rad, 90 * deg, 1e-14);
  }
  for (double lat : {-40.0, 0.0, 21.0}) {
    for (double chi : {-150.0, -30.0, 0.0, 49.237, 135.0}) {
      for (double gam : {-20.0, 0.0, 10.0, 60.0}) {
        elements::SphericalState s{3500e3, lat * deg, 74.5 * deg, 3300.0, gam * deg, chi * deg};
        const auto c = elements::cartesian_from_spherical(s);
        expect_rel(norm(c.v), 3300.0, 1e-14);
        const auto b = elements::spherical_from_cartesian(c.r, c.v);
        expect_rel(b.radius_m, s.radius_m, 1e-14);
        EXPECT_NEAR(b.latitude_rad, s.latitude_rad, 1e-13);
        EXPECT_NEAR(b.longitude_rad, s.longitude_rad, 1e-13);
        expect_rel(b.speed_mps, s.speed_mps, 1e-13);
        EXPECT_NEAR(b.flight_path_angle_rad, s.flight_path_angle_rad, 1e-13);
        EXPECT_NEAR(b.heading_rad, s.heading_rad, 1e-13);
        // The NEU helpers agree with the spherical conversion.
        EXPECT_NEAR(elements::heading(c.r, c.v), s.heading_rad, 1e-13);
        EXPECT_NEAR(elements::flight_path_angle(c.r, c.v), s.flight_path_angle_rad, 1e-13);
      }
    }
  }
}

TEST(Spherical, LaunchHeadingWorkedValue) {
  // Petrovic-LS eq. 6.9: i = 45° at δ_0 = 21° gives χ_0 = 49.237°.
  EXPECT_NEAR(elements::launch_heading_for_inclination(45 * deg, 21 * deg) / deg, 49.237, 5e-4);
  // And the inclination it produces: i = acos(cos δ sin χ) (Petrovic-LS eq. 8.25).
  const double chi = elements::launch_heading_for_inclination(45 * deg, 21 * deg);
  EXPECT_NEAR(std::acos(std::cos(21 * deg) * std::sin(chi)), 45 * deg, 1e-14);
  // Numerically: launch due along χ_0 at 21° N, inertial frame, and read i from the state.
  elements::SphericalState s{3500e3, 21 * deg, 74.5 * deg, 3300.0, 0.0, chi};
  const auto c = elements::cartesian_from_spherical(s);
  EXPECT_NEAR(elements::kepler_from_cartesian(c.r, c.v, mu).inclination_rad, 45 * deg, 1e-13);
}

TEST(Apsides, Seed001TestVectorWithCorrectedSigns) {
  // Petrovic-LS eqs. 6.11–6.15 formula test vector: μ = 4.283e13, R_M = 3389.5 km.
  const double mu_s = 4.283e13, RM = 3389.5e3;
  const double r = RM + 100e3, V = 3300.0, gam = 10 * deg, a_t = 3909.5e3;
  const auto ap = elements::apsides_from_flight_state(r, V, gam, mu_s);
  EXPECT_NEAR((ap.periapsis_m - RM) / 1e3, -899.96, 0.01);
  EXPECT_NEAR((ap.apoapsis_m - RM) / 1e3, 392.77, 0.01);
  const double Va = elements::speed_at_radius(r, V, ap.apoapsis_m, mu_s);
  EXPECT_NEAR(Va, 2998.31, 0.01);
  EXPECT_NEAR(elements::vis_viva_speed(ap.apoapsis_m, a_t, mu_s), 3419.42, 0.01);
  const double dv = elements::insertion_delta_v(ap.apoapsis_m, Va, a_t, mu_s);
  EXPECT_NEAR(dv, 421.11, 0.01);  // positive: the burn raises the speed (eq. 6.14 sign erratum)
  // The element route a(1 ∓ e) gives the same apsides (the safer method, docs/model.md §11).
  const Vec3<double> rv{r, 0, 0}, vv{V * std::sin(gam), V * std::cos(gam), 0};
  const auto ae = elements::apsides_from_state(rv, vv, mu_s);
  EXPECT_NEAR(ae.periapsis_m, ap.periapsis_m, 1e-6);
  EXPECT_NEAR(ae.apoapsis_m, ap.apoapsis_m, 1e-6);
}

}  // namespace
}  // namespace trajopt
