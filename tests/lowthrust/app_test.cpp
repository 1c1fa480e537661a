// `trajopt propagate` on the lowthrust scenarios: the output files, and the pure
// retrograde USM7 singularity reported as invalid input (exit 2, a message, nothing written).
// The runs use DOPRI8(7): these tests are about the kind's files and errors, not the integrator.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "output/csv.hpp"
#include "output/result_tables.hpp"
#include "support/slurp.hpp"

namespace {

namespace fs = std::filesystem;
const std::string src = TRAJOPT_SOURCE_DIR;

struct Run {
  int rc = -1;
  std::string err;
};

Run run(const std::string& args, const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path err = dir / "stderr.txt";
  const std::string cmd = std::string(TRAJOPT_EXE) + " " + args + " 2> " + err.string();
  const int st = std::system(cmd.c_str());
  Run r;
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  return r;
}

using trajopt::testing::slurp;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("trajopt_lowthrust_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

TEST(LowThrustApp, PropagateWritesTheAscentOutputFiles) {
  const fs::path d = temp_dir("files");
  const auto r = run("propagate " + src + "/scenarios/verification/lowthrust_tangential_earth.yaml --quiet --set integrator.method=dopri87 --out " +
                         (d / "out").string(),
                     d);
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const char* f : {"trajectory.csv", "final_state.csv", "summary.csv", "events.csv"})
    EXPECT_TRUE(fs::exists(d / "out" / f)) << f;
  const auto traj = trajopt::output::parse_csv(slurp(d / "out" / "trajectory.csv"));
  EXPECT_EQ(traj.header, trajopt::output::trajectory_columns());
  ASSERT_GT(traj.rows.size(), 300u);  // 10 years every 10 days
  const auto fin = trajopt::output::parse_csv(slurp(d / "out" / "final_state.csv"));
  ASSERT_EQ(fin.rows.size(), 1u);
  auto col = [&](const char* name) {
    for (std::size_t i = 0; i < fin.header.size(); ++i)
      if (fin.header[i] == name) return std::stod(fin.rows[0][i]);
    ADD_FAILURE() << name;
    return 0.0;
  };
  EXPECT_EQ(col("t_s"), 315576000.0);
  EXPECT_EQ(col("thrust_n"), 0.15);
  const double r_m = std::sqrt(col("x_m") * col("x_m") + col("y_m") * col("y_m") + col("z_m") * col("z_m"));
  EXPECT_NEAR(col("altitude_m"), r_m - 6.957e8, 1e-3);
  // constant thrust: m = m0 − F t/(g0 Isp) exactly
  EXPECT_NEAR(col("mass_kg"), 2000.0 - 0.15 * 315576000.0 / (9.80665 * 3000.0), 1e-9);
  EXPECT_NE(slurp(d / "out" / "summary.csv").find("lowthrust_tangential_earth"), std::string::npos);
  fs::remove_all(d);
}

TEST(LowThrustApp, PureRetrogradeUsmIsInvalidInput) {
  const fs::path d = temp_dir("retro");
  const auto r = run("propagate " + src + "/scenarios/verification/lowthrust_zero_thrust_asteroid.yaml --quiet --set " +
                         "propagation.lowthrust.initial_orbit.inclination_deg=180 --out " + (d / "out").string(),
                     d);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("pure retrograde"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "out" / "trajectory.csv"));
  // the same orbit in Cartesian coordinates propagates
  const auto c = run("propagate " + src + "/scenarios/verification/lowthrust_zero_thrust_asteroid.yaml --quiet --set " +
                         "propagation.lowthrust.initial_orbit.inclination_deg=180 --set propagation.lowthrust.state=cartesian " +
                         "--set end_time_s=1 --out " + (d / "out2").string(),
                     d);
  EXPECT_NE(c.rc, 0);  // (end_time_s is not a top-level key: exit 2) — sanity of the harness
  const auto ok = run("propagate " + src + "/scenarios/verification/lowthrust_zero_thrust_asteroid.yaml --quiet --set " +
                          "propagation.lowthrust.initial_orbit.inclination_deg=180 --set propagation.lowthrust.state=cartesian " +
                          "--set propagation.end_time_s=3.15576e7 --set integrator.method=dopri87 --out " + (d / "out3").string(),
                      d);
  EXPECT_EQ(ok.rc, 0) << ok.err;
  fs::remove_all(d);
}

}  // namespace
