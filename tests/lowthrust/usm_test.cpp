// USM7 elements and conversions (VandenBroeck ch. 3, App. A): published/derived reference
// values of the thesis's test orbits (Tables 6.8/7.1), round trips Kepler ↔ USM7 ↔ Cartesian to 1e-14
// relative (near-circular and near-equatorial included), the direct USM7 → Cartesian map against
// the independent Kepler → Cartesian route of core/elements.hpp, and the retrograde singularity.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/constants.hpp"
#include "core/elements.hpp"
#include "core/usm.hpp"

namespace {

using trajopt::Vec3;
using trajopt::constants::deg;
using trajopt::elements::KeplerElements;
namespace usm = trajopt::usm;
namespace el = trajopt::elements;

constexpr double mu_sun = 1.32712440018e20;  // GTOC3 value (docs/model.md §10.3)
constexpr double a_earth = 1.495960829265199e+11;

KeplerElements earth() { return {a_earth, 1.671681163160e-2, 0.8854353079654e-3 * deg, 175.40647696473 * deg, 287.61577546182 * deg, 0.0}; }
KeplerElements asteroid() { return {a_earth, 0.6, 169.0 * deg, 80.0 * deg, 45.0 * deg, 15.0 * deg}; }

double angle_diff(double a, double b) { return std::abs(std::remainder(a - b, trajopt::constants::two_pi)); }

// q and −q are the same frame: align the sign before comparing.
usm::UsmElements aligned(usm::UsmElements u, const usm::UsmElements& ref) {
  const double d = u.e1 * ref.e1 + u.e2 * ref.e2 + u.e3 * ref.e3 + u.eta * ref.eta;
  if (d < 0) { u.e1 = -u.e1; u.e2 = -u.e2; u.e3 = -u.e3; u.eta = -u.eta; }
  return u;
}

void expect_usm_near(const usm::UsmElements& a, const usm::UsmElements& b, double rel) {
  const double vs = std::abs(b.C);  // C, R_f are velocities of scale C; the quaternion has scale 1
  EXPECT_NEAR(a.C, b.C, rel * vs);
  EXPECT_NEAR(a.Rf1, b.Rf1, rel * vs);
  EXPECT_NEAR(a.Rf2, b.Rf2, rel * vs);
  EXPECT_NEAR(a.e1, b.e1, rel);
  EXPECT_NEAR(a.e2, b.e2, rel);
  EXPECT_NEAR(a.e3, b.e3, rel);
  EXPECT_NEAR(a.eta, b.eta, rel);
}

void expect_state_near(const el::CartesianState& a, const el::CartesianState& b, double rel) {
  const double rs = norm(b.r), vs = norm(b.v);
  EXPECT_LE(norm(a.r - b.r), rel * rs) << norm(a.r - b.r);
  EXPECT_LE(norm(a.v - b.v), rel * vs) << norm(a.v - b.v);
}

TEST(Usm, EarthOrbitMatchesDigestValues) {
  // values derived by A.3 with μ_S from the thesis's elements; compared to 1e-13 relative.
  const auto u = usm::usm_from_kepler(earth(), mu_sun);
  const usm::UsmElements ref{2.9789032394743044e4, -4.8517096555566388e2, -1.1220903412487546e2, 4.3091095004290079e-6,
                             -6.4137556044169628e-6, -7.8272902760141749e-1, -6.2236265094431453e-1};
  expect_usm_near(u, ref, 1e-13);
  const auto x = usm::usm_aux(u.C, u.Rf1, u.Rf2, u.e1, u.e2, u.e3, u.eta);
  EXPECT_NEAR(x.ve1, 0.0, 1e-10);
  EXPECT_NEAR(x.ve2, 30287.010037973596, 1e-13 * 3e4);
  EXPECT_NEAR(u.C * x.ve2 * x.ve2 / mu_sun, 2.0590057793483354e-7, 1e-13 * 2e-7);  // ω3 (3.12)
  const auto c = usm::cartesian_from_usm(u, mu_sun);
  expect_state_near(c, {{-3.3144907737401173e10, 1.4331240807036234e11, -2.1665807065426679e6},
                        {-2.9508107650268543e4, -6.8245556573606118e3, 1.4164652330760608e-1}}, 1e-14);
}

TEST(Usm, AsteroidOrbitMatchesDigestValues) {
  const auto u = usm::usm_from_kepler(asteroid(), mu_sun);
  const usm::UsmElements ref{3.7231087255853250e4, -1.8298752742040408e4, -1.2812924609812293e4, 9.8027389347087535e-1,
                             1.7284873590305092e-1, 9.0065546376926930e-2, 3.2781178014123620e-2};
  expect_usm_near(u, ref, 1e-13);
  const auto x = usm::usm_aux(u.C, u.Rf1, u.Rf2, u.e1, u.e2, u.e3, u.eta);
  EXPECT_NEAR(x.ve1, 5781.668671013133, 1e-13 * 6e4);
  EXPECT_NEAR(x.ve2, 58808.568488603516, 1e-13 * 6e4);
  const auto c = usm::cartesian_from_usm(u, mu_sun);
  expect_state_near(c, {{5.600774658443331e10, 2.089831627126481e10, 1.001601078894728e10},
                        {24924.07792265136, -53174.744499060536, 6565.996304094193}}, 1e-14);
}

struct Case {
  const char* name;
  KeplerElements k;
};

std::vector<Case> cases() {
  return {{"earth", earth()},
          {"asteroid", asteroid()},
          {"near_circular", {a_earth, 1e-9, 23.0 * deg, 40.0 * deg, 70.0 * deg, 100.0 * deg}},
          {"near_equatorial", {a_earth, 0.2, 1e-9 * deg, 40.0 * deg, 70.0 * deg, 200.0 * deg}},
          {"near_circular_equatorial", {a_earth, 1e-10, 1e-10 * deg, 10.0 * deg, 20.0 * deg, 30.0 * deg}},
          {"polar", {2.0 * a_earth, 0.3, 90.0 * deg, 300.0 * deg, 250.0 * deg, 350.0 * deg}},
          {"near_retrograde", {a_earth, 0.1, 179.9 * deg, 10.0 * deg, 20.0 * deg, 30.0 * deg}}};
}

TEST(Usm, DirectUsmToCartesianAgreesWithKeplerRoute) {
  // Two independent maps from the same elements: A.3 then the direct map, and the
  // perifocal route of core/elements.hpp (A.2).
  for (const auto& c : cases()) {
    SCOPED_TRACE(c.name);
    const auto a = usm::cartesian_from_usm(usm::usm_from_kepler(c.k, mu_sun), mu_sun);
    const auto b = el::cartesian_from_kepler(c.k, mu_sun);
    expect_state_near(a, b, 1e-14);
  }
}

TEST(Usm, RoundTripsTo1e14) {
  for (const auto& c : cases()) {
    SCOPED_TRACE(c.name);
    const auto u = usm::usm_from_kepler(c.k, mu_sun);
    // USM7 → Cartesian → USM7
    const auto x = usm::cartesian_from_usm(u, mu_sun);
    expect_usm_near(aligned(usm::usm_from_cartesian(x.r, x.v, mu_sun), u), u, 1e-14);
    // Cartesian → USM7 → Cartesian
    expect_state_near(usm::cartesian_from_usm(usm::usm_from_cartesian(x.r, x.v, mu_sun), mu_sun), x, 1e-14);
    // Kepler → USM7 → Kepler: a, e, i always; Ω, ω, θ where defined, else the defined sums
    const auto k = usm::kepler_from_usm(u, mu_sun);
    EXPECT_NEAR(k.semi_major_axis_m, c.k.semi_major_axis_m, 1e-14 * c.k.semi_major_axis_m);
    EXPECT_NEAR(k.eccentricity, c.k.eccentricity, 1e-14);
    EXPECT_NEAR(k.inclination_rad, c.k.inclination_rad, 1e-14);
    const double lam = k.raan_rad + k.argument_of_periapsis_rad + k.true_anomaly_rad;
    const double lam0 = c.k.raan_rad + c.k.argument_of_periapsis_rad + c.k.true_anomaly_rad;
    EXPECT_LT(angle_diff(lam, lam0), 1e-14 * 8);  // true longitude: defined for every orbit
    if (c.k.eccentricity > 1e-3 && c.k.inclination_rad > 1e-3) {
      EXPECT_LT(angle_diff(k.raan_rad, c.k.raan_rad), 1e-13);
      EXPECT_LT(angle_diff(k.argument_of_periapsis_rad, c.k.argument_of_periapsis_rad), 1e-13);
      EXPECT_LT(angle_diff(k.true_anomaly_rad, c.k.true_anomaly_rad), 1e-13);
    }
    if (c.k.eccentricity > 1e-3) {  // longitude of periapsis Ω + ω (defined when e > 0)
      EXPECT_LT(angle_diff(k.raan_rad + k.argument_of_periapsis_rad, c.k.raan_rad + c.k.argument_of_periapsis_rad), 1e-13);
    }
  }
}

TEST(Usm, CircularEquatorialDegenerateAnglesFollowA4) {
  const KeplerElements k0{a_earth, 0.0, 0.0, 0.0, 0.0, 75.0 * deg};
  const auto k = usm::kepler_from_usm(usm::usm_from_kepler(k0, mu_sun), mu_sun);
  EXPECT_EQ(k.raan_rad, 0.0);                 // (A.50)
  EXPECT_EQ(k.argument_of_periapsis_rad, 0.0);  // (A.53)
  EXPECT_NEAR(k.true_anomaly_rad, 75.0 * deg, 1e-15);
  EXPECT_EQ(k.eccentricity, 0.0);
}

TEST(Usm, QuaternionStaysUnitAndFrameOrthonormal) {
  for (const auto& c : cases()) {
    const auto u = usm::usm_from_kepler(c.k, mu_sun);
    EXPECT_NEAR(u.e1 * u.e1 + u.e2 * u.e2 + u.e3 * u.e3 + u.eta * u.eta, 1.0, 4e-16);
    const auto f = usm::orbital_frame(u.e1, u.e2, u.e3, u.eta);
    EXPECT_NEAR(dot(f.e1, f.e2), 0.0, 1e-15);
    EXPECT_NEAR(norm(cross(f.e1, f.e2) - f.e3), 0.0, 1e-15);
  }
}

TEST(Usm, PureRetrogradeOrbitIsReportedNotNaN) {
  const KeplerElements k{a_earth, 0.1, 180.0 * deg, 10.0 * deg, 20.0 * deg, 30.0 * deg};
  try {
    (void)usm::usm_from_kepler(k, mu_sun);
    FAIL() << "no exception";
  } catch (const usm::UsmSingularity& e) {
    EXPECT_NE(std::string(e.what()).find("pure retrograde"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cartesian"), std::string::npos) << e.what();
  }
  // Cartesian state with h along −z exactly
  const Vec3<double> r{1.5e11, 0, 0}, v{0, -3e4, 0};
  EXPECT_THROW((void)usm::usm_from_cartesian(r, v, mu_sun), usm::UsmSingularity);
  EXPECT_THROW((void)usm::kepler_from_usm({3e4, 0, 0, 1, 0, 0, 0}, mu_sun), usm::UsmSingularity);
  EXPECT_THROW((void)usm::cartesian_from_usm({3e4, 0, 0, 0.6, 0.8, 0, 0}, mu_sun), std::invalid_argument);
}

}  // namespace
