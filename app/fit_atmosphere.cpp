// `trajopt fit-atmosphere TABLE.csv [--out atmosphere.yaml] [--model polynomial|bspline] ...`
// reads a tabulated atmosphere, fits the Petrovic-T model family (or cubic B-splines)
// under the seed's criteria and writes a scenario atmosphere block, the fit report CSV and, for
// B-splines, the sampled table and the spline coefficients. Summary on stdout.
#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>

#include "commands.hpp"
#include "fit/emit.hpp"
#include "fit/fit.hpp"
#include "fit/table.hpp"
#include "output/atomic_file.hpp"
#include "output/csv.hpp"

namespace trajopt::app {
namespace {

namespace fs = std::filesystem;

bool set_criterion(fit::FitCriteria& c, const std::string& kv, std::string& err) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos) {
    err = "expected KEY=VALUE, found '" + kv + "'";
    return false;
  }
  const std::string k = kv.substr(0, eq), v = kv.substr(eq + 1);
  const std::optional<double> number = output::parse_number(v);
  if (!number) {
    err = k + ": not a number: '" + v + "'";
    return false;
  }
  const double x = *number;
  if (k == "std_factor") c.std_factor = x;
  else if (k == "max_factor") c.max_factor = x;
  else if (k == "max_order") c.max_order = static_cast<int>(x);
  else if (k == "max_density_order") c.max_density_order = static_cast<int>(x);
  else if (k == "window_km") c.window_km = x;
  else if (k == "min_section_km") c.min_section_km = x;
  else if (k == "temperature_spread_k") c.temperature_spread_k = x;
  else if (k == "log_density_spread") c.log_density_spread = x;
  else if (k == "density_spread_kgpm3") c.density_spread_kgpm3 = x;
  else if (k == "density_std_spread_kgpm3") c.density_std_spread_kgpm3 = x;
  else {
    err = "unknown criterion '" + k +
          "' (known: std_factor, max_factor, max_order, max_density_order, window_km, min_section_km, temperature_spread_k, "
          "log_density_spread, density_spread_kgpm3, density_std_spread_kgpm3)";
    return false;
  }
  return true;
}

}  // namespace

int run_fit_atmosphere(const FitAtmosphereOptions& o) {
  const char* me = "trajopt fit-atmosphere";
  fit::FitOptions fo;
  fo.family = o.model == "bspline" ? fit::ModelFamily::bspline : fit::ModelFamily::polynomial;
  fo.continuity = o.continuity == "none" ? fit::Continuity::none : o.continuity == "slope" ? fit::Continuity::slope : fit::Continuity::value;
  fo.solver = o.solver == "cholmod" ? fit::SparseMethod::cholmod : fit::SparseMethod::spqr;
  fo.temperature_breaks_km = o.temperature_breaks_km;
  fo.temperature_orders = o.temperature_orders;
  fo.density_order = o.density_order;
  fo.smoothing = o.smoothing;
  fo.initial_knot_spacing_km = o.knot_spacing_km;
  for (const auto& kv : o.criteria) {
    std::string err;
    if (!set_criterion(fo.criteria, kv, err)) {
      fmt::print(stderr, "{}: --criteria: {}\n", me, err);
      return exit_usage;
    }
  }
  if (o.latitude.size() > 1 || o.longitude.size() > 1) {
    fmt::print(stderr, "{}: give --latitude and --longitude at most once\n", me);
    return exit_usage;
  }
  const fs::path out = o.out.empty() ? fs::path(fs::path(o.table).stem().string() + "_fit.yaml") : fs::path(o.out);
  const fs::path stem = out.parent_path() / out.stem();
  const fs::path report = o.report.empty() ? fs::path(stem.string() + "_report.csv") : fs::path(o.report);
  const fs::path table_csv = stem.string() + "_table.csv", coef_csv = stem.string() + "_bspline.csv";

  fit::FitData data;
  fit::AtmosphereFit result;
  try {
    const auto table = fit::read_atmosphere_table(o.table);
    std::optional<double> lat, lon;
    if (!o.latitude.empty()) lat = o.latitude.front();
    if (!o.longitude.empty()) lon = o.longitude.front();
    data = fit::select_launch_curve(table, lat, lon);
    result = fit::fit_atmosphere(data, fo);
  } catch (const fit::FitInputError& e) {
    fmt::print(stderr, "{}: {}\n", me, e.what());
    return exit_usage;
  } catch (const fit::SparseSolveError& e) {
    fmt::print(stderr, "{}: {}: {}\n", me, o.table, e.what());
    return exit_usage;
  }

  fit::EmitInfo info;
  info.source = o.table;
  info.report_name = report.filename().string();
  info.data = &data;
  info.upper_scale_height_m = o.upper_scale_height_m;
  std::vector<std::pair<fs::path, std::string>> files;
  std::string extra;
  if (fo.family == fit::ModelFamily::polynomial) {
    files.push_back({out, fit::polynomial_yaml(result, info)});
  } else {
    const auto sampling = fit::sample_for_table(result, data);
    files.push_back({out, fit::bspline_yaml(result, info, table_csv.filename().string(), coef_csv.filename().string(), sampling)});
    files.push_back({table_csv, fit::bspline_table_csv(result, sampling)});
    files.push_back({coef_csv, fit::bspline_coefficients_csv(result)});
    extra = fmt::format("table for the scenario: {} rows ({} per spline interval), max deviation from the splines {:.3g} K, {:.3g} in ln rho\n",
                        sampling.altitude_km.size(), sampling.subdivisions, sampling.max_temperature_dev_k, sampling.max_log_density_dev);
  }
  files.push_back({report, fit::report_csv(result)});
  try {
    for (const auto& [path, text] : files) output::write_file_atomically(path, text);
  } catch (const std::exception& e) {
    fmt::print(stderr, "{}: {}\n", me, e.what());
    return exit_failed;
  }
  if (!o.quiet) {
    std::string written;
    for (const auto& f : files) written += (written.empty() ? "" : ", ") + f.first.string();
    fmt::print("{}{}wrote {}\n", fit::summary_text(result, info), extra, written);
  }
  return result.criteria_checked && !result.criteria_met ? exit_failed : exit_ok;
}

}  // namespace trajopt::app
