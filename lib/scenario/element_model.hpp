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

// One element of group g: thrust, Isp, table and its inert mass.
inline models::Stage element_model(const ElementGroup& g) {
  models::Stage m;
  m.name = g.name;
  m.thrust_n = g.thrust_n;
  m.isp_s = g.isp_s;
  m.inert_mass_kg = g.inert_kg;
  m.table = thrust_table_model(g.thrust_table);
  return m;
}

}  // namespace trajopt::scenario
