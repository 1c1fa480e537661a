// `trajopt sweep SWEEP.yaml [--out DIR] [--jobs N] [--yes]`, `--emit slurm`, `--array-task`,
// `trajopt sweep --merge DIR`: trade studies over `--set` axes (lib/sweep, docs/sweep.md).
// Each case is a child process of this same binary (`trajopt run|propagate|bench … --out
// DIR/cases/<case> --set …`), so that a crash, a hang or a timeout ends that case only.
//
// Exit codes: 0 every case exited 0; 1 some case failed or did not run (all recorded in
// cases.csv); 2 invalid sweep file or usage (nothing written); 130 interrupted (finished cases
// kept; running ones are recorded as interrupted and run again next time).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "commands.hpp"
#include "output/atomic_file.hpp"
#include "output/result_folder.hpp"
#include "scenario/error.hpp"
#include "stop_signals.hpp"
#include "summary.hpp"
#include "sweep/plan.hpp"
#include "sweep/records.hpp"
#include "sweep/scheduler.hpp"
#include "sweep/slurm.hpp"
#include "sweep_world.hpp"

namespace trajopt::app {
namespace {

namespace fs = std::filesystem;

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long long t = std::llround(s);
  if (t < 60) return fmt::format("{} s", t);
  if (t < 3600) return fmt::format("{} min {:02} s", t / 60, t % 60);
  return fmt::format("{} h {:02} min", t / 3600, t % 3600 / 60);
}

// Writes cases.csv from the folders and reports; the sweep's exit code.
int merge_and_report(const fs::path& out, const sweep::PlanFile& plan, bool quiet, bool interrupted) {
  const sweep::Merged m = sweep::merge_cases(out, plan);
  try {
    output::write_file_atomically(out / "cases.csv", m.csv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "trajopt sweep: {}\n", e.what());
    return exit_failed;
  }
  if (!quiet)
    fmt::print(stderr, "sweep {}: {} cases: {} ok, {} failed, {} not run → {}\n", plan.name, plan.rows.size(), m.ok,
               m.failed, m.not_run, (out / "cases.csv").string());
  if (interrupted) return exit_interrupted;
  return m.failed == 0 && m.not_run == 0 ? exit_ok : exit_failed;
}

sweep::Job job_for(const sweep::Plan& plan, const sweep::Case& c, const fs::path& out, const std::string& exe) {
  const auto& s = plan.spec;
  sweep::Job j;
  j.index = c.index;
  j.log = out / "logs" / (c.dir + ".log");
  j.argv = {exe, sweep::to_string(s.command), s.scenario, "--out", (out / "cases" / c.dir).string()};
  for (const auto& set : c.sets) {
    j.argv.push_back("--set");
    j.argv.push_back(set);
  }
  j.argv.push_back("--threads");
  j.argv.push_back(std::to_string(s.threads_per_case));
  j.argv.insert(j.argv.end(), s.args.begin(), s.args.end());
  return j;
}

// Runs the cases of `mine` that are not complete; returns true if interrupted.
bool run_cases(const sweep::Plan& plan, const std::vector<std::size_t>& mine, const fs::path& out, int jobs,
               bool quiet, const std::string& who) {
  const std::string exe = sweep::self_executable();
  std::vector<sweep::Job> todo;
  std::size_t complete = 0;
  for (std::size_t i : mine) {
    const sweep::Case& c = plan.cases[i];
    const fs::path dir = out / "cases" / c.dir;
    const auto rec = sweep::read_record(dir);
    if (rec && sweep::is_complete(*rec, c.hash, dir)) {
      ++complete;
      continue;
    }
    todo.push_back(job_for(plan, c, out, exe));
  }
  if (!quiet)
    fmt::print(stderr, "{}sweep {}: {} cases, {} complete (skipped), {} to run on {} job{}\n", who, plan.spec.name,
               mine.size(), complete, todo.size(), jobs, jobs == 1 ? "" : "s");
  StopSignals signals;
  const double t0 = wall_seconds();
  std::size_t done = 0, ok = 0;
  sweep::SchedulerOptions so;
  so.jobs = jobs;
  so.timeout_s = plan.spec.case_timeout_s;
  so.stop = &stop_flag();
  so.on_start = [&](const sweep::Job& j) { sweep::remove_record(out / "cases" / plan.cases[j.index].dir); };
  so.on_end = [&](const sweep::Job& j, const sweep::ProcessEnd& end) {
    const sweep::Case& c = plan.cases[j.index];
    const fs::path dir = out / "cases" / c.dir;
    const sweep::CaseRecord r = sweep::record_of(c, end, plan.spec.case_timeout_s, dir, j.log);
    try {
      sweep::write_record(dir, r);
    } catch (const std::exception& e) {
      fmt::print(stderr, "{}trajopt sweep: {}\n", who, e.what());
    }
    ++done;
    if (r.exit_code == 0) ++ok;
    if (quiet) return;
    const double elapsed = wall_seconds() - t0;
    const double eta = elapsed / static_cast<double>(done) * static_cast<double>(todo.size() - done);
    fmt::print(stderr, "{}sweep: [{}/{}] {} {}{} ({:.1f} s) · {} ok, {} failed · elapsed {}, ETA {}\n", who, done,
               todo.size(), c.dir, r.status, r.reason.empty() ? "" : ": " + r.reason, end.wall_s, ok, done - ok,
               duration_text(elapsed), signals.requested() ? "-" : duration_text(eta));
  };
  sweep::run_jobs(todo, so);
  return signals.requested();
}

int emit_slurm(const sweep::Plan& plan, const fs::path& out) {
  const std::string exe = sweep::self_executable();
  const std::string sweep_file = fs::absolute(plan.spec.file).lexically_normal().string();
  const std::string dir = fs::absolute(out).lexically_normal().string();
  const auto scripts = sweep::slurm_scripts(plan.spec, plan.cases.size(), exe, sweep_file, dir);
  try {
    sweep::write_plan_files(out, sweep::plan_file(plan));
    fs::create_directories(out / "logs");
    output::write_files_atomically(out / "slurm", {{"sweep.sbatch", scripts.array}, {"merge.sbatch", scripts.merge},
                                                   {"submit", scripts.submit}});
    fs::permissions(out / "slurm" / "submit", fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                    fs::perm_options::add);
  } catch (const std::exception& e) {
    fmt::print(stderr, "trajopt sweep: {}\n", e.what());
    return exit_failed;
  }
  fmt::print("{}\n", (out / "slurm" / "sweep.sbatch").string());
  fmt::print("{}\n", (out / "slurm" / "merge.sbatch").string());
  fmt::print("{}\n", (out / "slurm" / "submit").string());
  return exit_ok;
}

}  // namespace

int run_sweep(const SweepOptions& o) {
  if (!o.merge_dir.empty()) {
    try {
      return merge_and_report(o.merge_dir, sweep::read_plan_files(o.merge_dir), o.quiet, false);
    } catch (const std::exception& e) {
      fmt::print(stderr, "trajopt sweep --merge: {}\n", e.what());
      return exit_usage;
    }
  }
  if (o.sweep_file.empty()) {
    fmt::print(stderr, "trajopt sweep: a sweep file (or --merge DIR) is required\n");
    return exit_usage;
  }
  sweep::Plan plan;
  try {
    const sweep::SweepSpec spec = sweep::load_sweep(o.sweep_file);
    const std::size_t n = sweep::case_count(spec);
    if (n > sweep::confirm_cases_above && !o.yes)
      throw scenario::ScenarioError(spec.file, spec.axes_line, "sweep.axes",
                                    fmt::format("{} cases (more than {}): pass --yes to run them",
                                                n == SIZE_MAX ? std::string("too many") : std::to_string(n),
                                                sweep::confirm_cases_above));
    plan = sweep::make_plan(spec);
  } catch (const scenario::ScenarioError& e) {
    fmt::print(stderr, "trajopt sweep: {}\n", e.what());
    return exit_usage;
  }
  const fs::path out = o.out_dir.empty() ? fs::path("results") / plan.spec.name : fs::path(o.out_dir);
  // The sweep folder is not a result set (it holds cases/, logs/, cases.csv): its own check.
  if (const std::string why = output::unusable_output_folder(out); !why.empty()) {
    fmt::print(stderr, "trajopt sweep: --out {}\n", why);
    return exit_usage;
  }
  if (o.emit == "slurm") return emit_slurm(plan, out);

  if (o.array_task) {  // one Slurm array task: its chunk of cases, no merge
    const char* id = std::getenv("SLURM_ARRAY_TASK_ID");
    char* end = nullptr;
    const long long task = id ? std::strtoll(id, &end, 10) : -1;
    const std::size_t tasks = sweep::slurm_tasks(plan.spec, plan.cases.size());
    if (!id || *end != '\0' || task < 0 || static_cast<std::size_t>(task) >= tasks) {
      fmt::print(stderr, "trajopt sweep --array-task: SLURM_ARRAY_TASK_ID '{}' is not a task of this sweep (0…{})\n",
                 id ? id : "", tasks - 1);
      return exit_usage;
    }
    try {
      const sweep::PlanFile emitted = sweep::read_plan_files(out);
      const sweep::PlanFile now = sweep::plan_file(plan);
      bool same = emitted.rows.size() == now.rows.size();
      for (std::size_t i = 0; same && i < now.rows.size(); ++i) same = emitted.rows[i].hash == now.rows[i].hash;
      if (!same) throw std::runtime_error("the sweep or its scenario changed since --emit slurm: emit and submit again");
    } catch (const std::exception& e) {
      fmt::print(stderr, "trajopt sweep --array-task: {}\n", e.what());
      return exit_usage;
    }
    const auto [first, last] = sweep::slurm_task_cases(plan.spec, plan.cases.size(), static_cast<std::size_t>(task));
    std::vector<std::size_t> mine;
    for (std::size_t i = first; i < last; ++i) mine.push_back(i);
    const bool interrupted = run_cases(plan, mine, out, std::max(1, o.jobs), o.quiet, fmt::format("task {}: ", task));
    int rc = exit_ok;
    for (std::size_t i : mine) {
      const auto rec = sweep::read_record(out / "cases" / plan.cases[i].dir);
      if (!rec || rec->exit_code != 0) rc = exit_failed;
    }
    return interrupted ? exit_interrupted : rc;
  }

  const auto world = make_sweep_world();
  const std::string who = world->size() > 1 ? fmt::format("rank {}: ", world->rank()) : "";
  int wrote = 1;
  if (world->rank() == 0) {
    try {
      sweep::write_plan_files(out, sweep::plan_file(plan));
    } catch (const std::exception& e) {
      fmt::print(stderr, "trajopt sweep: {}\n", e.what());
      wrote = 0;
    }
  }
  if (world->max_over_ranks(wrote == 0 ? 1 : 0) != 0) return exit_failed;
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < plan.cases.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(world->size())) == world->rank()) mine.push_back(i);
  int jobs = o.jobs;
  if (jobs <= 0)
    jobs = world->size() > 1 ? 1
                             : std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / plan.spec.threads_per_case);
  const bool interrupted = run_cases(plan, mine, out, jobs, o.quiet, who);
  const bool any_interrupted = world->max_over_ranks(interrupted ? 1 : 0) != 0;
  int rc = exit_ok;
  if (world->rank() == 0) rc = merge_and_report(out, sweep::plan_file(plan), o.quiet, any_interrupted);
  return world->max_over_ranks(rc == exit_ok ? 0 : rc);
}

}  // namespace trajopt::app
