#pragma once
// Pieces shared by the subcommands that write result sets: the output directory, summary.csv
// sections.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "mission/ascent_evaluation.hpp"
#include "mission/ascent_problem.hpp"
#include "mission/program_evaluation.hpp"
#include "mission/propagation_run.hpp"
#include "mission/tsi_warmup.hpp"
#include "optimise/problem.hpp"
#include "output/atomic_file.hpp"
#include "output/result_folder.hpp"
#include "output/csv.hpp"
#include "output/result_tables.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::app {

double wall_seconds();
// The git commit this binary was built from (app/commit_id.cmake), or "unknown".
const char* build_commit();

// --out, or the command's own default folder: results/<scenario name>/ for run,
// results/<scenario name>.propagate/ and results/<scenario name>.bench/ for propagate and bench
// (so that one command's results never replace another's).
std::filesystem::path output_dir(const CommonOptions& o, const scenario::Scenario& s, const char* command);
// False (after printing "trajopt <command>: --out <why>") when a result set cannot be written
// there (output::unusable_result_folder): called before the work, so that a bad --out is invalid
// input (exit 2, nothing written).
bool output_dir_usable(const char* command, const std::filesystem::path& out);
// Writes a result set, with scenario.yaml (the resolved scenario, as `trajopt check` prints it),
// as the new content of `out` (output::write_result_folder: one folder swapped in whole).
// Returns exit_ok, or exit_write_failed after printing "trajopt <command>: results not written: <why>".
int write_result_set(const char* command, const std::filesystem::path& out, output::FileSet files,
                     const scenario::Scenario& s);

// scenario, command, status "ok"; then what reproduces the result: trajopt_version,
// trajopt_commit (the build's git commit, "-dirty" with local changes), command_line.
void begin_summary(output::KeyValueTable& kv, const scenario::Scenario& s, const char* command);
// Final orbit (periapsis/apoapsis altitude, inclination) of a Cartesian state about the body.
void add_orbit_summary(output::KeyValueTable& kv, const scenario::Body& body, const std::vector<double>& x);
void add_ascent_summary(output::KeyValueTable& kv, const scenario::Scenario& s, const mission::AscentEvaluation& ev);
// How run and propagate report an assessed point of the ascent problem: `feasible`, `objective`
// (GLOM / AscentProblem::objective_scale_kg) with its unit; then `constraint_violation` and the
// tolerance it is judged by.
void add_objective_summary(output::KeyValueTable& kv, const optimise::Assessment& a);
// The same with another problem's objective unit (program mode: "final_mass / 6644 kg, negated").
void add_objective_summary(output::KeyValueTable& kv, const optimise::Assessment& a, const std::string& unit);
// A program-mode point: GLOM_kg, final_mass_kg, propellant_kg, cutoff_s, the final orbit's
// elements (final_semi_major_axis_m, final_eccentricity, final_inclination_deg, final_raan_deg,
// final_arg_periapsis_deg) and apsides, failure.
void add_program_summary(output::KeyValueTable& kv, const scenario::Scenario& s, const mission::ProgramEvaluation& ev);
void add_violation_summary(output::KeyValueTable& kv, const optimise::Assessment& a, double constraint_tolerance);
// Each constraint: constraint.<name>.value, .relation, .target, .tolerance, .unit, .violation
// (all in .unit; value and violation "unknown" where the evaluation cannot tell) and .status
// (ok | violated | unknown).
void add_constraint_summary(output::KeyValueTable& kv, const std::vector<mission::ConstraintRecord>& constraints);
// The constraints that are not met, one line each ("  coast_apoapsis_altitude: 455.2 km, needs
// = 460 km within 0.001 km (off by 4.8 km)"); empty when all are.
std::string unmet_constraints_report(const std::vector<mission::ConstraintRecord>& constraints);
// Status, counters, times, integrator settings.
void add_propagation_summary(output::KeyValueTable& kv, const scenario::Scenario& s,
                             const mission::PropagationReport& rep, double wall_s);
void add_integrator_summary(output::KeyValueTable& kv, const scenario::Scenario& s);

// Compiled TSI kernels (integrator.tsi_compile), compiled before the clock by `warm` (the
// summary keys tsi_kernels_compiled, tsi_compile_s) and inside it, for modes only other points
// met (tsi_compile_in_clock_s); a line on stderr unless quiet. Nothing without tsi_compile.
// nullopt: the scenario is invalid input only the model layer sees (message printed, exit 2).
std::optional<mission::KernelWarmup> warm_up_kernels(const scenario::Scenario& s, const CommonOptions& o,
                                                     const char* command);
void add_kernel_summary(output::KeyValueTable& kv, const scenario::Scenario& s, const mission::KernelWarmup& warm);


// The four files every ascent/propagation result set has (trajectory.csv, events.csv,
// final_state.csv, parameters.csv), steps.csv if with_steps (output.steps), and summary.csv last,
// ready for write_result_set.
output::FileSet result_files(const mission::PropagationReport& rep,
                             const std::vector<output::ParameterRow>& parameter_rows,
                             const output::KeyValueTable& summary, bool with_steps);

}  // namespace trajopt::app
