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
//     the system python3 cannot import matplotlib), and exits 2 on bad arguments and on invalid
//     input files (the message names the file; nothing written);
//   * what its figures show, read back from `--dump` (every line drawn): the ground track breaks
//     at ±180° with the crossing latitude interpolated, the trajectory panels fit the trajectory
//     (no Mach or q for orbits), the TSI auto order is labelled "auto", and a `bench --mode run`
//     table is plotted against |ΔGLOM| per optimisation (the Markdown tables reject it);
//   * scripts/compare-heyoka finds heyoka in a venv whatever is first on PATH, or says how to
//     create one, and aligns its table.
// CPU times are never compared.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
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
  std::string err, out;
};

// Runs a command line with TRAJOPT set to the built binary; stdout and stderr captured.
ScriptRun run(const std::string& args, const std::string& tag) {
  const fs::path err = temp_dir() / (tag + ".err"), out = temp_dir() / (tag + ".out");
  const std::string cmd = "cd '" + kSrc + "' && TRAJOPT='" + std::string(TRAJOPT_EXE) + "' " + args + " > '" +
                          out.string() + "' 2> '" + err.string() + "'";
  const int st = std::system(cmd.c_str());
  ScriptRun r;
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.err = slurp(err);
  r.out = slurp(out);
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

TEST(Plot, BadArgumentsExit2) {
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
  const fs::path out = temp_dir() / "bad.png";
  EXPECT_EQ(run("scripts/plot", "plot_bad0").rc, 2);
  EXPECT_EQ(run("scripts/plot histogram x.csv --out " + out.string(), "plot_bad1").rc, 2);
  EXPECT_EQ(run("scripts/plot steps x.csv", "plot_bad2").rc, 2);  // no --out
  EXPECT_EQ(run("scripts/plot trajectory x.csv --mu abc --out " + out.string(), "plot_bad3").rc, 2);
  EXPECT_FALSE(fs::exists(out));
}

const char* const kBenchHeader =
    "integrator,order,tolerance,step_s,repeats,cpu_s_median,cpu_s_min,steps,rhs_evaluations,position_error_m,"
    "velocity_error_mps,mass_error_kg\n";

// Invalid input is exit 2 (as trajopt's), with the offending file named, and no PNG.
TEST(Plot, InvalidInputFilesExit2NamingTheFileAndWriteNothing) {
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
  const fs::path d = temp_dir() / "invalid";
  fs::create_directories(d / "no_trajectory");
  std::ofstream(d / "not_bench.csv") << "a,b\n1,2\n";
  std::ofstream(d / "empty.csv");
  std::ofstream(d / "header_only.csv") << kBenchHeader;
  std::ofstream(d / "binary.csv", std::ios::binary) << std::string("\xff\xfe\x00\x01\x80\x81", 6);
  std::ofstream(d / "bad_order.csv") << kBenchHeader << "tsi,x12,1e-8,1,1,1e-4,1e-4,10,10,1e-3,0,0\n";
  std::ofstream(d / "traj_columns.csv") << "t_s,x_m\n0,1\n";
  std::string traj_header =
      "t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,mass_kg,altitude_m,latitude_deg,longitude_deg,ground_speed_mps,mach,"
      "dynamic_pressure_pa,thrust_n,phase\n";
  std::ofstream(d / "traj_number.csv") << traj_header << "0,4e6,0,0,0,3000,0,100,6e5,0,0,3000,0,0,0,orbit\n"
                                       << "ten,4e6,1,0,0,3000,0,100,6e5,0,0,3000,0,0,0,orbit\n";
  const fs::path out = temp_dir() / "invalid.png";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"work-precision", "/nonexistent/cpu_times.csv"},
      {"work-precision", (d / "not_bench.csv").string()},
      {"work-precision", (d / "empty.csv").string()},
      {"steps", (d / "header_only.csv").string()},
      {"steps", (d / "binary.csv").string()},
      {"work-precision", (d / "bad_order.csv").string()},
      {"table", (d / "not_bench.csv").string()},
      {"equal-accuracy", "/nonexistent/cpu_times.csv"},
      {"trajectory", (d / "no_trajectory").string()},
      {"trajectory", (d / "traj_columns.csv").string()},
      {"trajectory", (d / "traj_number.csv").string()},
      {"trajectory", "/nonexistent/trajectory.csv"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& [cmd, file] = cases[i];
    const bool png = cmd != "table" && cmd != "equal-accuracy";
    const ScriptRun r = run("scripts/plot " + cmd + " " + file + (png ? " --out " + out.string() : std::string()),
                            "invalid" + std::to_string(i));
    EXPECT_EQ(r.rc, 2) << cmd << " " << file << "\n" << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << "the message must name " << file << ":\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << cmd << " " << file;
  }
  // bad_order.csv names its line too.
  EXPECT_NE(run("scripts/plot work-precision " + (d / "bad_order.csv").string() + " --out " + out.string(), "inv_line")
                .err.find("bad_order.csv:2:"),
            std::string::npos);
}

// One RFC 4180 record (quotes, doubled quotes; no embedded line breaks).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> f(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      f.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      f.emplace_back();
    } else if (c != '\r') {
      f.back() += c;
    }
  }
  return f;
}

// A row of `scripts/plot ... --dump`: one point of one drawn line.
struct DumpRow {
  std::string panel, series, x_label, y_label;
  double x = 0, y = 0;
};

std::vector<DumpRow> read_dump(const fs::path& p) {
  std::vector<DumpRow> rows;
  std::istringstream in(slurp(p));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(csv_fields(line), (std::vector<std::string>{"panel", "series", "x_label", "y_label", "x", "y"}));
  while (std::getline(in, line)) {
    const auto f = csv_fields(line);
    if (f.size() != 6) continue;
    rows.push_back({f[0], f[1], f[2], f[3], std::strtod(f[4].c_str(), nullptr), std::strtod(f[5].c_str(), nullptr)});
  }
  return rows;
}

std::vector<DumpRow> plot_dump(const std::string& args, const std::string& tag) {
  const fs::path png = temp_dir() / (tag + ".png"), dump = temp_dir() / (tag + "_dump.csv");
  const ScriptRun r = run("scripts/plot " + args + " --out " + png.string() + " --dump " + dump.string(), tag);
  EXPECT_EQ(r.rc, 0) << args << "\n" << r.err;
  EXPECT_TRUE(non_empty_png(png)) << args;
  return read_dump(dump);
}

bool has_panel(const std::vector<DumpRow>& rows, const std::string& word) {
  for (const auto& r : rows)
    if (r.panel.find(word) != std::string::npos) return true;
  return false;
}

// A track on a rotating body that crosses +180° eastwards between 175° and -178° and -180°
// westwards between -177° and 176°: three segments, each ending on the edge it crosses at the
// latitude linear in the unwrapped longitude: 11 + 5/7 and 14 + 3/7.
TEST(Plot, GroundTrackIsBrokenWhereItCrossesTheAntimeridian) {
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
  const double lon[] = {170, 175, -178, -172, -177, 176, 171}, lat[] = {10, 11, 12, 13, 14, 15, 16};
  const fs::path csv = temp_dir() / "antimeridian.csv";
  {
    std::ofstream f(csv);
    f << "t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,mass_kg,altitude_m,latitude_deg,longitude_deg,ground_speed_mps,mach,"
         "dynamic_pressure_pa,thrust_n,phase\n";
    const double r = 3396.0e3 + 400e3;
    for (int i = 0; i < 7; ++i) {  // inertial positions on a circle; the longitudes are Mars-fixed
      const double th = 0.01 * i;
      f << 10 * i << "," << r * std::cos(th) << "," << r * std::sin(th) << ",0," << -3400 * std::sin(th) << ","
        << 3400 * std::cos(th) << ",0,100,400000," << lat[i] << "," << lon[i] << ",3200,0,0,0,orbit\n";
    }
  }
  std::vector<std::vector<std::pair<double, double>>> segs;
  for (const auto& row : plot_dump("trajectory " + csv.string(), "antimeridian")) {
    if (row.panel.rfind("ground track", 0) != 0 || row.series.rfind("segment ", 0) != 0) continue;
    const auto k = static_cast<std::size_t>(std::stoi(row.series.substr(8)));
    if (segs.size() < k) segs.resize(k);
    segs[k - 1].emplace_back(row.x, row.y);
  }
  const std::vector<std::vector<std::pair<double, double>>> expected = {
      {{170, 10}, {175, 11}, {180, 11 + 5.0 / 7}},
      {{-180, 11 + 5.0 / 7}, {-178, 12}, {-172, 13}, {-177, 14}, {-180, 14 + 3.0 / 7}},
      {{180, 14 + 3.0 / 7}, {176, 15}, {171, 16}}};
  ASSERT_EQ(segs.size(), expected.size()) << "the track must be drawn as 3 segments";
  for (std::size_t s = 0; s < segs.size(); ++s) {
    ASSERT_EQ(segs[s].size(), expected[s].size()) << "segment " << s + 1;
    for (std::size_t i = 0; i < segs[s].size(); ++i) {
      EXPECT_NEAR(segs[s][i].first, expected[s][i].first, 1e-12) << "segment " << s + 1 << " point " << i;
      EXPECT_NEAR(segs[s][i].second, expected[s][i].second, 1e-12) << "segment " << s + 1 << " point " << i;
      if (i > 0) {
        EXPECT_LE(std::abs(segs[s][i].first - segs[s][i - 1].first), 180.0);
      }
    }
  }
}

// Orbits get orbital elements and no Mach or dynamic pressure; an ascent gets both; the falling
// body (no central sphere) neither, but its vertical velocity.
TEST(Plot, TrajectoryPanelsFitTheTrajectory) {
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
  for (const char* name : {"kepler", "lowthrust_tangential_earth", "mav_open_loop", "falling_body"}) {
    const fs::path dir = temp_dir() / ("panels_" + std::string(name));
    const ScriptRun p = run(std::string(TRAJOPT_EXE) + " propagate " + scenario(name) + " --quiet --out " + dir.string(),
                            std::string("panels_prop_") + name);
    ASSERT_EQ(p.rc, 0) << p.err;
    const auto rows = plot_dump("trajectory " + dir.string(), std::string("panels_") + name);
    const bool ascent = std::string(name) == "mav_open_loop", flat = std::string(name) == "falling_body";
    EXPECT_EQ(has_panel(rows, "Mach"), ascent) << name;
    EXPECT_EQ(has_panel(rows, "dynamic pressure"), ascent) << name;
    EXPECT_EQ(has_panel(rows, "inclination"), !ascent && !flat) << name;
    EXPECT_EQ(has_panel(rows, "eccentricity"), !ascent && !flat) << name;
    EXPECT_EQ(has_panel(rows, "vertical velocity"), flat) << name;
    bool lift_off = false;
    for (const auto& r : rows) lift_off = lift_off || r.x_label.find("lift-off") != std::string::npos;
    EXPECT_EQ(lift_off, ascent) << name;
  }
  // A scenario that changes Mars's μ: the body's own μ contradicts the unpowered orbit's energy,
  // so no semi-major axis or eccentricity from it (a wrong number) — unless --mu gives the right one.
  const fs::path dir = temp_dir() / "panels_kepler_mu";
  const ScriptRun p = run(std::string(TRAJOPT_EXE) + " propagate " + scenario("kepler") +
                              " --set body.mu_m3ps2=4.0e13 --quiet --out " + dir.string(),
                          "panels_prop_kepler_mu");
  ASSERT_EQ(p.rc, 0) << p.err;
  EXPECT_FALSE(has_panel(plot_dump("trajectory " + dir.string(), "panels_kepler_mu"), "semi-major axis"));
  EXPECT_TRUE(has_panel(plot_dump("trajectory " + dir.string() + " --mu 4.0e13", "panels_kepler_mu2"), "semi-major axis"));
}

// `integrator.order: auto` rows (order column "auto") are their own series, "TSI auto order".
TEST(Plot, TsiAutoOrderIsLabelledAuto) {
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
  const fs::path csv = temp_dir() / "auto.csv";
  std::ofstream(csv) << kBenchHeader << "tsi,10,1e-08,1,3,2e-4,2e-4,31,34,2e-3,0,0\n"
                     << "tsi,10,1e-10,1,3,3e-4,3e-4,45,48,2e-5,0,0\n"
                     << "tsi,auto,1e-08,1,3,2.2e-4,2.2e-4,29,33,2.5e-3,0,0\n"
                     << "tsi,auto,1e-10,1,3,3.2e-4,3.2e-4,32,36,2.1e-5,0,0\n";
  std::set<std::string> series;
  for (const auto& r : plot_dump("work-precision " + csv.string(), "auto_wp")) series.insert(r.series);
  EXPECT_EQ(series, (std::set<std::string>{"TSI order 10", "TSI auto order"}));
  const ScriptRun t = run("scripts/plot table " + csv.string() + " --tolerances 1e-8", "auto_table");
  ASSERT_EQ(t.rc, 0) << t.err;
  EXPECT_NE(t.out.find("| 1e-08 | TSI auto order |"), std::string::npos) << t.out;
  EXPECT_EQ(t.out.find("order 0"), std::string::npos) << t.out;
}

// A `trajopt bench --mode run` table: steps = propagations, rhs_evaluations = local solves, the
// errors compare optima (mass_error_kg = |ΔGLOM|). Recognised by the summary.csv beside it or,
// without one, by fewer local solves than propagations; work-precision then plots CPU per
// optimisation against |ΔGLOM|, steps the propagations; the Markdown tables reject it.
TEST(Plot, BenchRunModeTablesArePlottedAsOptimisations) {
  if (!matplotlib_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import matplotlib";
  const std::string rows =
      "rkf45,,1e-08,1,1,0.19,0.19,1874,5,2536796.1,2209.3,0.00086\n"
      "rkf45,,1e-10,1,1,0.35,0.35,1931,5,2137733.1,1861.7,0.00168\n"
      "rkf78,,1e-08,1,1,0.18,0.18,1715,5,3851349.6,3354.1,0.00181\n";
  const fs::path with_summary = temp_dir() / "run_mode", bare = temp_dir() / "run_mode_bare";
  fs::create_directories(with_summary);
  fs::create_directories(bare);
  std::ofstream(with_summary / "cpu_times.csv") << kBenchHeader << rows;
  std::ofstream(with_summary / "summary.csv") << "key,value\r\nscenario,mav_baseline\r\ncommand,bench\r\nmode,run\r\n";
  std::ofstream(bare / "cpu_times.csv") << kBenchHeader << rows;
  for (const fs::path& dir : {with_summary, bare}) {
    const std::string csv = (dir / "cpu_times.csv").string();
    const auto wp = plot_dump("work-precision " + csv, "run_wp_" + dir.filename().string());
    ASSERT_EQ(wp.size(), 3u) << csv;
    std::multiset<std::pair<double, double>> pts;
    for (const auto& r : wp) {
      EXPECT_NE(r.x_label.find("GLOM"), std::string::npos) << r.x_label;
      EXPECT_NE(r.y_label.find("per optimisation"), std::string::npos) << r.y_label;
      EXPECT_NE(r.y_label.find("[s]"), std::string::npos) << r.y_label;
      pts.insert({r.x, r.y});
    }
    EXPECT_EQ(pts, (std::multiset<std::pair<double, double>>{{0.00086, 0.19}, {0.00168, 0.35}, {0.00181, 0.18}}));
    const auto st = plot_dump("steps " + csv, "run_steps_" + dir.filename().string());
    ASSERT_FALSE(st.empty());
    EXPECT_EQ(st.front().y_label, "propagations per optimisation");
    for (const char* md : {"table", "equal-accuracy"}) {
      const ScriptRun r = run(std::string("scripts/plot ") + md + " " + csv, std::string("run_") + md);
      EXPECT_EQ(r.rc, 2) << md;
      EXPECT_NE(r.err.find("--mode run"), std::string::npos) << r.err;
    }
  }
  // A propagate-mode table (summary says so) keeps the position-error axis, CPU in ms.
  const fs::path prop = temp_dir() / "propagate_mode";
  fs::create_directories(prop);
  std::ofstream(prop / "cpu_times.csv") << kBenchHeader << "rkf45,,1e-08,1,3,6e-05,6e-05,45,353,0.0173,6e-05,5e-14\n";
  std::ofstream(prop / "summary.csv") << "key,value\r\ncommand,bench\r\nmode,propagate\r\n";
  const auto wp = plot_dump("work-precision " + (prop / "cpu_times.csv").string(), "prop_wp");
  ASSERT_EQ(wp.size(), 1u);
  EXPECT_EQ(wp[0].x_label, "final position error vs reference [m]");
  EXPECT_NEAR(wp[0].x, 0.0173, 1e-15);
  EXPECT_NEAR(wp[0].y, 0.06, 1e-12);  // ms
}

bool system_python_has_heyoka() { return std::system("/usr/bin/python3 -c 'import heyoka' > /dev/null 2>&1") == 0; }

// The venv is found from $VIRTUAL_ENV, $HEYOKA_PYTHON or ~/.venvs/heyoka, whatever PATH holds (a
// fake venv whose python imports a stub heyoka module); without one the message says how to make
// it, exit 1. Bad arguments exit 2 before any of that.
TEST(CompareHeyoka, FindsTheVenvWhateverIsOnPathOrSaysHowToCreateIt) {
  if (system_python_has_heyoka()) GTEST_SKIP() << "/usr/bin/python3 imports heyoka itself";
  const fs::path d = temp_dir() / "heyoka";
  fs::create_directories(d / "venv" / "bin");
  fs::create_directories(d / "stub");
  fs::create_directories(d / "home" / ".venvs" / "heyoka" / "bin");
  std::ofstream(d / "stub" / "heyoka.py") << "__version__ = '0-stub'\n";
  const std::string wrapper = "#!/bin/sh\nPYTHONPATH='" + (d / "stub").string() + "' exec /usr/bin/python3 \"$@\"\n";
  for (const fs::path& py : {d / "venv" / "bin" / "python", d / "home" / ".venvs" / "heyoka" / "bin" / "python"}) {
    std::ofstream(py) << wrapper;
    fs::permissions(py, fs::perms::owner_all);
  }
  const std::string env = "env -u VIRTUAL_ENV -u HEYOKA_PYTHON PATH=/usr/bin:/bin ";
  const std::string empty_home = "HOME='" + (d / "nohome").string() + "' ";
  ScriptRun r = run(env + empty_home + "VIRTUAL_ENV='" + (d / "venv").string() + "' scripts/compare-heyoka --which-python",
                    "heyoka_venv");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("(heyoka 0-stub)"), std::string::npos) << r.out << r.err;
  r = run(env + empty_home + "HEYOKA_PYTHON='" + (d / "venv" / "bin" / "python").string() +
              "' scripts/compare-heyoka --which-python",
          "heyoka_explicit");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("(heyoka 0-stub)"), std::string::npos) << r.out << r.err;
  r = run(env + "HOME='" + (d / "home").string() + "' scripts/compare-heyoka --which-python", "heyoka_home");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("(heyoka 0-stub)"), std::string::npos) << r.out << r.err;

  r = run(env + empty_home + "scripts/compare-heyoka --which-python", "heyoka_none");
  EXPECT_EQ(r.rc, 1);
  for (const char* how : {"python3 -m venv ", "/bin/pip install heyoka==", "HEYOKA_PYTHON"})
    EXPECT_NE(r.err.find(how), std::string::npos) << how << "\n" << r.err;
  EXPECT_EQ(run(env + empty_home + "scripts/compare-heyoka --repeat 0", "heyoka_bad").rc, 2);
}

// Every column as wide as its widest cell: the name column left-aligned, numbers right-aligned.
TEST(CompareHeyoka, TableColumnsAlign) {
  const std::string py =
      "import importlib.machinery as m, importlib.util as u; "
      "l = m.SourceFileLoader('ch', 'scripts/compare-heyoka'); mod = u.module_from_spec(u.spec_from_loader('ch', l)); "
      "l.exec_module(mod); "
      "print(mod.format_table(['method', 'tolerance', 'CPU ms', 'steps', 'error m'], "
      "[('trajopt DOPRI8(7)', '1e-09', '0.050', '137', '4.970e+02'), "
      "('trajopt TSI compiled order 15', '3e-09', '0.046', '79', '6.500e+02')]))";
  const ScriptRun r = run("/usr/bin/python3 -B -c \"" + py + "\"", "heyoka_table");
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string pad = "  ";
  const std::string expected = "method" + std::string(23, ' ') + pad + "tolerance" + pad + "CPU ms" + pad + "steps" +
                               pad + "  error m\n" + "trajopt DOPRI8(7)" + std::string(12, ' ') + pad + "    1e-09" + pad +
                               " 0.050" + pad + "  137" + pad + "4.970e+02\n" + "trajopt TSI compiled order 15" + pad +
                               "    3e-09" + pad + " 0.046" + pad + "   79" + pad + "6.500e+02\n";
  EXPECT_EQ(r.out, expected);
}

// The V2 tapes that compare-heyoka gives heyoka (bench_tsi_export), evaluated by the script's
// own reading of the operations in Python's double arithmetic: the model's double right-hand side
// (AscentSystem::rhs<double>, printed with each tape) to the last bit, for every mode flown.
TEST(CompareHeyoka, ExportedV2TapesAreTheModelsRightHandSide) {
  const fs::path exporter = fs::path(TRAJOPT_EXE).parent_path().parent_path() / "tests" / "bench_tsi_export";
  if (!fs::exists(exporter)) GTEST_SKIP() << "no " << exporter << " (benchmarks not built)";
  const fs::path json = temp_dir() / "v2_tapes.json";
  ASSERT_EQ(std::system(("'" + exporter.string() + "' > '" + json.string() + "'").c_str()), 0);
  const std::string py =
      "import json, importlib.machinery as m, importlib.util as u; "
      "l = m.SourceFileLoader('ch', 'scripts/compare-heyoka'); mod = u.module_from_spec(u.spec_from_loader('ch', l)); "
      "l.exec_module(mod); d = json.load(open('" + json.string() + "')); "
      "print(len(d['tapes']), len(d['segments']), sum(mod.tape_values(t, t['check']['t'], t['check']['x'])[:d['n']] == t['check']['f'] "
      "for t in d['tapes']))";
  const ScriptRun r = run("/usr/bin/python3 -B -c \"" + py + "\"", "heyoka_tapes");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto f = split(r.out.substr(0, r.out.find('\n')), ' ');
  ASSERT_EQ(f.size(), 3u) << r.out;
  EXPECT_GE(std::stoi(f[0]), 10) << "modes";       // V2 flies 13 tape structures
  EXPECT_GE(std::stoi(f[1]), std::stoi(f[0]));     // segments between the kinks
  EXPECT_EQ(f[2], f[0]) << "tapes whose Python evaluation is not the model's RHS bit for bit";
}

}  // namespace
}  // namespace trajopt
