#pragma once
// Text products of a fit: the scenario atmosphere block, the fit report (CSV and the
// stdout summary in the layout of seed Tables 7.1 and 7.3) and, for the B-spline family, the
// dense table and the spline coefficients. Strings only; the app writes them atomically.
//
//   polynomial  `atmosphere.model: mars_gram_2005_fit` exactly as configs/atmosphere/
//               mars_gram_2005_fit.yaml: per section monomials in h [km] (converted from the
//               scaled fit in long double and printed %.17g, so E9's rounding disaster cannot
//               recur), one ln ρ polynomial, upper_temperature_k = T(top) (continuous above).
//   bspline     the scenario schema has no spline model, so `atmosphere.model: table` with a CSV
//               sampled from the splines (each break subdivided until the tabulated model's
//               monotone cubic interpolation reproduces the spline to ≤ 10 % of the fit's RMS
//               error) and the coefficients in a side CSV `quantity,index,value`
//               (quantity = degree | knot_km | temperature_k | log_density).
#include <string>
#include <vector>

#include "fit/fit.hpp"

namespace trajopt::fit {

struct EmitInfo {
  std::string source;            // table file as given
  std::string report_name;       // report CSV file name (for the YAML comment)
  const FitData* data = nullptr;
  double upper_scale_height_m = 25.0e3;
};

std::string polynomial_yaml(const AtmosphereFit& fit, const EmitInfo& info);

struct TableSampling {
  std::vector<double> altitude_km;
  int subdivisions = 1;                 // per spline interval
  double max_temperature_dev_k = 0;     // tabulated model vs spline, over the data rows
  double max_log_density_dev = 0;
};
// Altitudes for the dense table: union of both splines' breaks, each interval subdivided.
TableSampling sample_for_table(const AtmosphereFit& fit, const FitData& data);
std::string bspline_yaml(const AtmosphereFit& fit, const EmitInfo& info, const std::string& table_csv_name,
                         const std::string& coefficients_csv_name, const TableSampling& sampling);
std::string bspline_table_csv(const AtmosphereFit& fit, const TableSampling& sampling);
std::string bspline_coefficients_csv(const AtmosphereFit& fit);

// quantity,section,lower_altitude_km,upper_altitude_km,order,rows,rms_error,max_error,
// max_prediction_std,max_curves_difference,std_limit,max_limit,checked,pass — one row per
// temperature section / spline interval, per ln ρ section / interval, and one `density_kgpm3`
// row for R3/R4 (there max_prediction_std = std of exp(fit) − ρ, std_limit = max std of the
// data-curves differences).
std::string report_csv(const AtmosphereFit& fit);
std::string summary_text(const AtmosphereFit& fit, const EmitInfo& info);

}  // namespace trajopt::fit
