#include "scenario/emit.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "core/options.hpp"

namespace trajopt::scenario {

namespace {

// Shortest decimal that parses back to the identical double (std::to_chars), i.e. the same
// round-trip guarantee as %.17g without the noise digits (0.1 stays 0.1).
std::string num(double v) { return core::shortest_number(v); }

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string list(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

std::string angle(const AngleProgram& a) {
  if (a.is_constant()) return num(a.deg[0]);
  return "{t_s: " + list(a.t_s) + ", deg: " + list(a.deg) + "}";
}

class Out {
 public:
  void line(int indent, const std::string& text) {
    s_ << std::string(static_cast<std::size_t>(indent) * 2, ' ') << text << '\n';
  }
  void kv(int indent, const std::string& k, const std::string& v) { line(indent, k + ": " + v); }
  // Every key of a declarative options section, in its rows' order.
  template <class O>
  void options(int indent, const O& x, std::span<const core::Option<O>> rows) {
    bool group_default = true;
    for (const auto& row : rows)
      if (row.flags & core::omit_default_group) group_default &= core::format_value(x, row) == core::format_value(O{}, row);
    for (const auto& row : rows)
      if (!core::omitted(x, row) && !(group_default && (row.flags & core::omit_default_group)))
        kv(indent, std::string(row.key), core::format_value(x, row));
  }
  std::string str() const { return s_.str(); }

 private:
  std::ostringstream s_;
};

// The engine of a stage or element: thrust_n, isp_s, or the vacuum form with the exit area.
void engine(Out& o, int indent, double thrust_n, double isp_s, const std::optional<double>& exit_area_m2) {
  o.kv(indent, exit_area_m2 ? "vacuum_thrust_n" : "thrust_n", num(thrust_n));
  o.kv(indent, exit_area_m2 ? "vacuum_isp_s" : "isp_s", num(isp_s));
  if (exit_area_m2) o.kv(indent, "nozzle_exit_area_m2", num(*exit_area_m2));
}

}  // namespace

std::string to_yaml(const Scenario& s) {
  Out o;
  o.line(0, "# trajopt resolved scenario (includes and --set applied, all defaults written)");
  o.kv(0, "name", quote(s.name));
  o.kv(0, "kind", std::string(to_string(s.kind)));
  o.line(0, "body:");
  o.kv(1, "name", quote(s.body.name));
  o.kv(1, "mu_m3ps2", num(s.body.mu_m3ps2));
  o.kv(1, "radius_m", num(s.body.radius_m));
  o.kv(1, "rotation_rate_radps", num(s.body.rotation_rate_radps));
  o.kv(1, "j2", num(s.body.j2));

  if (s.kind == Kind::ascent) {
    const Atmosphere& a = s.atmosphere;
    o.line(0, "atmosphere:");
    o.kv(1, "model", std::string(to_string(a.model)));
    switch (a.model) {
      case AtmosphereModel::none: break;
      case AtmosphereModel::mars_gram_2005_fit: {
        const auto& m = a.mars_gram_2005_fit;
        o.line(1, "mars_gram_2005_fit:");
        o.line(2, "temperature_sections:");
        for (const auto& t : m.temperature_sections)
          o.line(3, "- {lower_altitude_km: " + num(t.lower_altitude_km) +
                        ", upper_altitude_km: " + num(t.upper_altitude_km) +
                        ", coefficients_k: " + list(t.coefficients_k) + "}");
        o.kv(2, "log_density_coefficients", list(m.log_density_coefficients));
        o.kv(2, "upper_density_scale_height_m", num(m.upper_density_scale_height_m));
        o.kv(2, "upper_temperature_k", num(m.upper_temperature_k));
        break;
      }
      case AtmosphereModel::exponential:
        o.line(1, "exponential:");
        o.kv(2, "surface_density_kgpm3", num(a.exponential.surface_density_kgpm3));
        o.kv(2, "scale_height_m", num(a.exponential.scale_height_m));
        o.kv(2, "reference_altitude_m", num(a.exponential.reference_altitude_m));
        if (a.exponential.temperature_k) o.kv(2, "temperature_k", num(*a.exponential.temperature_k));
        if (a.exponential.reference_pressure_pa) o.kv(2, "reference_pressure_pa", num(*a.exponential.reference_pressure_pa));
        break;
      case AtmosphereModel::table:
        if (!a.table.empty() && a.table.front().pressure_pa) {
          o.line(1, "table:  # [altitude_m, temperature_k, density_kgpm3, pressure_pa]");
          for (const auto& r : a.table)
            o.line(2, "- " + list({r.altitude_m, r.temperature_k, r.density_kgpm3, r.pressure_pa.value_or(0.0)}));
        } else {
          o.line(1, "table:  # [altitude_m, temperature_k, density_kgpm3]");
          for (const auto& r : a.table) o.line(2, "- " + list({r.altitude_m, r.temperature_k, r.density_kgpm3}));
        }
        break;
    }
    o.line(1, "gas:");
    o.kv(2, "adiabatic_index", num(a.gas.adiabatic_index));
    o.kv(2, "molar_mass_kgpmol", num(a.gas.molar_mass_kgpmol));
    o.kv(2, "universal_gas_constant_jpmolk", num(a.gas.universal_gas_constant_jpmolk));

    {
      const Aerodynamics& ae = s.aerodynamics;
      o.line(0, "aerodynamics:");
      o.kv(1, "model", std::string(to_string(ae.model)));
      o.kv(1, "reference_area_m2", num(ae.reference_area_m2));
      if (ae.model == AerodynamicsModel::constant) o.kv(1, "cd", num(ae.cd));
      if (ae.model == AerodynamicsModel::mach_table) {
        o.line(1, "cd_mach:  # [mach, cd]");
        for (const auto& p : ae.cd_mach) o.line(2, "- " + list({p.mach, p.cd}));
      }
    }
    o.line(0, "launch:");
    o.kv(1, "latitude_deg", num(s.launch.latitude_deg));
    o.kv(1, "longitude_deg", num(s.launch.longitude_deg));
    o.kv(1, "altitude_m", num(s.launch.altitude_m));

    const Vehicle& v = s.vehicle;
    o.line(0, "vehicle:");
    // max_payload: the payload is what initial_mass_kg leaves, not a key.
    if (!(s.design && s.design->objective == Objective::max_payload)) o.kv(1, "payload_kg", num(v.payload_kg));
    if (v.initial_mass_kg) o.kv(1, "initial_mass_kg", num(*v.initial_mass_kg));
    o.line(1, "stages:");
    for (std::size_t k = 0; k < v.stages.size(); ++k) {
      const Stage& st = v.stages[k];
      // A separation that follows the burns of a design variable is not a fixed time.
      const bool follows = s.design && std::find(s.design->separation_follows_burns.begin(),
                                                 s.design->separation_follows_burns.end(), k) !=
                                           s.design->separation_follows_burns.end();
      o.line(2, "- name: " + quote(st.name));
      o.kv(3, "inert_kg", num(st.inert_kg));
      if (st.propellant_kg) o.kv(3, "propellant_kg", num(*st.propellant_kg));
      engine(o, 3, st.thrust_n, st.isp_s, st.nozzle_exit_area_m2);
      if (!st.thrust_table.empty()) {
        o.line(3, "thrust_table:  # [time_s, thrust_n, isp_s]");
        for (const auto& p : st.thrust_table) o.line(4, "- " + list({p.time_s, p.thrust_n, p.isp_s}));
      }
      if (st.separation_s && !follows) o.kv(3, "separation_s", num(*st.separation_s));
      if (st.reference_area_m2) o.kv(3, "reference_area_m2", num(*st.reference_area_m2));
      if (st.inert_per_propellant != 0) o.kv(3, "inert_per_propellant", num(st.inert_per_propellant));
      if (!st.element_groups.empty()) {
        o.line(3, "element_groups:");
        for (const auto& g : st.element_groups) {
          o.line(4, "- name: " + quote(g.name));
          o.kv(5, "count", std::to_string(g.count));
          engine(o, 5, g.thrust_n, g.isp_s, g.nozzle_exit_area_m2);
          if (!g.thrust_table.empty()) {
            o.line(5, "thrust_table:  # [time_s, thrust_n, isp_s]");
            for (const auto& p : g.thrust_table) o.line(6, "- " + list({p.time_s, p.thrust_n, p.isp_s}));
          }
          o.kv(5, "propellant_kg", num(g.propellant_kg));
          o.kv(5, "inert_kg", num(g.inert_kg));
          if (g.burn_time_s) o.kv(5, "burn_time_s", num(*g.burn_time_s));
          if (g.after_group) o.kv(5, "after_group", std::to_string(*g.after_group));
          else o.kv(5, "ignition_s", num(g.ignition_s));
        }
      }
    }
    if (!s.burns.empty()) {
      o.line(0, "burns:");
      for (const auto& b : s.burns)
        o.line(1, "- {stage: " + std::to_string(b.stage) + ", start_s: " + num(b.start_s) +
                      ", duration_s: " + num(b.duration_s) + ", throttle: " + num(b.throttle) + "}");
    }
    if (!s.guidance.phases.empty()) {
      o.line(0, "guidance:");
      o.line(1, "phases:");
      for (const auto& p : s.guidance.phases) {
        o.line(2, "- name: " + quote(p.name));
        if (std::isfinite(p.until_s)) o.kv(3, "until_s", num(p.until_s));
        o.kv(3, "steering", std::string(to_string(p.steering)));
        if (p.elevation_deg.used()) o.kv(3, "elevation_deg", angle(p.elevation_deg));
        if (p.azimuth_deg.used()) o.kv(3, "azimuth_deg", angle(p.azimuth_deg));
        if (p.epsilon_deg.used()) o.kv(3, "epsilon_deg", angle(p.epsilon_deg));
        if (p.psi_deg.used()) o.kv(3, "psi_deg", angle(p.psi_deg));
        if (p.steering == Steering::linear_tangent) {
          o.kv(3, "tan_a", num(p.tan_a));
          o.kv(3, "tan_b_per_s", num(p.tan_b_per_s));
        }
      }
    }
    if (!s.ascent_parameters.empty()) {
      o.line(0, "ascent_parameters:");
      for (const auto& p : s.ascent_parameters)
        o.kv(1, std::string(p.name()),
             "{value: " + num(p.value) + ", lower: " + num(p.lower) + ", upper: " + num(p.upper) +
                 ", active: " + (p.active ? "true" : "false") + ", unit: " + quote(std::string(p.unit())) +
                 ", scale: " + num(p.scale) + "}");
    }
    if (s.target && s.target->elements) {
      const ElementsTarget& e = *s.target->elements;
      o.line(0, "target:");
      o.line(1, "elements:");
      auto one = [&](const char* k, const std::optional<ElementTarget>& x) {
        if (x) o.kv(2, k, "{value: " + num(x->value) + ", tolerance: " + num(x->tolerance) + "}");
      };
      one("semi_major_axis_m", e.semi_major_axis_m);
      one("eccentricity", e.eccentricity);
      one("inclination_deg", e.inclination_deg);
      one("raan_deg", e.raan_deg);
      one("arg_periapsis_deg", e.arg_periapsis_deg);
    } else if (s.target) {
      const Target& t = *s.target;
      o.line(0, "target:");
      o.kv(1, "periapsis_altitude_m", num(t.periapsis_altitude_m));
      o.kv(1, "apoapsis_altitude_m", num(t.apoapsis_altitude_m));
      o.kv(1, "inclination_deg", num(t.inclination_deg));
      o.kv(1, "inclination_tolerance_deg", num(t.inclination_tolerance_deg));
      o.kv(1, "max_launch_angle_from_vertical_deg", num(t.max_launch_angle_from_vertical_deg));
    }
    if (s.target) {  // path limits, beside either kind of target
      const Target& t = *s.target;
      if (t.max_dynamic_pressure_pa) o.kv(1, "max_dynamic_pressure_pa", num(*t.max_dynamic_pressure_pa));
      if (t.max_acceleration_mps2) o.kv(1, "max_acceleration_mps2", num(*t.max_acceleration_mps2));
      if (t.min_altitude_m) o.kv(1, "min_altitude_m", num(*t.min_altitude_m));
    }
  }

  if (s.design) {
    o.line(0, "design:");
    o.kv(1, "objective", std::string(to_string(s.design->objective)));
    o.line(1, "variables:");
    for (const auto& x : s.design->variables)
      o.line(2, "- {name: " + quote(x.name) + ", bind: " + binding_key(x.target) + ", value: " + num(x.value) +
                    ", lower: " + num(x.lower) + ", upper: " + num(x.upper) + ", scale: " + num(x.scale) + "}");
  }

  const Propagation& p = s.propagation;
  o.line(0, "propagation:");
  o.kv(1, "stop_at", std::string(to_string(p.stop_at)));
  if (s.kind != Kind::kepler && p.stop_at == StopAt::time) o.kv(1, "end_time_s", num(p.end_time_s));
  o.kv(1, "max_time_s", num(p.max_time_s));
  if (s.kind == Kind::falling_body) {
    o.line(1, "falling_body:");
    o.kv(2, "g_mps2", num(p.falling_body.g_mps2));
    o.kv(2, "initial_height_m", num(p.falling_body.initial_height_m));
    o.kv(2, "initial_velocity_mps", num(p.falling_body.initial_velocity_mps));
  }
  if (s.kind == Kind::kepler) {
    const KeplerOrbit& k = p.kepler;
    o.line(1, "kepler:  # end_time_s = periods x Keplerian period = " + num(p.end_time_s));
    o.kv(2, "periapsis_altitude_m", num(k.periapsis_altitude_m));
    o.kv(2, "apoapsis_altitude_m", num(k.apoapsis_altitude_m));
    o.kv(2, "inclination_deg", num(k.inclination_deg));
    o.kv(2, "raan_deg", num(k.raan_deg));
    o.kv(2, "arg_periapsis_deg", num(k.arg_periapsis_deg));
    o.kv(2, "true_anomaly_deg", num(k.true_anomaly_deg));
    o.kv(2, "periods", num(k.periods));
  }

  if (s.kind == Kind::lowthrust) {
    const LowThrust& l = p.lowthrust;
    o.line(1, "lowthrust:");
    o.kv(2, "state", std::string(to_string(l.state)));
    o.kv(2, "gravity", l.gravity ? "true" : "false");
    if (l.from_orbit) {
      o.line(2, "initial_orbit:");
      o.kv(3, "semi_major_axis_m", num(l.semi_major_axis_m));
      o.kv(3, "eccentricity", num(l.eccentricity));
      o.kv(3, "inclination_deg", num(l.inclination_deg));
      o.kv(3, "raan_deg", num(l.raan_deg));
      o.kv(3, "arg_periapsis_deg", num(l.arg_periapsis_deg));
      o.kv(3, "true_anomaly_deg", num(l.true_anomaly_deg));
    } else {
      o.line(2, "initial_state:");
      o.kv(3, "position_m", list({l.position_m[0], l.position_m[1], l.position_m[2]}));
      o.kv(3, "velocity_mps", list({l.velocity_mps[0], l.velocity_mps[1], l.velocity_mps[2]}));
    }
    o.line(2, "spacecraft:");
    o.kv(3, "initial_mass_kg", num(l.initial_mass_kg));
    o.kv(3, "isp_s", num(l.isp_s));
    o.kv(3, "constant_mass", l.constant_mass ? "true" : "false");
    o.line(2, "thrust:");
    o.kv(3, "law", std::string(to_string(l.thrust_law)));
    if (l.thrust_law == ThrustLaw::constant) {
      o.kv(3, "tangential_n", num(l.tangential_n));
      o.kv(3, "normal_n", num(l.normal_n));
      o.kv(3, "binormal_n", num(l.binormal_n));
    }
    if (l.thrust_law == ThrustLaw::table) {
      o.line(3, "table:  # [time_s, tangential_n, normal_n, binormal_n]");
      for (const auto& r : l.thrust_table)
        o.line(4, "- " + list({r.time_s, r.tangential_n, r.normal_n, r.binormal_n}));
    }
  }

  o.line(0, "integrator:");
  o.options<IntegratorOptions>(1, s.integrator, integrators::integrator_options);

  o.line(0, "optimiser:");
  o.options<Optimiser>(1, s.optimiser, optimiser_options);

  o.line(0, "output:");
  o.options<Output>(1, s.output, output_options);
  return o.str();
}

}  // namespace trajopt::scenario
