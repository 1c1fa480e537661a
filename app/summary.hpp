#pragma once
// Pieces shared by the subcommands that write result sets: the output directory, summary.csv
// sections, and reading parameters.csv back (`propagate --params`).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "mission/ascent_evaluation.hpp"
#include "mission/propagation_run.hpp"
#include "mission/tsi_warmup.hpp"
#include "optimise/problem.hpp"
#include "output/atomic_file.hpp"
#include "output/csv.hpp"
#include "output/result_tables.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::app {

double wall_seconds();

// --out, or results/<scenario name>/.
std::filesystem::path output_dir(const CommonOptions& o, const scenario::Scenario& s);
// False (after printing "trajopt <command>: <why>") when files cannot be written there: called
// before the work, so that a bad --out is invalid input (exit 2, nothing written).
bool output_dir_usable(const char* command, const std::filesystem::path& out);
// Writes a run/propagate result set atomically, then removes the optional files an earlier
// result set may have left in the same folder and this one does not have (steps.csv,
// mbh_log.csv), so that the folder never mixes two results.
void write_result_set(const std::filesystem::path& out, const output::FileSet& files);

void begin_summary(output::KeyValueTable& kv, const scenario::Scenario& s, const char* command);
// Final orbit (periapsis/apoapsis altitude, inclination) of a Cartesian state about the body.
void add_orbit_summary(output::KeyValueTable& kv, const scenario::Body& body, const std::vector<double>& x);
void add_ascent_summary(output::KeyValueTable& kv, const scenario::Scenario& s, const mission::AscentEvaluation& ev);
// How run and propagate report an assessed point of the ascent problem: `feasible`, `objective`
// (GLOM / AscentProblem::objective_scale_kg) with its unit; then `constraint_violation` and the
// tolerance it is judged by.
void add_objective_summary(output::KeyValueTable& kv, const optimise::Assessment& a);
void add_violation_summary(output::KeyValueTable& kv, const optimise::Assessment& a, double constraint_tolerance);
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
// ready for output::write_files_atomically.
output::FileSet result_files(const mission::PropagationReport& rep,
                             const std::vector<output::ParameterRow>& parameter_rows,
                             const output::KeyValueTable& summary, bool with_steps);

// Reads a parameters.csv (as written by run/propagate). Throws std::runtime_error naming the
// file and line on malformed content.
std::vector<output::ParameterRow> read_parameters_csv(const std::string& path);
// Overwrites `values` (seed order) and `reserve` from the rows read from `path`; parameters
// without a row keep their value. Throws std::runtime_error naming the file, line and parameter
// for an unknown name, an active parameter outside the scenario's bounds, or a negative reserve.
void apply_parameter_rows(const scenario::Scenario& s, const std::vector<output::ParameterRow>& rows,
                          const std::string& path, std::vector<double>& values, double& reserve);

}  // namespace trajopt::app
