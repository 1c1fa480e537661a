#pragma once
// Pieces shared by the subcommands that write result sets: the output directory, summary.csv
// sections.
#include <filesystem>
#include <string>
#include <vector>

#include "commands.hpp"
#include "mission/ascent_evaluation.hpp"
#include "mission/propagation_run.hpp"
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


// The four files every ascent/propagation result set has (trajectory.csv, events.csv,
// final_state.csv, parameters.csv), steps.csv if with_steps (output.steps), and summary.csv last,
// ready for output::write_files_atomically.
output::FileSet result_files(const mission::PropagationReport& rep,
                             const std::vector<output::ParameterRow>& parameter_rows,
                             const output::KeyValueTable& summary, bool with_steps);

}  // namespace trajopt::app
