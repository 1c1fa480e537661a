#include "fit/emit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "models/atmosphere.hpp"
#include "output/csv.hpp"

namespace trajopt::fit {
namespace {

std::string num(double v) { return output::format_double(v); }

std::string list(const std::vector<double>& v, const std::string& indent) {
  std::string s = "[";
  std::size_t col = indent.size() + 1;
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::string x = num(v[i]);
    if (i + 1 < v.size()) x += ",";
    if (i > 0 && col + x.size() + 1 > 100) {
      s += "\n" + indent + " ";
      col = indent.size() + 1;
    } else if (i > 0) {
      s += " ";
      ++col;
    }
    s += x;
    col += x.size();
  }
  return s + "]";
}

std::string header_comment(const AtmosphereFit& fit, const EmitInfo& info) {
  std::string s = fmt::format("# Fitted by `trajopt fit-atmosphere` from {}", info.source);
  if (info.data && info.data->has_location)
    s += fmt::format(" (launch curve at latitude {:g}, longitude {:g}; {} neighbouring curves)", info.data->latitude_deg,
                     info.data->longitude_deg, info.data->neighbours.size());
  s += fmt::format(".\n# Model family {}, continuity at section joins: {}; criteria {}", to_string(fit.family),
                   fit.family == ModelFamily::bspline ? "C2 (cubic B-spline)" : to_string(fit.continuity),
                   !fit.criteria_checked ? "not (fully) checked" : fit.criteria_met ? "met" : "NOT met");
  if (!info.report_name.empty()) s += fmt::format(" (report: {})", info.report_name);
  s += ".\n# Generated file: refit instead of editing.\n";
  return s;
}

const char* gas_block =
    "  gas:                                     # the Petrovic-T code values (docs/model.md §4.5); not fitted\n"
    "    adiabatic_index: 1.35\n"
    "    molar_mass_kgpmol: 0.04334\n"
    "    universal_gas_constant_jpmolk: 8.3144598\n";

}  // namespace

std::string polynomial_yaml(const AtmosphereFit& fit, const EmitInfo& info) {
  if (fit.family != ModelFamily::polynomial) throw std::logic_error("polynomial_yaml: not a polynomial fit");
  std::string s = header_comment(fit, info);
  s += "# Polynomials in h = altitude above the MOLA sphere in KILOMETRES (fitted in a scaled variable\n"
       "# u = (h - centre)/half_width per section, erratum E9, and expanded to monomials in h in long\n"
       "# double; printed round-trip, never round them):\n"
       "#   T(h)      = sum_i coefficients_k[i] * h^i            [K], per section [lower, upper)\n"
       "#   ln rho(h) = sum_i log_density_coefficients[i] * h^i  [rho in kg/m^3]\n"
       "# Above the top of the last section: rho = rho(top) * exp(-(h - top)/upper_density_scale_height_m),\n"
       "# T = upper_temperature_k (the fitted T at the top, so T is continuous there).\n";
  s += "atmosphere:\n  model: mars_gram_2005_fit\n  mars_gram_2005_fit:\n    temperature_sections:\n";
  for (const auto& sec : fit.temperature) {
    s += fmt::format("      - lower_altitude_km: {}\n        upper_altitude_km: {}\n", num(sec.lower_km), num(sec.upper_km));
    s += "        coefficients_k: " + list(sec.coefficients_km, std::string(24, ' ')) + "\n";
  }
  s += "    log_density_coefficients: " + list(fit.log_density.front().coefficients_km, std::string(30, ' ')) + "\n";
  s += fmt::format("    upper_density_scale_height_m: {}\n", num(info.upper_scale_height_m));
  s += fmt::format("    upper_temperature_k: {}\n", num(fit.temperature.back().value(fit.top_km)));
  s += gas_block;
  return s;
}

TableSampling sample_for_table(const AtmosphereFit& fit, const FitData& data) {
  std::vector<double> br = fit.temperature_spline.breaks();
  const auto bl = fit.log_density_spline.breaks();
  br.insert(br.end(), bl.begin(), bl.end());
  std::sort(br.begin(), br.end());
  br.erase(std::unique(br.begin(), br.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }), br.end());
  // Target: the tabulated model's interpolation error ≤ 10 % of the fit's RMS error.
  double rmsT = 0, rmsL = 0;
  for (std::size_t i = 0; i < data.rows(); ++i) {
    rmsT += std::pow(data.temperature_k[i] - fit.temperature_at(data.altitude_km[i]), 2);
    rmsL += std::pow(data.log_density[i] - fit.log_density_at(data.altitude_km[i]), 2);
  }
  rmsT = std::sqrt(rmsT / static_cast<double>(data.rows()));
  rmsL = std::sqrt(rmsL / static_cast<double>(data.rows()));
  TableSampling best;
  for (int sub : {1, 2, 4, 8, 16, 32}) {
    TableSampling t;
    t.subdivisions = sub;
    for (std::size_t k = 0; k + 1 < br.size(); ++k)
      for (int j = 0; j < sub; ++j) t.altitude_km.push_back(br[k] + (br[k + 1] - br[k]) * j / sub);
    t.altitude_km.push_back(br.back());
    models::AtmosphereConfig cfg;
    cfg.kind = models::AtmosphereKind::tabulated;
    for (double h : t.altitude_km) {
      cfg.table.altitude_m.push_back(h * 1e3);
      cfg.table.temperature_k.push_back(fit.temperature_at(h));
      cfg.table.density_kgpm3.push_back(std::exp(fit.log_density_at(h)));
    }
    const models::Atmosphere table(cfg);
    for (double h : data.altitude_km) {
      const int sec = table.section_at(h * 1e3);
      t.max_temperature_dev_k = std::max(t.max_temperature_dev_k, std::abs(table.temperature(h * 1e3, sec) - fit.temperature_at(h)));
      t.max_log_density_dev = std::max(t.max_log_density_dev, std::abs(table.log_density(h * 1e3, sec) - fit.log_density_at(h)));
    }
    best = std::move(t);
    if (best.max_temperature_dev_k <= 0.1 * rmsT && best.max_log_density_dev <= 0.1 * rmsL) break;
  }
  return best;
}

std::string bspline_yaml(const AtmosphereFit& fit, const EmitInfo& info, const std::string& table_csv_name,
                         const std::string& coefficients_csv_name, const TableSampling& sampling) {
  std::string s = header_comment(fit, info);
  s += fmt::format(
      "# Cubic B-splines (C2) for T and ln rho: the scenario schema has no spline model, so this block uses\n"
      "# the tabulated model (monotone cubic in T and ln rho) on {} rows sampled from the splines ({} per\n"
      "# spline interval; max deviation from the splines {:.3g} K, {:.3g} in ln rho). The spline itself\n"
      "# (knots and coefficients) is in {}.\n",
      sampling.altitude_km.size(), sampling.subdivisions, sampling.max_temperature_dev_k, sampling.max_log_density_dev,
      coefficients_csv_name);
  s += "atmosphere:\n  model: table\n  table: " + table_csv_name + "   # altitude_m, temperature_k, density_kgpm3\n";
  s += gas_block;
  return s;
}

std::string bspline_table_csv(const AtmosphereFit& fit, const TableSampling& sampling) {
  output::CsvTable t({"altitude_m", "temperature_k", "density_kgpm3"});
  for (double h : sampling.altitude_km) {
    t.add(h * 1e3).add(fit.temperature_at(h)).add(std::exp(fit.log_density_at(h)));
    t.end_row();
  }
  return t.text();
}

std::string bspline_coefficients_csv(const AtmosphereFit& fit) {
  output::CsvTable t({"quantity", "index", "value"});
  auto emit = [&](const char* q, const BSpline& sp) {
    const std::string kq = std::string(q) + "_knot_km";
    t.add(std::string(q) + "_degree").add(0).add(static_cast<double>(sp.degree));
    t.end_row();
    for (std::size_t i = 0; i < sp.knots.size(); ++i) {
      t.add(kq).add(static_cast<int>(i)).add(sp.knots[i]);
      t.end_row();
    }
    for (std::size_t i = 0; i < sp.coefficients.size(); ++i) {
      t.add(q).add(static_cast<int>(i)).add(sp.coefficients[i]);
      t.end_row();
    }
  };
  emit("temperature_k", fit.temperature_spline);
  emit("log_density", fit.log_density_spline);
  return t.text();
}

std::string report_csv(const AtmosphereFit& fit) {
  output::CsvTable t({"quantity", "section", "lower_altitude_km", "upper_altitude_km", "order", "rows", "rms_error", "max_error",
                      "max_prediction_std", "max_curves_difference", "std_limit", "max_limit", "checked", "pass"});
  for (const auto& s : fit.stats) {
    t.add(s.quantity).add(s.section).add(s.lower_km).add(s.upper_km).add(s.order).add(static_cast<long long>(s.rows));
    t.add(s.rms_error).add(s.max_error).add(s.max_prediction_std).add(s.max_curves_difference).add(s.std_limit).add(s.max_limit);
    t.add(s.checked ? "true" : "false").add(s.pass ? "true" : "false");
    t.end_row();
  }
  return t.text();
}

std::string summary_text(const AtmosphereFit& fit, const EmitInfo& info) {
  std::string s;
  const FitData* d = info.data;
  s += fmt::format("fit-atmosphere: {} — {} rows", info.source, d ? d->rows() : 0);
  if (d && d->has_location)
    s += fmt::format(", launch curve latitude {:g} longitude {:g}, {} neighbouring curves", d->latitude_deg, d->longitude_deg,
                     d->neighbours.size());
  s += fmt::format("\nmodel {}, continuity {}\n", to_string(fit.family),
                   fit.family == ModelFamily::bspline ? "C2 (cubic B-spline)" : to_string(fit.continuity));
  auto g = [](double v) { return std::isfinite(v) ? fmt::format("{:.4g}", v) : std::string("-"); };
  auto block = [&](const char* q, const char* title, const char* unit) {
    std::vector<const SectionStats*> rows;
    for (const auto& st : fit.stats)
      if (st.quantity == q) rows.push_back(&st);
    if (rows.empty()) return;
    s += fmt::format("{}\n", title);
    s += fmt::format("  {:>4} {:>20} {:>5} {:>7} {:>11} {:>15} {:>15} {:>18}  pass\n", "sec", "range [km]", "order", "rows",
                     fmt::format("rms [{}]", unit), fmt::format("max std [{}]", unit), fmt::format("max diff [{}]", unit),
                     fmt::format("curves diff [{}]", unit));
    const std::size_t shown = 12;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto& st = *rows[i];
      if (rows.size() > shown && i >= shown / 2 && i + shown / 2 < rows.size()) {
        if (i == shown / 2) s += fmt::format("  ... {} more (see the report CSV)\n", rows.size() - shown);
        continue;
      }
      s += fmt::format("  {:>4} {:>9.3f} ..{:>9.3f} {:>5} {:>7} {:>11} {:>15} {:>15} {:>18}  {}\n", st.section, st.lower_km, st.upper_km,
                       st.order, st.rows, g(st.rms_error), g(st.max_prediction_std), g(st.max_error), g(st.max_curves_difference),
                       !st.checked ? "-" : st.pass ? "yes" : "NO");
    }
    if (rows.size() > 1) {
      double rms = 0, mx = 0, ms = 0;
      std::size_t n = 0, fails = 0;
      for (auto* st : rows) {
        rms += st->rms_error * st->rms_error * static_cast<double>(st->rows);
        n += st->rows;
        mx = std::max(mx, st->max_error);
        ms = std::max(ms, st->max_prediction_std);
        fails += st->checked && !st->pass;
      }
      s += fmt::format("  all: rms {}, max std {}, max diff {}; {} of {} failing\n", g(std::sqrt(rms / static_cast<double>(n))), g(ms),
                       g(mx), fails, rows.size());
    }
  };
  block("temperature_k", "Temperature (cf. seed Table 7.1)", "K");
  block("log_density", "ln density (cf. seed Table 7.3, log domain)", "-");
  const auto& ds = fit.density;
  s += "Density (cf. seed Table 7.3)\n";
  s += fmt::format("  max polynomial std (ln)                         {}\n", g(ds.max_prediction_std_ln));
  s += fmt::format("  max polynomial diff (ln)                        {}\n", g(ds.max_diff_ln));
  s += fmt::format("  max natural-log data-curves diff                {}\n", g(ds.max_curves_diff_ln));
  s += fmt::format("  max exponential diff with launch curve [kg/m3]  {}\n", g(ds.max_diff_kgpm3));
  s += fmt::format("  max data-curves diff [kg/m3]                    {}\n", g(ds.max_curves_diff_kgpm3));
  s += fmt::format("  std of exponential-fit diff [kg/m3]             {}\n", g(ds.std_diff_kgpm3));
  s += fmt::format("  max std of data-curves diff [kg/m3]             {}\n", g(ds.max_curves_std_kgpm3));
  if (fit.family == ModelFamily::polynomial && !fit.log_density.empty())
    s += fmt::format("  order                                           {}\n", fit.log_density.front().order);
  s += "Sparse least squares (final systems)\n";
  for (const auto& r : fit.final_solves)
    s += fmt::format("  {:<28} {:>6} x {:<5} nnz {:>7}  {:<7} assemble {:.2f} ms, factor+solve {:.2f} ms{}\n", r.what, r.rows, r.cols,
                     r.nnz, to_string(r.method), 1e3 * r.assemble_s, 1e3 * r.solve_s,
                     r.leverage_s > 0 ? fmt::format(", leverage {:.2f} ms", 1e3 * r.leverage_s) : std::string());
  s += fmt::format("  {} least-squares solves in all (section selection included), fit wall time {:.3f} s\n", fit.solves, fit.fit_s);
  s += fmt::format("criteria: {}\n", !fit.criteria_checked ? "not (fully) checked (no spreads)" : fit.criteria_met ? "met" : "NOT met");
  return s;
}

}  // namespace trajopt::fit
