// `trajopt fit-atmosphere` end to end: bad tables are rejected (exit 2, FILE:LINE message,
// nothing written); a fitted block is a valid scenario include; V2 propagated with the fitted
// model agrees with the seed model within the bound the fit error implies.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include <fmt/format.h>

#include "fit/emit.hpp"
#include "fit/fit.hpp"
#include "mission/systems.hpp"
#include "fit/fit_test_util.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/propagation_run.hpp"
#include "ode/ascent.hpp"
#include "scenario/load.hpp"

namespace trajopt::fit {
namespace {

namespace fs = std::filesystem;
using namespace trajopt::fit::testing;

class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / fmt::format("trajopt_fit_{}_{}", ::getpid(), counter()++)) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& s) const { return path_ / s; }

 private:
  static int& counter() {
    static int c = 0;
    return c;
  }
  fs::path path_;
};

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}
std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct CliRun {
  int code;
  std::string out, err;
};
CliRun run(const std::string& args, const TempDir& dir) {
  const auto o = dir / "stdout.txt", e = dir / "stderr.txt";
  const std::string cmd = fmt::format("cd '{}' && '{}' {} > '{}' 2> '{}'", dir.path().string(), TRAJOPT_EXE, args, o.string(), e.string());
  const int status = std::system(cmd.c_str());
  CliRun r{WEXITSTATUS(status), read(o), read(e)};
  fs::remove(o);
  fs::remove(e);
  return r;
}

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> v;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) {
    if (!l.empty() && l.back() == '\r') l.pop_back();  // RFC 4180 CRLF
    v.push_back(l);
  }
  return v;
}
std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& l : v) s += l + "\n";
  return s;
}

// A small single-curve table (header on line 1, row i on line i + 2).
std::vector<std::string> small_table() {
  TableSpec spec;
  spec.neighbours = false;
  spec.rows = 400;
  return lines_of(to_csv(make_table(spec)));
}

void expect_rejected(const std::string& name, const std::vector<std::string>& table, const std::string& where,
                     const std::string& what) {
  TempDir dir;
  write(dir / "t.csv", join(table));
  const CliRun r = run("fit-atmosphere t.csv --out fitted.yaml --criteria temperature_spread_k=1,log_density_spread=0.1,"
                    "density_spread_kgpm3=1e-3,density_std_spread_kgpm3=1e-4",
                    dir);
  EXPECT_EQ(r.code, 2) << name << ": " << r.err;
  EXPECT_NE(r.err.find(where), std::string::npos) << name << ": " << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << name << ": " << r.err;
  EXPECT_TRUE(r.out.empty()) << name;
  EXPECT_FALSE(fs::exists(dir / "fitted.yaml")) << name;
  EXPECT_FALSE(fs::exists(dir / "fitted_report.csv")) << name;
}

TEST(FitAtmosphereCli, BadTablesAreRejectedWithFileAndLine) {
  const auto good = small_table();
  auto t = good;
  t.erase(t.begin() + 101, t.begin() + 151);  // rows 100..149 missing: 0.51 km step after line 101
  expect_rejected("gap", t, "t.csv:102:", "gap in altitude");
  t = good;
  t[50] = "0.88,nan,0.015";
  expect_rejected("nan", t, "t.csv:51:", "not a finite number");
  t = good;
  std::swap(t[200], t[201]);
  expect_rejected("non-monotonic", t, "t.csv:202:", "does not increase");
  t = good;
  for (auto& l : t) l = l.substr(0, l.rfind(','));  // drop density_kgpm3
  expect_rejected("missing column", t, "t.csv:1:", "missing column 'density_kgpm3'");
  t = good;
  t[10] = "0.48,,0.015";
  expect_rejected("empty cell", t, "t.csv:11:", "empty value in column 'temperature_k'");
  t = good;
  t[300] = "2.38,190,-1e-3";
  expect_rejected("negative density", t, "t.csv:301:", "density_kgpm3 must be > 0");
  t = good;
  t[0] = "0.0,1.0,2.0";
  expect_rejected("no header", t, "t.csv:1:", "header row is required");
  expect_rejected("missing file", {}, "t.csv", "");
  {
    TempDir dir;
    const CliRun r = run("fit-atmosphere nowhere.csv --out fitted.yaml", dir);
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("nowhere.csv: cannot open"), std::string::npos) << r.err;
  }
}

TEST(FitAtmosphereCli, WritesIncludableBlockAndReport) {
  TempDir dir;
  const FitData d = make_table(TableSpec{});
  write(dir / "seed9.csv", to_csv(d));
  const CliRun r = run("fit-atmosphere seed9.csv --out fitted.yaml --continuity none", dir);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  std::printf("%s", r.out.c_str());
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(r.out.find("criteria: met"), std::string::npos);
  const auto report = lines_of(read(dir / "fitted_report.csv"));
  ASSERT_GE(report.size(), 4u);
  EXPECT_EQ(report[0], "quantity,section,lower_altitude_km,upper_altitude_km,order,rows,rms_error,max_error,max_prediction_std,"
                       "max_curves_difference,std_limit,max_limit,checked,pass");
  // The block loads as the atmosphere of V2 and evaluates to the in-process fit.
  write(dir / "v2.yaml", fmt::format("include:\n  - {}/scenarios/verification/mav_two_stage_gravity_turn.yaml\n  - fitted.yaml\n",
                                     TRAJOPT_SOURCE_DIR));
  const auto sc = scenario::load_scenario((dir / "v2.yaml").string());
  const auto cfg = mission::ascent_config_explicit(sc);
  const models::Atmosphere atm(cfg.atmosphere);
  FitOptions o;
  o.continuity = Continuity::none;
  const auto f = fit_atmosphere(d, o);
  for (double h = -0.6; h < 320; h += 0.37) {
    const int sec = atm.section_at(h * 1e3);
    EXPECT_NEAR(atm.temperature(h * 1e3, sec), f.temperature_at(h), 1e-9 * f.temperature_at(h)) << h;
    EXPECT_NEAR(atm.log_density(h * 1e3, sec), f.log_density_at(h), 1e-9) << h;
  }
  // B-spline family: dense table + coefficients side file, loadable as `model: table`.
  const CliRun b = run("fit-atmosphere seed9.csv --out spline.yaml --model bspline --knot-spacing 5 -q", dir);
  EXPECT_TRUE(b.code == 0 || b.code == 1) << b.err;  // the seed's T jumps (0.09-3.1 K) defeat a C2 spline locally
  EXPECT_TRUE(fs::exists(dir / "spline_table.csv"));
  EXPECT_TRUE(fs::exists(dir / "spline_bspline.csv"));
  write(dir / "v2s.yaml", fmt::format("include:\n  - {}/scenarios/verification/mav_two_stage_gravity_turn.yaml\n  - spline.yaml\n",
                                      TRAJOPT_SOURCE_DIR));
  const auto ss = scenario::load_scenario((dir / "v2s.yaml").string());
  EXPECT_EQ(ss.atmosphere.model, scenario::AtmosphereModel::table);
  EXPECT_GT(ss.atmosphere.table.size(), 100u);
}

// ------------------------------------------------------------------ V2 propagation ----

Eigen::Matrix<double, 7, 1> propagate_v2(const fs::path& scenario_file) {
  const auto s = scenario::load_scenario(scenario_file.string());
  const ode::AscentSystem sys(mission::ascent_config_explicit(s));
  const Eigen::Matrix<double, 7, 1> x0 = mission::to_state<7>(sys.initial_state());
  const auto rep = mission::run_propagation(sys, s.integrator, 0.0, x0, sys.config().end.end_time_s, 0.0, false);
  EXPECT_TRUE(rep.success()) << rep.message;
  Eigen::Matrix<double, 7, 1> x;
  for (int i = 0; i < 7; ++i) x[i] = rep.final_x[static_cast<std::size_t>(i)];
  return x;
}

// The seed model with every temperature section shifted by dT [K] and ln ρ by dL.
std::string perturbed_seed_yaml(double dT, double dL) {
  const auto& c = seed();
  std::string s = "atmosphere:\n  mars_gram_2005_fit:\n    temperature_sections:\n";
  const std::vector<double> lo{-0.6, 5.04, 35.53, 75.07, 170.05}, hi{5.04, 35.53, 75.07, 170.05, 320.0};
  for (std::size_t k = 0; k < 5; ++k) {
    auto coef = c.temperature_coefficients[k];
    coef[0] += dT;
    std::string list;
    for (double v : coef) list += fmt::format("{}{:.17g}", list.empty() ? "" : ", ", v);
    s += fmt::format("      - {{lower_altitude_km: {}, upper_altitude_km: {}, coefficients_k: [{}]}}\n", lo[k], hi[k], list);
  }
  auto ld = c.log_density_coefficients;
  ld[0] += dL;
  std::string list;
  for (double v : ld) list += fmt::format("{}{:.17g}", list.empty() ? "" : ", ", v);
  s += fmt::format("    log_density_coefficients: [{}]\n    upper_temperature_k: {:.17g}\n", list, 136.5 + dT);
  return s;
}

TEST(FitAtmospherePropagation, V2WithFittedModelAgreesWithinTheFitErrorBound) {
  TempDir dir;
  const FitData d = make_table(TableSpec{});
  FitOptions o;
  o.continuity = Continuity::none;
  const auto f = fit_atmosphere(d, o);
  ASSERT_TRUE(f.criteria_met);
  EmitInfo info;
  info.source = "synthetic.csv";
  info.data = &d;
  write(dir / "fitted.yaml", polynomial_yaml(f, info));
  // The fit's error against the KNOWN model (the seed fit the table was sampled from).
  double max_dt = 0, max_dl = 0, ss_t = 0, ss_l = 0;
  for (std::size_t i = 0; i < d.rows(); ++i) {
    const double h = d.altitude_km[i];
    const double et = f.temperature_at(h) - seed_temperature(h), el = f.log_density_at(h) - seed_log_density(h);
    max_dt = std::max(max_dt, std::abs(et));
    max_dl = std::max(max_dl, std::abs(el));
    ss_t += et * et;
    ss_l += el * el;
  }
  const double rms_t = std::sqrt(ss_t / static_cast<double>(d.rows())), rms_l = std::sqrt(ss_l / static_cast<double>(d.rows()));
  const std::string v2 = fmt::format("{}/scenarios/verification/mav_two_stage_gravity_turn.yaml", TRAJOPT_SOURCE_DIR);
  write(dir / "v2_fit.yaml", fmt::format("include:\n  - {}\n  - fitted.yaml\n", v2));
  write(dir / "pert_max.yaml", perturbed_seed_yaml(max_dt, max_dl));
  write(dir / "v2_pert_max.yaml", fmt::format("include:\n  - {}\n  - pert_max.yaml\n", v2));
  write(dir / "pert_rms.yaml", perturbed_seed_yaml(rms_t, rms_l));
  write(dir / "v2_pert_rms.yaml", fmt::format("include:\n  - {}\n  - pert_rms.yaml\n", v2));
  const auto x_seed = propagate_v2(v2);
  const auto x_fit = propagate_v2(dir / "v2_fit.yaml");
  const auto x_max = propagate_v2(dir / "v2_pert_max.yaml");
  const auto x_rms = propagate_v2(dir / "v2_pert_rms.yaml");
  auto dpos = [](const auto& a, const auto& b) { return (a.template head<3>() - b.template head<3>()).norm(); };
  auto dvel = [](const auto& a, const auto& b) { return (a.template segment<3>(3) - b.template segment<3>(3)).norm(); };
  // Linear response δx = ∫K(h) e(h) dh ≤ ∫|K| max|e|; a uniform shift by max|e| gives ∫K max|e|,
  // equal to the bound where K keeps its sign (more density or temperature → more drag loss all
  // the way up). Factor 2 covers sign changes of K and the nonlinearity; the floor is the
  // integration noise of RKF7(8) at 1e-12 (digits of the 1e-12 verification runs: < 1 mm).
  const double pos_bound = 2 * dpos(x_max, x_seed) + 1e-3, vel_bound = 2 * dvel(x_max, x_seed) + 1e-6;
  std::printf("  fit error vs seed model: T rms %.3g K max %.3g K; ln rho rms %.3g max %.3g\n", rms_t, max_dt, rms_l, max_dl);
  std::printf("  V2 final state, fitted vs seed: %.4g m, %.4g m/s; seed perturbed by the RMS error: %.4g m, %.4g m/s; "
              "by the max error: %.4g m, %.4g m/s -> bound %.4g m, %.4g m/s\n",
              dpos(x_fit, x_seed), dvel(x_fit, x_seed), dpos(x_rms, x_seed), dvel(x_rms, x_seed), dpos(x_max, x_seed),
              dvel(x_max, x_seed), pos_bound, vel_bound);
  EXPECT_GT(dpos(x_max, x_seed), 0.0);  // the perturbation is felt (drag acts on V2)
  EXPECT_LT(dpos(x_fit, x_seed), pos_bound);
  EXPECT_LT(dvel(x_fit, x_seed), vel_bound);
  EXPECT_NEAR(x_fit[6], x_seed[6], 1e-9);  // mass does not depend on the atmosphere
}

}  // namespace
}  // namespace trajopt::fit
