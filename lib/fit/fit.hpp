#pragma once
// Fitting a tabulated atmosphere (launch-site curve T(h), ρ(h), plus neighbouring latitude/
// longitude curves) into smooth models the integrators — TSI above all — can use (Petrovic-T
// §7.2.1, App. B; docs/model.md §4.1).
//
// (a) polynomial: T in sections of polynomials of order ≤ max_order (8), ln ρ one polynomial of
//     order ≤ max_density_order (10) — exactly the thesis's model and the scenario schema's
//     `mars_gram_2005_fit`. Sections and orders are chosen automatically: the bottom section is
//     extended upwards as far as an order-max_order fit passes the criteria (bisection on the
//     end row), then the lowest passing order is taken; the next section starts at that end.
//     Finally all sections are fitted together as ONE sparse least-squares problem (block
//     sparse: a row touches only its section's unknowns) with SPQR.
//     Each section uses a scaled variable u = (h − centre)/half_width ∈ [−1, 1] (erratum E9:
//     monomials in h km of order 10 are catastrophically conditioned) and a hierarchical basis:
//       value continuity  (1−u)/2, (1+u)/2, bubbles P_j(u) − P_{j−2}(u)   (j = 2..order)
//       slope continuity  cubic Hermite functions of end values and end slopes dT/dh, bubbles
//                         (1−u²)² P_{j−4}(u) (j = 4..order); orders < 3 are raised to 3
//     whose end values/slopes are unknowns SHARED by the two sections meeting at a join. This is
//     the null-space (elimination) method with an explicit sparse null-space basis: continuity
//     holds by construction, to rounding, with no penalty weights and no extra rows.
// (b) bspline: smoothing cubic B-splines (C2) for T and ln ρ; design matrix banded (4 entries a
//     row) plus a weak penalty on second divided differences of the coefficients (P-spline)
//     that only matters where data are sparse. Knots start uniform and intervals that fail the
//     criteria are bisected. Solved with SPQR (default) or CHOLMOD on the normal equations.
//
// Criteria (seed §7.2.1, for T per section and ln ρ; "spread" = the maximum difference between
// the launch curve and any neighbouring curve over the section, widened to at least window_km):
//   R1  max prediction standard deviation (polyval's δ = s·sqrt(1 + h_i)) ≤ spread / std_factor
//   R2  max |fit − launch curve| ≤ max_factor · spread
//   density, in kg/m³ over the whole range:
//   R3  max |exp(fit) − ρ| ≤ max_factor · max |ρ_j − ρ|
//   R4  std(exp(fit) − ρ) ≤ max_j std(ρ_j − ρ)
// Without neighbouring curves give the spreads explicitly (FitCriteria::*_spread*), or fix the
// structure (breaks, orders) and the criteria are reported as unchecked.
#include <string>
#include <vector>

#include "fit/bspline.hpp"
#include "fit/sparse_lsq.hpp"
#include "fit/table.hpp"

namespace trajopt::fit {

enum class ModelFamily { polynomial, bspline };
enum class Continuity { none, value, slope };
inline const char* to_string(ModelFamily m) { return m == ModelFamily::polynomial ? "polynomial" : "bspline"; }
inline const char* to_string(Continuity c) {
  return c == Continuity::none ? "none" : c == Continuity::value ? "value" : "slope";
}

struct FitCriteria {
  double std_factor = 10.0;  // R1: "an order of magnitude below the spread"
  double max_factor = 1.0;   // R2, R3
  int max_order = 8;          // per temperature section
  int max_density_order = 10;
  double window_km = 10.0;       // minimum altitude window of the spread
  double min_section_km = 1.0;   // shortest automatic temperature section
  // Explicit spreads (> 0 replaces the one measured from neighbouring curves).
  double temperature_spread_k = 0;
  double log_density_spread = 0;
  double density_spread_kgpm3 = 0;
  double density_std_spread_kgpm3 = 0;
};

struct FitOptions {
  ModelFamily family = ModelFamily::polynomial;
  Continuity continuity = Continuity::value;
  FitCriteria criteria;
  SparseMethod solver = SparseMethod::spqr;  // (a) always uses SPQR (it needs R for R1)
  // (a) fixed structure: interior temperature breaks [km] and one order per section; empty =
  // automatic. density_order 0 = automatic.
  std::vector<double> temperature_breaks_km;
  std::vector<int> temperature_orders;
  int density_order = 0;
  // (b)
  double smoothing = 1e-3;              // penalty weight relative to the data per coefficient
  double initial_knot_spacing_km = 20.0;
  double min_knot_spacing_km = 0.05;
  int max_refinements = 30;
};

struct PolynomialSection {
  double lower_km = 0, upper_km = 0;
  int order = 0;
  double centre_km = 0, half_width_km = 1;  // u = (h − centre)/half_width
  std::vector<double> coefficients_u;        // Σ a_i u^i
  std::vector<double> coefficients_km;       // Σ c_i h^i, h in km (scenario schema)
  double value(double h_km) const;
  double derivative(double h_km) const;  // d/dh [per km]
};

struct SectionStats {
  std::string quantity;  // temperature_k | log_density | density_kgpm3 (global R3/R4 row)
  int section = 0;       // 1-based
  double lower_km = 0, upper_km = 0;
  int order = 0;
  std::size_t rows = 0;
  double rms_error = 0, max_error = 0;
  double max_prediction_std = 0;     // R1 statistic (density row: std of the kg/m³ difference)
  double max_curves_difference = 0;  // spread (density row: max data-curves difference, kg/m³)
  double std_limit = 0, max_limit = 0;
  bool checked = false, pass = true;
};

// Seed Table 7.3 quantities.
struct DensityStats {
  double max_prediction_std_ln = 0, max_diff_ln = 0, max_curves_diff_ln = 0;
  double max_diff_kgpm3 = 0, max_curves_diff_kgpm3 = 0, std_diff_kgpm3 = 0, max_curves_std_kgpm3 = 0;
  bool checked = false, pass = true;
};

struct SolveRecord {
  std::string what;  // e.g. "temperature (joint)"
  int rows = 0, cols = 0;
  std::size_t nnz = 0;
  SparseMethod method = SparseMethod::spqr;
  double assemble_s = 0, solve_s = 0, leverage_s = 0;
};

struct AtmosphereFit {
  ModelFamily family = ModelFamily::polynomial;
  Continuity continuity = Continuity::value;
  double bottom_km = 0, top_km = 0;
  std::vector<PolynomialSection> temperature, log_density;  // (a)
  BSpline temperature_spline, log_density_spline;            // (b)
  std::vector<SectionStats> stats;
  DensityStats density;
  std::vector<SolveRecord> final_solves;
  int solves = 0;          // all least-squares solves, selection included
  double fit_s = 0;        // wall time of fit_atmosphere
  bool criteria_checked = false, criteria_met = true;
  std::vector<std::string> notes;

  double temperature_at(double h_km) const;   // [K], inside [bottom, top]
  double log_density_at(double h_km) const;   // ln(ρ / (kg/m³))
  int temperature_section(double h_km) const;
};

// Throws FitInputError for unusable options/data (e.g. no spreads and no fixed structure).
AtmosphereFit fit_atmosphere(const FitData& data, const FitOptions& options);

// Monomials in h [km] of Σ a_i ((h − c)/w)^i (long double binomial expansion).
std::vector<double> monomials_in_km(const std::vector<double>& coefficients_u, double centre_km, double half_width_km);

}  // namespace trajopt::fit
