#pragma once
// The propulsion model of a scenario element (a stage or one element of an element group):
// used by the loader to check burn times against the propellant, and by the mission layer.
#include "models/propulsion.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::scenario {

inline models::ThrustTable thrust_table_model(const std::vector<ThrustPoint>& rows) {
  models::ThrustTable t;
  for (const auto& p : rows) {
    t.time_s.push_back(p.time_s);
    t.thrust_n.push_back(p.thrust_n);
    t.isp_s.push_back(p.isp_s);
  }
  return t;
}

// An engine (constant thrust, a table, or the vacuum form with its exit area) and its inert mass.
inline models::Stage engine_model(const std::string& name, double thrust_n, double isp_s, double inert_kg,
                                  const std::vector<ThrustPoint>& table, const std::optional<double>& exit_area_m2) {
  models::Stage m;
  m.name = name;
  m.thrust_n = thrust_n;
  m.isp_s = isp_s;
  m.inert_mass_kg = inert_kg;
  m.table = thrust_table_model(table);
  m.nozzle_exit_area_m2 = exit_area_m2.value_or(0.0);
  return m;
}

// One element of group g.
inline models::Stage element_model(const ElementGroup& g) {
  return engine_model(g.name, g.thrust_n, g.isp_s, g.inert_kg, g.thrust_table, g.nozzle_exit_area_m2);
}

// A stage's engine and drag area; its inert mass without a structural share, no loaded
// propellant (the mission layer sets both from the propellant it loads).
inline models::Stage stage_model(const Stage& s) {
  models::Stage m = engine_model(s.name, s.thrust_n, s.isp_s, s.inert_kg, s.thrust_table, s.nozzle_exit_area_m2);
  m.reference_area_m2 = s.reference_area_m2;
  return m;
}

}  // namespace trajopt::scenario
