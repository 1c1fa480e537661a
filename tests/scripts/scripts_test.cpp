// scripts/sweep-steps, scripts/sweep-orders, scripts/sweep-tolerances and scripts/plot run on
// tiny cases with the real binary (TRAJOPT=TRAJOPT_EXE):
//   * each sweep writes ONE merged CSV: the header once (`scenario` + the cpu_times.csv
//     columns), one row per setting per scenario in list order, the scenario name in column 1,
//     the swept value in its column, finite CPU times and errors;
//   * two scenarios in one sweep merge into one table (header not repeated);
//   * bad arguments (missing --out, unknown option, bad --repeat, bad list, rk4 in
//     sweep-tolerances, missing scenario file, a list trajopt rejects) exit 2 with a usage
//     message on stderr and leave no output file;
//   * scripts/plot turns those CSVs and a propagate run into non-empty PNG files (skipped only if
//     the system python3 cannot import matplotlib), and exits 2 on bad arguments.
// CPU times are never compared.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>
#include "support/slurp.hpp"

namespace fs = std::filesystem;

namespace trajopt {
namespace {

const std::string kSrc = TRAJOPT_SOURCE_DIR;
const std::string kHeader =
    "scenario,integrator,order,tolerance,step_s,repeats,cpu_s_median,cpu_s_min,steps,rhs_evaluations,"
    "position_error_m,velocity_error_mps,mass_error_kg";

std::string scenario(const std::string& name) { return kSrc + "/scenarios/verification/" + name + ".yaml"; }

using trajopt::testing::slurp;

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep)) out.push_back(item);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

fs::path temp_dir() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("trajopt_scripts_test_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return d;
}

struct ScriptRun {
  int rc = -1;
  std::string err;
};

// Runs a command line with TRAJOPT set to the built binary; stdout discarded, stderr captured.
ScriptRun run(const std::string& args, const std::string& tag) {
  const fs::path err = temp_dir() / (tag + ".err");
  const std::string cmd = "cd '" + kSrc + "' && TRAJOPT='" + std::string(TRAJOPT_EXE) + "' " + args + " > /dev/null 2> '" +
                          err.string() + "'";
  const int st = std::system(cmd.c_str());
  ScriptRun r;
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.err = slurp(err);
  return r;
}

struct Table {
  std::string header;
  std::vector<std::vector<std::string>> rows;
  int header_count = 0;
};

Table read_table(const fs::path& p) {
  Table t;
  std::istringstream in(slurp(p));
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();  // CsvTable writes CRLF (RFC 4180)
    if (line.empty()) continue;
    if (line.rfind("scenario,", 0) == 0) ++t.header_count;
    if (first) {
      t.header = line;
      first = false;
    } else {
      t.rows.push_back(split(line, ','));
    }
  }
  return t;
}

int col(const std::string& name) {
  const auto names = split(kHeader, ',');
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  ADD_FAILURE() << "no column " << name;
  return 0;
}

double num(const std::vector<std::string>& row, const std::string& name) {
  return std::strtod(row.at(static_cast<std::size_t>(col(name))).c_str(), nullptr);
}

// Every row: all 13 fields, finite non-negative CPU times with min ≤ median, finite errors.
void expect_well_formed(const Table& t, std::size_t rows) {
  EXPECT_EQ(t.header, kHeader);
  EXPECT_EQ(t.header_count, 1) << "header must appear once";
  ASSERT_EQ(t.rows.size(), rows);
  for (const auto& r : t.rows) {
    ASSERT_EQ(r.size(), split(kHeader, ',').size());
    EXPECT_EQ(num(r, "repeats"), 1.0);
    EXPECT_TRUE(std::isfinite(num(r, "cpu_s_median")) && num(r, "cpu_s_min") >= 0.0);
    EXPECT_LE(num(r, "cpu_s_min"), num(r, "cpu_s_median"));
    EXPECT_GT(num(r, "steps"), 0.0);
    EXPECT_TRUE(std::isfinite(num(r, "position_error_m")));
  }
}

// Produced once, shared by the sweep and plot tests (each sweep costs one reference solution).
struct Sweeps {
  fs::path steps, orders, tolerances;
  ScriptRun steps_run, orders_run, tolerances_run;
};

const Sweeps& sweeps() {
  static const Sweeps s = [] {
    Sweeps w;
    const std::string kepler = scenario("kepler");
    w.steps = temp_dir() / "steps.csv";
    w.steps_run = run("scripts/sweep-steps " + kepler + " " + scenario("falling_body") +
                          " --steps 20,10 --repeat 1 --quiet --out " + w.steps.string(),
                      "steps");
    w.orders = temp_dir() / "orders.csv";
    w.orders_run = run("scripts/sweep-orders " + kepler + " --orders 8,12 --tolerance 1e-8 --repeat 1 --quiet --out " +
                           w.orders.string(),
                       "orders");
    w.tolerances = temp_dir() / "tolerances.csv";
    w.tolerances_run = run("scripts/sweep-tolerances " + kepler +
                               " --integrators rkf45,tsi --orders 10 --tolerances 1e-6,1e-9 --repeat 1 --quiet"
                               " --bench-dir " + (temp_dir() / "bench").string() + " --out " + w.tolerances.string(),
                           "tolerances");
    return w;
  }();
  return s;
}

TEST(SweepSteps, TwoScenariosMergeIntoOneTable) {
  const auto& s = sweeps();
  ASSERT_EQ(s.steps_run.rc, 0) << s.steps_run.err;
  const Table t = read_table(s.steps);
  expect_well_formed(t, 4);
  const char* names[] = {"kepler", "kepler", "falling_body", "falling_body"};
  const double steps[] = {20, 10, 20, 10};
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    EXPECT_EQ(t.rows[i][0], names[i]);
    EXPECT_EQ(t.rows[i][1], "rk4");
    EXPECT_EQ(num(t.rows[i], "step_s"), steps[i]);
  }
  // Halving the step of RK4 on Kepler lowers the error (the sweep measures the method).
  EXPECT_LT(num(t.rows[1], "position_error_m"), num(t.rows[0], "position_error_m"));
}

TEST(SweepOrders, OneRowPerOrderAtTheFixedTolerance) {
  const auto& s = sweeps();
  ASSERT_EQ(s.orders_run.rc, 0) << s.orders_run.err;
  const Table t = read_table(s.orders);
  expect_well_formed(t, 2);
  const int orders[] = {8, 12};
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    EXPECT_EQ(t.rows[i][0], "kepler");
    EXPECT_EQ(t.rows[i][1], "tsi");
    EXPECT_EQ(num(t.rows[i], "order"), orders[i]);
    EXPECT_EQ(num(t.rows[i], "tolerance"), 1e-8);
  }
}

TEST(SweepTolerances, MethodsTimesTolerancesAndBenchOutputKept) {
  const auto& s = sweeps();
  ASSERT_EQ(s.tolerances_run.rc, 0) << s.tolerances_run.err;
  const Table t = read_table(s.tolerances);
  expect_well_formed(t, 4);  // rkf45 × 2 tolerances + tsi order 10 × 2 tolerances
  int rkf45 = 0, tsi = 0;
  for (const auto& r : t.rows) {
    rkf45 += r[1] == "rkf45";
    tsi += r[1] == "tsi" && num(r, "order") == 10;
  }
  EXPECT_EQ(rkf45, 2);
  EXPECT_EQ(tsi, 2);
  // --bench-dir keeps the bench's own files (the reference is named in summary.csv).
  EXPECT_TRUE(fs::exists(temp_dir() / "bench" / "1-kepler" / "summary.csv"));
  EXPECT_TRUE(fs::exists(temp_dir() / "bench" / "1-kepler" / "cpu_times.csv"));
}

TEST(Sweeps, BadArgumentsExit2WithUsageAndWriteNothing) {
  const std::string kepler = scenario("kepler");
  const fs::path out = temp_dir() / "bad.csv";
  const std::vector<std::string> bad = {
      "scripts/sweep-steps " + kepler,                                           // no --out
      "scripts/sweep-steps --out " + out.string(),                               // no scenario
      "scripts/sweep-steps " + kepler + " --bogus 1 --out " + out.string(),      // unknown option
      "scripts/sweep-steps " + kepler + " --repeat 0 --out " + out.string(),     // bad repeat
      "scripts/sweep-steps " + kepler + " --steps 1,,2 --out " + out.string(),   // bad list
      "scripts/sweep-steps " + kepler + " --steps --out " + out.string(),        // missing value
      "scripts/sweep-orders " + kepler + " --tolerance 1e-8,1e-9 --out " + out.string(),
      "scripts/sweep-tolerances " + kepler + " --integrators rk4 --out " + out.string(),
      "scripts/sweep-tolerances " + kepler + " --set integrator.method --out " + out.string(),
      "scripts/sweep-tolerances /nonexistent.yaml --out " + out.string(),
      "scripts/sweep-steps " + kepler + " --out /nonexistent_dir/x.csv",
      // Rejected by trajopt bench itself (exit 2 passed on, nothing merged):
      "scripts/sweep-tolerances " + kepler + " --tolerances -1 --repeat 1 --quiet --out " + out.string(),
      "scripts/sweep-orders " + kepler + " --orders 0 --repeat 1 --quiet --out " + out.string(),
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const ScriptRun r = run(bad[i], "bad" + std::to_string(i));
    EXPECT_EQ(r.rc, 2) << bad[i] << "\n" << r.err;
    EXPECT_FALSE(r.err.empty()) << bad[i];
    if (i < 11) {
      EXPECT_NE(r.err.find("usage:"), std::string::npos) << bad[i] << "\n" << r.err;
    }
    EXPECT_FALSE(fs::exists(out)) << bad[i];
  }
}

bool matplotlib_available() {
  return std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") == 0;
}

bool non_empty_png(const fs::path& p) {
  if (!fs::exists(p) || fs::file_size(p) < 1000) return false;
  const std::string s = slurp(p);
  return s.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

TEST(Plot, PngsFromTheSweepsAndATrajectory) {
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib (scripts/setup installs it)";
  const auto& s = sweeps();
  ASSERT_EQ(s.tolerances_run.rc, 0);
  const fs::path wp = temp_dir() / "wp.png", st = temp_dir() / "steps.png", tr = temp_dir() / "traj.png";
  ScriptRun r = run("scripts/plot work-precision " + s.tolerances.string() + " " + s.steps.string() + " " +
                  s.orders.string() + " --out " + wp.string(),
              "plot_wp");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(non_empty_png(wp));
  r = run("scripts/plot steps " + s.tolerances.string() + " --out " + st.string(), "plot_steps");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(non_empty_png(st));
  const fs::path prop = temp_dir() / "prop";
  r = run(std::string(TRAJOPT_EXE) + " propagate " + scenario("mav_open_loop") + " --quiet --out " + prop.string(),
          "propagate");
  ASSERT_EQ(r.rc, 0) << r.err;
  r = run("scripts/plot trajectory " + prop.string() + " --out " + tr.string(), "plot_traj");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(non_empty_png(tr));
}

TEST(Plot, TableListsEveryAdaptiveMethodPerTolerance) {
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
  const auto& s = sweeps();
  ASSERT_EQ(s.tolerances_run.rc, 0);
  const fs::path md = temp_dir() / "table.md";
  const int st = std::system(("cd '" + kSrc + "' && scripts/plot table " + s.tolerances.string() +
                              " --tolerances 1e-6,1e-9 > " + md.string()).c_str());
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
  const std::string text = slurp(md);
  for (const char* row : {"| kepler | 1e-06 | RKF4(5) |", "| kepler | 1e-06 | TSI order 10 |",
                          "| kepler | 1e-09 | RKF4(5) |", "| kepler | 1e-09 | TSI order 10 |"})
    EXPECT_NE(text.find(row), std::string::npos) << row << "\n" << text;
}

TEST(Plot, EqualAccuracyPicksTheCheapestAsAccurateTsiSetting) {  // no matplotlib needed
  // Hand-made table: RKF4(5) at 1e-10 has error 1e-4 m in 0.1 ms. TSI order 10 is cheaper but
  // not accurate enough (2e-4 m); order 20 at 1e-8 (5e-5 m, 0.08 ms) is the cheapest as
  // accurate one: speed-up 0.1/0.08 = 1.25. Nothing TSI reaches RKF7(8)'s 1e-9 m.
  const fs::path csv = temp_dir() / "eq.csv";
  std::ofstream(csv) << "integrator,order,tolerance,step_s,repeats,cpu_s_median,cpu_s_min,steps,rhs_evaluations,"
                        "position_error_m,velocity_error_mps,mass_error_kg\n"
                        "rkf45,,1e-10,1,3,1e-4,1e-4,90,600,1e-4,0,0\n"
                        "rkf78,,1e-10,1,3,2e-4,2e-4,20,400,1e-9,0,0\n"
                        "tsi,10,1e-8,1,3,5e-5,5e-5,30,30,2e-4,0,0\n"
                        "tsi,20,1e-8,1,3,8e-5,8e-5,20,20,5e-5,0,0\n"
                        "tsi,20,1e-10,1,3,9e-5,9e-5,22,22,1e-6,0,0\n";
  const fs::path md = temp_dir() / "eq.md";
  const int st = std::system(("cd '" + kSrc + "' && scripts/plot equal-accuracy " + csv.string() +
                              " --tolerances 1e-10 > " + md.string()).c_str());
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
  const std::string text = slurp(md);
  EXPECT_NE(text.find("| RKF4(5) | 1e-10 | 0.100 | 1.0e-04 | order 20, 1e-08 | 0.080 | 5.0e-05 | 1.25 |"), std::string::npos)
      << text;
  EXPECT_NE(text.find("| RKF7(8) | 1e-10 | 0.200 | 1.0e-09 | none |"), std::string::npos) << text;
}

TEST(Plot, BadArgumentsExit2AndUnplottableInputExit1) {
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
  const fs::path out = temp_dir() / "bad.png";
  EXPECT_EQ(run("scripts/plot", "plot_bad0").rc, 2);
  EXPECT_EQ(run("scripts/plot histogram x.csv --out " + out.string(), "plot_bad1").rc, 2);
  EXPECT_EQ(run("scripts/plot steps x.csv", "plot_bad2").rc, 2);  // no --out
  // A file that is not a cpu_times table: exit 1, nothing written.
  const fs::path notbench = temp_dir() / "not_bench.csv";
  std::ofstream(notbench) << "a,b\n1,2\n";
  EXPECT_EQ(run("scripts/plot work-precision " + notbench.string() + " --out " + out.string(), "plot_bad3").rc, 1);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace trajopt
