#pragma once
// The result files as tables: plain rows in, CsvTable out. Column names are the
// contract with users' scripts and golden files; they are defined here and nowhere else.
#include <string>
#include <vector>

#include "optimise/mbh_log.hpp"
#include "output/csv.hpp"

namespace trajopt::output {

struct TrajectoryRow {
  double t_s = 0;
  double x_m = 0, y_m = 0, z_m = 0;
  double vx_mps = 0, vy_mps = 0, vz_mps = 0;
  double mass_kg = 0;
  double altitude_m = 0, latitude_deg = 0, longitude_deg = 0;
  double ground_speed_mps = 0, flight_path_angle_deg = 0, heading_deg = 0;
  double mach = 0, dynamic_pressure_pa = 0, drag_n = 0, thrust_n = 0;
  std::string phase;
};

struct EventRow {
  double t_s = 0;
  std::string event;
  std::string detail;
};

struct ParameterRow {
  std::string name;
  double value = 0, lower = 0, upper = 0;
  std::string unit;
  bool active = false;
};

struct CpuTimeRow {
  std::string integrator;
  std::string order;  // TSI order, or empty
  double tolerance = 0, step_s = 0;
  int repeats = 0;
  double cpu_s_median = 0, cpu_s_min = 0;
  long long steps = 0, rhs_evaluations = 0;
  double position_error_m = 0, velocity_error_mps = 0, mass_error_kg = 0;
};

// steps.csv (output.steps: true): one row per integration step. h_s is the step as accepted (to
// the next step's start: it differs from step_size_s where the end was moved onto a located
// state event); step_size_s the step the integrator took, h_max_s the limit it was offered (the next
// time event or the end, or a predicted state-event crossing); ended_by says which of these
// ended the step: control (the integrator's own step size: error control, Taylor step rule or
// fixed step), time_event, state_event, end.
struct StepRow {
  long long step = 0;
  double t_s = 0, h_s = 0, step_size_s = 0, h_max_s = 0;
  std::string ended_by;
  std::string phase;
};

const std::vector<std::string>& trajectory_columns();

CsvTable trajectory_table(const std::vector<TrajectoryRow>& rows);  // also final_state.csv (1 row)
CsvTable events_table(const std::vector<EventRow>& rows);
CsvTable parameters_table(const std::vector<ParameterRow>& rows);
CsvTable mbh_log_table(const std::vector<optimise::MbhLogRow>& rows);
CsvTable cpu_times_table(const std::vector<CpuTimeRow>& rows);
CsvTable steps_table(const std::vector<StepRow>& rows);

}  // namespace trajopt::output
