#include "output/result_tables.hpp"

namespace trajopt::output {

const std::vector<std::string>& trajectory_columns() {
  static const std::vector<std::string> columns = {
      "t_s",      "x_m",          "y_m",           "z_m",
      "vx_mps",   "vy_mps",       "vz_mps",        "mass_kg",
      "altitude_m", "latitude_deg", "longitude_deg", "ground_speed_mps",
      "flight_path_angle_deg", "heading_deg", "mach", "dynamic_pressure_pa",
      "drag_n",   "thrust_n",     "phase"};
  return columns;
}

CsvTable trajectory_table(const std::vector<TrajectoryRow>& rows) {
  CsvTable t(trajectory_columns());
  for (const auto& r : rows) {
    t.add(r.t_s).add(r.x_m).add(r.y_m).add(r.z_m).add(r.vx_mps).add(r.vy_mps).add(r.vz_mps);
    t.add(r.mass_kg).add(r.altitude_m).add(r.latitude_deg).add(r.longitude_deg);
    t.add(r.ground_speed_mps).add(r.flight_path_angle_deg).add(r.heading_deg).add(r.mach);
    t.add(r.dynamic_pressure_pa).add(r.drag_n).add(r.thrust_n).add(std::string_view(r.phase));
    t.end_row();
  }
  return t;
}

CsvTable events_table(const std::vector<EventRow>& rows) {
  CsvTable t({"t_s", "event", "detail"});
  for (const auto& r : rows) {
    t.add(r.t_s).add(std::string_view(r.event)).add(std::string_view(r.detail));
    t.end_row();
  }
  return t;
}

CsvTable parameters_table(const std::vector<ParameterRow>& rows) {
  CsvTable t({"name", "value", "lower", "upper", "unit", "active"});
  for (const auto& r : rows) {
    t.add(std::string_view(r.name)).add(r.value).add(r.lower).add(r.upper);
    t.add(std::string_view(r.unit)).add(r.active ? "true" : "false");
    t.end_row();
  }
  return t;
}

CsvTable mbh_log_table(const std::vector<optimise::MbhLogRow>& rows) {
  CsvTable t({"hop", "chain", "start_objective", "local_objective", "constraint_violation",
              "feasible", "improved", "best_objective", "local_evaluations", "wall_s"});
  for (const auto& r : rows) {
    t.add(static_cast<long long>(r.hop)).add(static_cast<long long>(r.chain)).add(r.start_objective).add(r.local_objective);
    t.add(r.constraint_violation).add(r.feasible ? "true" : "false");
    t.add(r.improved ? "true" : "false").add(r.best_objective).add(static_cast<long long>(r.local_evaluations)).add(r.wall_s);
    t.end_row();
  }
  return t;
}

CsvTable cpu_times_table(const std::vector<CpuTimeRow>& rows) {
  CsvTable t({"integrator", "order", "tolerance", "step_s", "repeats", "cpu_s_median", "cpu_s_min",
              "steps", "rhs_evaluations", "position_error_m", "velocity_error_mps", "mass_error_kg"});
  for (const auto& r : rows) {
    t.add(std::string_view(r.integrator)).add(std::string_view(r.order)).add(r.tolerance);
    t.add(r.step_s).add(r.repeats).add(r.cpu_s_median).add(r.cpu_s_min).add(r.steps);
    t.add(r.rhs_evaluations).add(r.position_error_m).add(r.velocity_error_mps).add(r.mass_error_kg);
    t.end_row();
  }
  return t;
}

CsvTable steps_table(const std::vector<StepRow>& rows) {
  CsvTable t({"step", "t_s", "h_s", "step_size_s", "h_max_s", "ended_by", "phase"});
  for (const auto& r : rows) {
    t.add(r.step).add(r.t_s).add(r.h_s).add(r.step_size_s).add(r.h_max_s);
    t.add(std::string_view(r.ended_by)).add(std::string_view(r.phase));
    t.end_row();
  }
  return t;
}

}  // namespace trajopt::output
