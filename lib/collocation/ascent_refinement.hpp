#pragma once
// Optimal-control refinement of a program-mode ascent (docs/formulation.md §11): the best
// design of the parametrised search, propagated, is the initial guess of a multiphase
// Hermite–Simpson collocation problem over the same vehicle and phase structure with the thrust
// direction (elevation, azimuth) free at every collocation point, solved by Ipopt with mesh
// refinement, and verified by re-propagating the refined steering.
#include <memory>
#include <string>
#include <vector>

#include "collocation/orbit_target.hpp"
#include "collocation/problem.hpp"
#include "collocation/refine.hpp"
#include "ode/ascent.hpp"
#include "output/result_tables.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::collocation {

struct AscentRefineOptions {
  double error_tolerance = 1e-8;       // optimiser.refine_tolerance
  double objective_tolerance_kg = 0.01;
  double initial_interval_s = 10.0;    // initial mesh: intervals of about this length, ≥ 4 per phase
  int max_mesh_iterations = 10;
};

// The collocation problem at the design x (one value per design variable) and its guess.
struct AscentCollocation {
  Problem problem;
  Solution guess;
  std::shared_ptr<const ode::AscentSystem> system;  // every guidance phase flown by `angles`
  std::shared_ptr<const ElementConstraints> target;
  std::vector<std::string> phase_names;
  std::vector<ode::AscentMode> modes;  // per phase
  double mass_reference_kg = 1;  // objective = −m_f / mass_reference_kg
  double guess_final_mass_kg = 0, guess_final_time_s = 0;
};

// Throws std::invalid_argument with the reason when the scenario is not refinable: not program
// mode, objective not max_final_mass, no element target, not stopping at the cutoff, a model
// kink that moves with the state inside a phase (atmosphere section, C_D(Mach) segment), or a
// guess propagation that fails.
AscentCollocation ascent_collocation(const scenario::Scenario& s, const std::vector<double>& x,
                                     const AscentRefineOptions& options);

struct ControlRow {
  double t_s = 0;
  std::string phase;
  double ux = 0, uy = 0, uz = 0;  // thrust direction in frame I
  double pitch_deg = 0, yaw_deg = 0;  // elevation above the local horizontal, azimuth from north
};

struct ElementMiss {
  std::string name;
  double target = 0, tolerance = 0;
  double collocation = 0;   // of the collocation solution's final state
  double propagated = 0;    // of the re-propagation
};

struct AscentRefinement {
  bool success = false;     // mesh refinement converged
  std::string message;      // why not
  double final_mass_kg = 0, final_time_s = 0;
  double guess_final_mass_kg = 0, guess_final_time_s = 0;
  std::vector<MeshIteration> log;
  double cpu_s = 0;
  std::vector<output::TrajectoryRow> trajectory;  // at every collocation point
  std::vector<ControlRow> controls;
  std::vector<ElementMiss> elements;
  // The refined steering (piecewise linear through the collocation points) flown by DOPRI8(7)
  // at rtol 1e-12: its final mass and whether every element is within its tolerance (plus
  // optimiser.constraint_tolerance of its unit, as the parametrised problem judges feasibility).
  bool verified = false;
  std::string verification;  // what failed
  double propagated_final_mass_kg = 0;
  ode::PathExtremaValues propagated_path;  // q max, sensed-acceleration max of the re-propagation
};

// Never throws for a solver failure (success false, message); throws std::invalid_argument as
// ascent_collocation does.
AscentRefinement refine_ascent(const scenario::Scenario& s, const std::vector<double>& x,
                               const AscentRefineOptions& options);

output::CsvTable controls_table(const std::vector<ControlRow>& rows);
output::CsvTable refine_log_table(const std::vector<MeshIteration>& rows);

}  // namespace trajopt::collocation
