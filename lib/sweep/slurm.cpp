#include "sweep/slurm.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace trajopt::sweep {

namespace {

// Single-quoted for bash.
std::string sh(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

std::string slurm_time(double seconds) {
  const long long s = static_cast<long long>(std::ceil(std::max(1.0, seconds)));
  return fmt::format("{}-{:02}:{:02}:{:02}", s / 86400, s % 86400 / 3600, s % 3600 / 60, s % 60);
}

std::size_t slurm_tasks(const SweepSpec& spec, std::size_t cases) {
  const auto per = static_cast<std::size_t>(spec.slurm.cases_per_task);
  return (cases + per - 1) / per;
}

std::pair<std::size_t, std::size_t> slurm_task_cases(const SweepSpec& spec, std::size_t cases, std::size_t task) {
  const auto per = static_cast<std::size_t>(spec.slurm.cases_per_task);
  const std::size_t first = std::min(cases, task * per);
  return {first, std::min(cases, first + per)};
}

SlurmScripts slurm_scripts(const SweepSpec& spec, std::size_t cases, const std::string& exe, const std::string& sweep_file,
                           const std::string& out_dir) {
  const std::size_t tasks = slurm_tasks(spec, cases);
  const double limit = spec.slurm.task_time_limit_s > 0 ? spec.slurm.task_time_limit_s
                                                        : spec.slurm.cases_per_task * spec.case_timeout_s + 60.0;
  const std::string partition = spec.slurm.partition.empty() ? "" : "#SBATCH --partition=" + spec.slurm.partition + "\n";
  SlurmScripts s;
  s.array = fmt::format(
      "#!/bin/bash\n"
      "# trajopt sweep {name}: {cases} cases in {tasks} array tasks of up to {per} cases each.\n"
      "# Each task runs its cases (SLURM_ARRAY_TASK_ID), skipping those already complete.\n"
      "#SBATCH --job-name=trajopt-{name}\n"
      "#SBATCH --array=0-{last}{throttle}\n"
      "#SBATCH --time={time}\n"
      "#SBATCH --ntasks=1\n"
      "#SBATCH --cpus-per-task={cpus}\n"
      "{partition}"
      "#SBATCH --output={logs}/slurm-%A_%a.out\n"
      "exec {exe} sweep {sweep} --out {out} --array-task\n",
      fmt::arg("name", spec.name), fmt::arg("cases", cases), fmt::arg("tasks", tasks),
      fmt::arg("per", spec.slurm.cases_per_task), fmt::arg("last", tasks - 1),
      fmt::arg("throttle", spec.slurm.throttle > 0 ? fmt::format("%{}", spec.slurm.throttle) : ""),
      fmt::arg("time", slurm_time(limit)), fmt::arg("cpus", spec.threads_per_case), fmt::arg("partition", partition),
      fmt::arg("logs", out_dir + "/logs"), fmt::arg("exe", sh(exe)), fmt::arg("sweep", sh(sweep_file)),
      fmt::arg("out", sh(out_dir)));
  s.merge = fmt::format(
      "#!/bin/bash\n"
      "# trajopt sweep {name}: rebuild cases.csv from the case folders once the array has ended.\n"
      "#SBATCH --job-name=trajopt-{name}-merge\n"
      "#SBATCH --time=0-00:10:00\n"
      "#SBATCH --ntasks=1\n"
      "{partition}"
      "#SBATCH --output={logs}/slurm-merge-%j.out\n"
      "exec {exe} sweep --merge {out}\n",
      fmt::arg("name", spec.name), fmt::arg("partition", partition), fmt::arg("logs", out_dir + "/logs"),
      fmt::arg("exe", sh(exe)), fmt::arg("out", sh(out_dir)));
  s.submit = fmt::format(
      "#!/bin/bash\n"
      "# Submits the array and the merge that waits for it; prints both job ids.\n"
      "set -euo pipefail\n"
      "array=$(sbatch --parsable {dir}/sweep.sbatch)\n"
      "merge=$(sbatch --parsable --dependency=afterany:\"${{array%%;*}}\" {dir}/merge.sbatch)\n"
      "echo \"$array $merge\"\n",
      fmt::arg("dir", sh(out_dir + "/slurm")));
  return s;
}

}  // namespace trajopt::sweep
