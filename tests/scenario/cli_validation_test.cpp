// The loader's checks seen through the binary: a scenario the loader rejects gives
// exit 2, one "FILE[:LINE]: KEY: message" on stderr, and nothing written — neither the --out
// folder nor, without --out, anything in the current directory (results/<name>/ with name ".."
// would be the current directory itself).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include "scenario_test_util.hpp"
#include "support/slurp.hpp"

namespace fs = std::filesystem;
using trajopt::scenario::testing::listing;
using trajopt::scenario::testing::CliRun;
using trajopt::scenario::testing::run_in;
using trajopt::scenario::testing::TempDir;

namespace {

const std::string src = TRAJOPT_SOURCE_DIR;
const std::string baseline = src + "/scenarios/mav_baseline.yaml";

struct CliCase {
  std::string command;  // run | propagate | check
  std::string sets;     // --set arguments
  std::string message;  // expected start of the stderr line after "trajopt <command>: "
};

void expect_rejected(const CliCase& c, bool with_out) {
  TempDir cwd, logs;
  const fs::path out = cwd.dir() / "out";
  const bool writes = c.command != "check";  // check takes neither --quiet nor --out
  const std::string args = c.command + " " + baseline + (writes ? " --quiet " : " ") + c.sets +
                           (writes && with_out ? " --out " + out.string() : "");
  const CliRun r = run_in(cwd.dir(), args, logs);
  EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
  EXPECT_EQ(r.err.rfind("trajopt " + c.command + ": " + c.message, 0), 0u) << args << "\n" << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_TRUE(listing(cwd.dir()).empty()) << args << ": something was written";
}

TEST(ScenarioCli, NameThatIsNotAFolderNameWritesNothing) {
  for (const std::string cmd : {"run", "propagate", "check"})
    for (const std::string name : {"..", "."}) {
      const CliCase c{cmd, "--set name=" + name, "--set name=" + name + ": name: '" + name + "' is not a plain folder name"};
      expect_rejected(c, false);  // without --out: results/<name>/ relative to the current directory
      if (cmd != "check") expect_rejected(c, true);
    }
}

TEST(ScenarioCli, TooManyTrajectoryRowsIsInvalidInputNotBadAlloc) {
  for (const std::string cmd : {"propagate", "run", "check"}) {
    expect_rejected({cmd, "--set output.sample_step_s=1e-9",
                     "--set output.sample_step_s=1e-9: output.sample_step_s: trajectory.csv would have 7200000000001 rows"},
                    true);
    expect_rejected({cmd, "--set propagation.max_time_s=1e30",
                     "--set propagation.max_time_s=1e30: propagation.max_time_s: trajectory.csv would have 1e+30 rows"},
                    true);
  }
}

TEST(ScenarioCli, NegativeAscentTimesAreRejectedByTheLoader) {
  for (const std::string cmd : {"check", "propagate", "run"}) {
    expect_rejected({cmd, "--set ascent_parameters.t_1.value=-5 --set ascent_parameters.t_1.lower=-10",
                     "--set ascent_parameters.t_1.value=-5: ascent_parameters.t_1.value: must be >= 0 (a time), found -5"},
                    true);
    expect_rejected({cmd, "--set ascent_parameters.t_1.lower=-10",
                     "--set ascent_parameters.t_1.lower=-10: ascent_parameters.t_1.lower: must be >= 0 (a time), found -10"},
                    true);
  }
}

}  // namespace
