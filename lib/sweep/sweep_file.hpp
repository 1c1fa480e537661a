#pragma once
// The sweep file (docs/sweep.md): a base scenario, the command every case runs, fixed overrides
// and axes of `--set` values, combined as a cartesian product or zipped. Loaded with the scenario
// layer's tree and errors, so every problem names FILE:LINE and the key (exit 2, nothing written).
#include <cstddef>
#include <string>
#include <vector>

namespace trajopt::sweep {

enum class Command { run, propagate, bench };
enum class Combine { product, zip };

const char* to_string(Command c);
const char* to_string(Combine c);

// One axis: a scenario key and the values it takes, as the text given to `--set KEY=VALUE`.
struct Axis {
  std::string key;                   // dotted scenario key, e.g. launch.latitude_deg
  std::vector<std::string> values;   // never empty once loaded
  int line = 0;                      // where the axis is written in the sweep file
};

struct SlurmOptions {
  int cases_per_task = 1;            // chunk: consecutive cases one array task runs
  int throttle = 0;                  // --array=…%throttle (0: no limit)
  double task_time_limit_s = 0;      // 0: cases_per_task × case_timeout_s + 60 s
  std::string partition;             // empty: the cluster's default
};

struct SweepSpec {
  std::string file;                  // the sweep file as given
  std::string name;                  // default: the file's stem
  std::string scenario;              // base scenario, resolved against the sweep file's directory
  Command command = Command::run;
  std::vector<std::string> args;     // extra command-line arguments of the command (e.g. bench lists)
  std::vector<std::string> sets;     // KEY=VALUE applied to every case, before the axes
  std::vector<int> set_lines;        // where each of `sets` is written
  std::vector<Axis> axes;
  Combine combine = Combine::product;
  std::vector<std::string> summary_keys;  // summary.csv keys copied into cases.csv
  double case_timeout_s = 3600;      // a case running longer is stopped and recorded as timeout
  int threads_per_case = 1;          // --threads of each case
  SlurmOptions slurm;
  int axes_line = 0;
};

// Most cases a sweep may have without --yes (a typo in a range should not start a million runs).
inline constexpr std::size_t confirm_cases_above = 10000;

// Reads and validates a sweep file. Throws scenario::ScenarioError ("FILE:LINE: KEY: message").
// Only the sweep file is checked here; whether the keys exist in the scenario is checked by
// resolving the cases (plan.hpp).
SweepSpec load_sweep(const std::string& path);

// Number of cases the axes give (product or zip), saturating at SIZE_MAX on overflow.
std::size_t case_count(const SweepSpec& s);

}  // namespace trajopt::sweep
