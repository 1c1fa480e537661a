#pragma once
// What a sweep keeps on disk, so that one process, MPI ranks and Slurm array tasks all end in
// the same cases.csv, rebuilt from the folders (docs/sweep.md):
//   DIR/plan.csv                 case, dir, hash, one column per axis (written before any case runs)
//   DIR/sweep_info.csv           key,value: name, command, axes, summary keys
//   DIR/cases/<dir>/             the case's result set (summary.csv …) and sweep_case.csv, its
//                                record: hash, exit code, status, reason (written when it ends)
//   DIR/logs/<dir>.log           the case's stdout and stderr
//   DIR/cases.csv                one row per case: case, dir, axis values, status, exit_code,
//                                reason, the chosen summary keys
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sweep/plan.hpp"

namespace trajopt::sweep {

namespace fs = std::filesystem;

inline constexpr const char* record_file = "sweep_case.csv";

// How a case's process ended, as the scheduler saw it.
struct ProcessEnd {
  int exit_code = -1;      // exit status, or -1 when killed by a signal
  int signal = 0;          // the signal that killed it
  bool timed_out = false;  // stopped by the sweep after case_timeout_s
  bool stopped = false;    // stopped because the sweep was interrupted
  double wall_s = 0;
};

struct CaseRecord {
  std::size_t index = 0;
  std::string hash;
  int exit_code = -1;      // as the shell reports it: 128 + signal for a killed process
  std::string status;      // the case's summary.csv status, or timeout / crashed / invalid / interrupted / error
  std::string reason;      // why it failed (empty for status ok)
  double wall_s = 0;
};

// A record that holds a complete result: same hash, exit 0 or 1 (a result, possibly a failed
// one), and its summary.csv present. Such a case is not run again.
bool is_complete(const CaseRecord& r, const std::string& hash, const fs::path& case_dir);

// The record of a case that ended as `end`, from its folder's summary.csv and its log.
CaseRecord record_of(const Case& c, const ProcessEnd& end, double timeout_s, const fs::path& case_dir, const fs::path& log);

void write_record(const fs::path& case_dir, const CaseRecord& r);
std::optional<CaseRecord> read_record(const fs::path& case_dir);  // nullopt: none or unreadable
void remove_record(const fs::path& case_dir);

// plan.csv and sweep_info.csv: everything the merge needs without the sweep file.
struct PlanFile {
  std::string name, command;
  std::vector<std::string> axis_keys, summary_keys;
  struct Row {
    std::size_t index = 0;
    std::string dir, hash;
    std::vector<std::string> values;
  };
  std::vector<Row> rows;
};

PlanFile plan_file(const Plan& plan);
void write_plan_files(const fs::path& dir, const PlanFile& p);
// Throws std::runtime_error naming the file and line.
PlanFile read_plan_files(const fs::path& dir);

// cases.csv from the case folders.
struct Merged {
  std::string csv;
  std::size_t ok = 0, failed = 0, not_run = 0;  // exit 0; ended otherwise; no usable record
};
Merged merge_cases(const fs::path& dir, const PlanFile& p);

// summary.csv of a folder as key → value (empty when absent or unreadable).
std::vector<std::pair<std::string, std::string>> read_summary(const fs::path& case_dir);

}  // namespace trajopt::sweep
