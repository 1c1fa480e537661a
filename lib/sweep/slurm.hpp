#pragma once
// Slurm job-array scripts for a sweep (docs/sweep.md): one array task per chunk of
// slurm.cases_per_task consecutive cases, found from SLURM_ARRAY_TASK_ID by
// `trajopt sweep SWEEP --out DIR --array-task`; a merge job (`trajopt sweep --merge DIR`) that
// depends on the array; and `submit`, which submits both.
#include <cstddef>
#include <string>

#include "sweep/sweep_file.hpp"

namespace trajopt::sweep {

struct SlurmScripts {
  std::string array, merge, submit;  // contents of sweep.sbatch, merge.sbatch, submit
};

// Paths must be absolute (the jobs run wherever Slurm starts them).
SlurmScripts slurm_scripts(const SweepSpec& spec, std::size_t cases, const std::string& exe, const std::string& sweep_file,
                           const std::string& out_dir);

// Array tasks for `cases` cases, and the cases of task `task` (half-open [first, last)).
std::size_t slurm_tasks(const SweepSpec& spec, std::size_t cases);
std::pair<std::size_t, std::size_t> slurm_task_cases(const SweepSpec& spec, std::size_t cases, std::size_t task);

// Seconds as Slurm's --time D-HH:MM:SS, rounded up to the second.
std::string slurm_time(double seconds);

}  // namespace trajopt::sweep
