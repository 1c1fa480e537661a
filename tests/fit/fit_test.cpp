// Atmosphere fitting: the sparse solvers against dense Eigen, the Petrovic-T model
// recovered from a noisy table sampled from it, continuity at joins, B-spline smoothness.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>

#include "fit/fit.hpp"
#include "fit/sparse_lsq.hpp"
#include "fit/fit_test_util.hpp"

namespace trajopt::fit {
namespace {

using namespace trajopt::fit::testing;

// ------------------------------------------------------------------ sparse least squares ----

SparseSystem random_system(int m, int n, unsigned seed, Eigen::MatrixXd& dense) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  SparseSystem s(m, n);
  dense = Eigen::MatrixXd::Zero(m, n);
  for (int r = 0; r < m; ++r) {
    const int c0 = (r * (n - 3)) / m;  // banded, like the B-spline design
    for (int c = c0; c < c0 + 4 && c < n; ++c) {
      const double v = u(rng);
      s.add(r, c, v);
      dense(r, c) = v;
    }
    s.rhs[static_cast<std::size_t>(r)] = u(rng);
  }
  return s;
}

TEST(SparseLeastSquares, SpqrAndCholmodMatchDenseQrAndLeverage) {
  Eigen::MatrixXd A;
  const auto s = random_system(400, 30, 7, A);
  const Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(s.rhs.data(), s.rows);
  const Eigen::VectorXd x_dense = A.colPivHouseholderQr().solve(b);
  SparseSolveOptions so;
  so.leverage = true;
  const auto q = solve_least_squares(s, so);
  so = {};
  so.method = SparseMethod::cholmod;
  const auto c = solve_least_squares(s, so);
  const Eigen::MatrixXd H = A * (A.transpose() * A).inverse() * A.transpose();
  for (int k = 0; k < s.cols; ++k) {
    EXPECT_NEAR(q.x[static_cast<std::size_t>(k)], x_dense[k], 1e-11 * (1 + std::abs(x_dense[k])));
    EXPECT_NEAR(c.x[static_cast<std::size_t>(k)], x_dense[k], 1e-9 * (1 + std::abs(x_dense[k])));
  }
  for (int r = 0; r < s.rows; ++r) EXPECT_NEAR(q.leverage[static_cast<std::size_t>(r)], H(r, r), 1e-11);
  EXPECT_EQ(q.rank, s.cols);
}

TEST(SparseLeastSquares, RankDeficientIsRejected) {
  SparseSystem s(10, 3);
  for (int r = 0; r < 10; ++r) {
    s.add(r, 0, 1.0 + r);
    s.add(r, 1, 2.0 * (1.0 + r));  // column 1 = 2 × column 0
    s.add(r, 2, 1.0);
    s.rhs[static_cast<std::size_t>(r)] = r;
  }
  EXPECT_THROW(solve_least_squares(s), SparseSolveError);
  SparseSolveOptions so;
  so.method = SparseMethod::cholmod;
  EXPECT_THROW(solve_least_squares(s, so), SparseSolveError);
}

// ------------------------------------------------------------------ seed model recovered ----

// Coefficients of p(c + w u) in u from monomials in h (long double binomials): the truth in the
// fit's scaled basis, where coefficients are well determined.
std::vector<double> to_u(const std::vector<double>& ch, double c, double w, std::size_t n) {
  std::vector<long double> out(n, 0.0L);
  for (std::size_t k = 0; k < ch.size(); ++k) {
    long double binom = 1;
    for (std::size_t i = 0; i <= k; ++i) {
      if (i < n) out[i] += ch[k] * binom * std::pow(static_cast<long double>(c), static_cast<long double>(k - i)) *
                           std::pow(static_cast<long double>(w), static_cast<long double>(i));
      binom = binom * static_cast<long double>(k - i) / static_cast<long double>(i + 1);
    }
  }
  return {out.begin(), out.end()};
}

// σ of each coefficient a_i of Σ a_i u^i fitted by ordinary least squares to rows of noise σ
// (dense Eigen, independent of the sparse code): σ·sqrt(diag((VᵀV)⁻¹)).
std::vector<double> coefficient_sigmas(const std::vector<double>& h, double lo, double hi, bool last, double c, double w, int order,
                                       double sigma) {
  std::vector<double> u;
  for (double x : h)
    if (x >= lo && (x < hi || (last && x <= hi))) u.push_back((x - c) / w);
  Eigen::MatrixXd V(static_cast<Eigen::Index>(u.size()), order + 1);
  for (std::size_t r = 0; r < u.size(); ++r)
    for (int k = 0; k <= order; ++k) V(static_cast<Eigen::Index>(r), k) = std::pow(u[r], k);
  const Eigen::MatrixXd C = (V.transpose() * V).inverse();
  std::vector<double> s;
  for (int k = 0; k <= order; ++k) s.push_back(sigma * std::sqrt(C(k, k)));
  return s;
}

TEST(PolynomialFit, FixedSeedStructureRecoversSeedCoefficientsWithinNoise) {
  TableSpec spec;
  spec.neighbours = false;
  const FitData d = make_table(spec);
  FitOptions o;
  o.continuity = Continuity::none;  // the seed's own fit is discontinuous at its breaks
  o.temperature_breaks_km = seed().temperature_boundaries_km;
  o.temperature_orders = {1, 2, 6, 8, 0};
  o.density_order = 10;
  // Seed section 5 is constant from 170.05 km up to the top of the table (320 km).
  const AtmosphereFit f = fit_atmosphere(d, o);
  ASSERT_EQ(f.temperature.size(), 5u);
  EXPECT_FALSE(f.criteria_checked);  // no neighbouring curves, no explicit spreads
  for (std::size_t k = 0; k < 5; ++k) {
    const auto& s = f.temperature[k];
    EXPECT_EQ(s.order, o.temperature_orders[k]);
    const auto truth = to_u(seed().temperature_coefficients[k], s.centre_km, s.half_width_km, s.coefficients_u.size());
    const auto sig = coefficient_sigmas(d.altitude_km, s.lower_km, s.upper_km, k == 4, s.centre_km, s.half_width_km, s.order, spec.sigma_t);
    for (std::size_t i = 0; i < truth.size(); ++i)
      EXPECT_LT(std::abs(s.coefficients_u[i] - truth[i]), 5 * sig[i]) << "section " << k + 1 << " coefficient " << i;
    // Monomials in h km (what the YAML gets) reproduce the scaled polynomial.
    for (double h = s.lower_km; h <= s.upper_km; h += (s.upper_km - s.lower_km) / 50)
      EXPECT_NEAR(horner(s.coefficients_km, h), s.value(h), 1e-9 * std::abs(s.value(h)));
  }
  const auto& L = f.log_density.front();
  const auto truth = to_u(seed().log_density_coefficients, L.centre_km, L.half_width_km, 11);
  const auto sig = coefficient_sigmas(d.altitude_km, L.lower_km, L.upper_km, true, L.centre_km, L.half_width_km, 10, spec.sigma_ln);
  for (std::size_t i = 0; i < 11; ++i) EXPECT_LT(std::abs(L.coefficients_u[i] - truth[i]), 5 * sig[i]) << "ln rho coefficient " << i;
  // T and ρ over the range: within the noise-implied prediction error, max leverage of a
  // polynomial LS on a uniform grid ≈ (p+1)²/n, so |Δ| ≲ 5σ(p+1)/sqrt(n) with n the rows.
  double max_dt = 0, max_dl = 0;
  for (std::size_t i = 0; i < d.rows(); ++i) {
    const double h = d.altitude_km[i];
    const int k = seed_section(h);
    const double n = static_cast<double>(f.stats[static_cast<std::size_t>(k)].rows);
    const double bound_t = 5 * spec.sigma_t * (o.temperature_orders[static_cast<std::size_t>(k)] + 1) / std::sqrt(n);
    EXPECT_LT(std::abs(f.temperature_at(h) - seed_temperature(h)), bound_t) << h;
    EXPECT_LT(std::abs(f.log_density_at(h) - seed_log_density(h)), 5 * spec.sigma_ln * 11 / std::sqrt(d.rows())) << h;
    max_dt = std::max(max_dt, std::abs(f.temperature_at(h) - seed_temperature(h)));
    max_dl = std::max(max_dl, std::abs(f.log_density_at(h) - seed_log_density(h)));
  }
  // The residual RMS is the noise (a unbiased fit of the right model).
  for (const auto& st : f.stats)
    if (st.quantity == "temperature_k") {
      EXPECT_NEAR(st.rms_error, spec.sigma_t, 0.1 * spec.sigma_t) << st.section;
    }
  std::printf("  refit of the seed structure: max |T - T_seed| = %.3g K, max |ln rho - seed| = %.3g (noise %.3g K, %.3g)\n", max_dt,
              max_dl, spec.sigma_t, spec.sigma_ln);
}

TEST(PolynomialFit, AutomaticStructureMeetsSeedCriteriaOnSeedTable) {
  const TableSpec spec;
  const FitData d = make_table(spec);
  FitOptions o;
  o.continuity = Continuity::none;
  const AtmosphereFit f = fit_atmosphere(d, o);
  EXPECT_TRUE(f.criteria_checked);
  EXPECT_TRUE(f.criteria_met);
  EXPECT_LE(f.temperature.size(), 8u);
  for (const auto& s : f.temperature) EXPECT_LE(s.order, 8);
  EXPECT_LE(f.log_density.front().order, 10);
  // Against the TRUE model (not the noisy data): within each section's max-error limit (R2),
  // which is what the criteria promise, plus the noise.
  for (const auto& st : f.stats) {
    if (st.quantity != "temperature_k") continue;
    for (std::size_t i = 0; i < d.rows(); ++i) {
      const double h = d.altitude_km[i];
      if (h < st.lower_km || h >= st.upper_km) continue;
      ASSERT_LT(std::abs(f.temperature_at(h) - seed_temperature(h)), st.max_limit + 5 * spec.sigma_t) << h;
    }
  }
  for (std::size_t i = 0; i < d.rows(); ++i)
    ASSERT_LT(std::abs(f.log_density_at(d.altitude_km[i]) - seed_log_density(d.altitude_km[i])), 5 * spec.sigma_ln) << d.altitude_km[i];
  // The seed's ln ρ is a 10th-order polynomial: lower orders cannot meet R1 at this noise.
  EXPECT_EQ(f.log_density.front().order, 10);
}

// ------------------------------------------------------------------ continuity at joins ----

void expect_continuity(const AtmosphereFit& f, bool slope) {
  for (std::size_t k = 0; k + 1 < f.temperature.size(); ++k) {
    const auto& a = f.temperature[k];
    const auto& b = f.temperature[k + 1];
    ASSERT_EQ(a.upper_km, b.lower_km);
    const double x = a.upper_km;
    EXPECT_NEAR(a.value(x), b.value(x), 1e-10 * std::abs(a.value(x))) << "join " << k + 1 << " at " << x;
    // The emitted monomials in h km as well (what the scenario evaluates), up to the rounding
    // bound of Horner's rule in double: 2n*eps*sum|c_i||h|^i for each side.
    auto bound = [&](const std::vector<double>& c) {
      double m = 0;
      for (std::size_t i = 0; i < c.size(); ++i) m += std::abs(c[i]) * std::pow(std::abs(x), static_cast<double>(i));
      return 2.0 * static_cast<double>(c.size()) * 2.2e-16 * m;
    };
    EXPECT_NEAR(horner(a.coefficients_km, x), horner(b.coefficients_km, x), bound(a.coefficients_km) + bound(b.coefficients_km) + 1e-10 * std::abs(a.value(x)))
        << "join " << k + 1;
    if (slope) {
      EXPECT_NEAR(a.derivative(x), b.derivative(x), 1e-9 * (1 + std::abs(a.derivative(x)))) << "join " << k + 1;
    }
  }
}

TEST(PolynomialFit, ValueContinuityAtJoinsIsExact) {
  TableSpec spec;
  spec.smooth_temperature = true;
  const FitData d = make_table(spec);
  FitOptions o;
  o.continuity = Continuity::value;
  const AtmosphereFit f = fit_atmosphere(d, o);
  ASSERT_GE(f.temperature.size(), 2u);
  expect_continuity(f, false);
  EXPECT_TRUE(f.criteria_met);
  // Fixed structure too, and without continuity the same breaks give visible jumps.
  o.temperature_breaks_km = {50, 120, 200};
  o.temperature_orders = {3, 3, 3, 3};
  expect_continuity(fit_atmosphere(d, o), false);
  o.continuity = Continuity::none;
  const auto g = fit_atmosphere(d, o);
  EXPECT_GT(std::abs(g.temperature[0].value(50) - g.temperature[1].value(50)), 1e-6);
}

TEST(PolynomialFit, SlopeContinuityAtJoinsIsExact) {
  TableSpec spec;
  spec.smooth_temperature = true;
  const FitData d = make_table(spec);
  FitOptions o;
  o.continuity = Continuity::slope;
  o.temperature_breaks_km = {40, 100, 180, 250};
  o.temperature_orders = {8, 8, 8, 8, 8};
  const AtmosphereFit f = fit_atmosphere(d, o);
  expect_continuity(f, true);
  // The truth is smooth and order 8 resolves 15 sin(h/25) over <= 80 km to ~1e-4 K, so the
  // constrained fit follows it to a few noise sigma/sqrt(rows per section): far below 0.05 K.
  for (double h = 0; h < 320; h += 1.7) EXPECT_NEAR(f.temperature_at(h), truth_temperature(spec, h), 0.05) << h;
  // A constraint can only raise the residual of the same structure fitted without it.
  o.continuity = Continuity::none;
  const auto g = fit_atmosphere(d, o);
  double sf = 0, sg = 0;
  for (std::size_t k = 0; k < 5; ++k) {
    sf += f.stats[k].rms_error * f.stats[k].rms_error * static_cast<double>(f.stats[k].rows);
    sg += g.stats[k].rms_error * g.stats[k].rms_error * static_cast<double>(g.stats[k].rows);
  }
  EXPECT_GE(sf, sg * (1 - 1e-12));
}

// ------------------------------------------------------------------ B-splines ----

TEST(BSplineFit, C2AtBreaksAndRecoversSmoothModel) {
  TableSpec spec;
  spec.smooth_temperature = true;
  const FitData d = make_table(spec);
  FitOptions o;
  o.family = ModelFamily::bspline;
  const AtmosphereFit coarse = fit_atmosphere(d, o);  // default 20 km start: meets the criteria
  EXPECT_TRUE(coarse.criteria_met);
  // 5 km knots: the cubic-spline approximation error of these smooth curves, ~(4th derivative)*D^4/384,
  // is < 1e-4, so what is left is noise (prediction sigma*sqrt(4/rows per interval) << sigma).
  o.initial_knot_spacing_km = 5;
  const AtmosphereFit f = fit_atmosphere(d, o);
  EXPECT_TRUE(f.criteria_met);
  for (const BSpline* sp : {&f.temperature_spline, &f.log_density_spline}) {
    const BSpline d1 = sp->derivative(), d2 = d1.derivative(), d3 = d2.derivative();
    const auto br = sp->breaks();
    bool third_jumps = false;
    for (std::size_t k = 1; k + 1 < br.size(); ++k) {
      const double x = br[k], e = 1e-9 * (1 + std::abs(x));
      EXPECT_NEAR(sp->value(x - e), sp->value(x + e), 1e-7 * (1 + std::abs(sp->value(x))));
      EXPECT_NEAR(d1.value(x - e), d1.value(x + e), 1e-6 * (1 + std::abs(d1.value(x))));
      EXPECT_NEAR(d2.value(x - e), d2.value(x + e), 1e-6 * (1 + std::abs(d2.value(x))));
      third_jumps |= std::abs(d3.value(x - e) - d3.value(x + e)) > 1e-9;
    }
    EXPECT_TRUE(third_jumps);  // a cubic spline, not one polynomial: the breaks are real kinks
  }
  for (std::size_t i = 0; i < d.rows(); i += 7) {
    const double h = d.altitude_km[i];
    ASSERT_NEAR(f.temperature_at(h), truth_temperature(spec, h), 10 * spec.sigma_t) << h;
    ASSERT_NEAR(f.log_density_at(h), seed_log_density(h), 10 * spec.sigma_ln) << h;
  }
  // CHOLMOD on the normal equations gives the same spline (the B-spline basis is well conditioned).
  o.solver = SparseMethod::cholmod;
  const AtmosphereFit g = fit_atmosphere(d, o);
  ASSERT_EQ(g.temperature_spline.coefficients.size(), f.temperature_spline.coefficients.size());
  for (std::size_t i = 0; i < f.temperature_spline.coefficients.size(); ++i)
    EXPECT_NEAR(g.temperature_spline.coefficients[i], f.temperature_spline.coefficients[i], 1e-8);
}

TEST(FitOptionsCheck, OneCurveWithoutSpreadsNeedsCriteriaOrStructure) {
  TableSpec spec;
  spec.neighbours = false;
  spec.rows = 2000;
  const FitData d = make_table(spec);
  try {
    fit_atmosphere(d, FitOptions{});
    FAIL() << "expected FitInputError";
  } catch (const FitInputError& e) {
    EXPECT_NE(std::string(e.what()).find("synthetic.csv: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--criteria"), std::string::npos) << e.what();
  }
  FitOptions o;
  o.criteria.temperature_spread_k = 1.0;
  o.criteria.log_density_spread = 0.1;
  o.criteria.density_spread_kgpm3 = 1e-3;
  o.criteria.density_std_spread_kgpm3 = 1e-4;
  const auto f = fit_atmosphere(d, o);
  EXPECT_TRUE(f.criteria_checked);
}

}  // namespace
}  // namespace trajopt::fit
