#pragma once
// One function per subcommand; main.cpp only parses the command line (CLI11) and dispatches.
// Exit codes: 0 success, 1 run finished but failed, 2 invalid input/usage, 3 the
// results could not be written (disk full, I/O error; an earlier result set left as it was),
// 130 interrupted.
#include <string>
#include <vector>

namespace trajopt::app {

inline constexpr int exit_ok = 0;
inline constexpr int exit_failed = 1;
inline constexpr int exit_usage = 2;
inline constexpr int exit_write_failed = 3;
inline constexpr int exit_interrupted = 130;

struct CommonOptions {
  std::string scenario;
  std::string out_dir;                // empty: the command's default folder (summary.hpp output_dir)
  std::vector<std::string> sets;      // --set KEY=VALUE
  bool quiet = false;
  int threads = 0;                    // 0: hardware concurrency
};

struct RunOptions {
  CommonOptions common;
  std::string seed;                   // --seed N: empty = the scenario's optimiser.seed; else
                                      // applied as --set optimiser.seed=N (same validation)
  bool check_gradients = false;       // --check-gradients: compare exact and central-difference
                                      // derivatives at the start point instead of optimising
};

struct PropagateOptions {
  CommonOptions common;
  std::string params_csv;             // --params parameters.csv
};

// `trajopt refine SCENARIO --from RESULT_DIR`: the collocation refinement of a run's best design.
struct RefineOptions {
  CommonOptions common;
  std::string from_dir;               // a result folder of `run` on the same scenario
};

struct BenchOptions {
  CommonOptions common;
  std::vector<std::string> integrators, orders, tolerances, steps;
  int repeat = 5;
  std::string mode = "propagate";     // propagate | run
};

struct DiffOptions {
  std::string expected, actual;
  double rtol = 1e-9;
  double atol = 0.0;
};

// `trajopt fit-atmosphere TABLE.csv`: fit a tabulated atmosphere into a scenario
// atmosphere block. Exit 0 criteria met (or unchecked), 1 files written but criteria not met,
// 2 invalid input (nothing written).
struct FitAtmosphereOptions {
  std::string table;
  std::string out;                       // YAML; default <table stem>_fit.yaml in the current directory
  std::string report;                    // CSV; default <out stem>_report.csv
  std::string model = "polynomial";      // polynomial | bspline
  std::string continuity = "value";      // none | value | slope (polynomial family)
  std::string solver = "spqr";           // spqr | cholmod (bspline family)
  std::vector<std::string> criteria;     // KEY=VALUE
  std::vector<double> temperature_breaks_km;
  std::vector<int> temperature_orders;
  int density_order = 0;
  double smoothing = 1e-3;
  double knot_spacing_km = 20.0;
  double upper_scale_height_m = 25.0e3;
  std::vector<double> latitude, longitude;  // at most one each
  bool quiet = false;
};

// main(): the command line as given, for summary.csv (summary.cpp).
void record_command_line(int argc, const char* const* argv);

// `trajopt sweep` (docs/sweep.md).
struct SweepOptions {
  std::string sweep_file;
  std::string out_dir;                // empty: results/<sweep name>/
  int jobs = 0;                       // cases at a time; 0: cores / sweep.threads_per_case
  bool yes = false;                   // allow more than sweep::confirm_cases_above cases
  std::string emit;                   // "slurm": write the job-array scripts, run nothing
  std::string merge_dir;              // --merge DIR: rebuild DIR/cases.csv from the case folders
  bool array_task = false;            // run the cases of Slurm array task SLURM_ARRAY_TASK_ID
  bool quiet = false;
};

int run_check(const CommonOptions& o);
int run_sweep(const SweepOptions& o);
int run_fit_atmosphere(const FitAtmosphereOptions& o);
int run_diff(const DiffOptions& o);
int run_propagate(const PropagateOptions& o);
int run_optimise(const RunOptions& o);
int run_bench(const BenchOptions& o);
int run_refine(const RefineOptions& o);

}  // namespace trajopt::app
