#pragma once
// The atmosphere model of a scenario (docs/model.md §4): used by the loader to check engines
// against the ambient pressure on the pad, and by the mission layer to build the ODE.
#include "models/atmosphere.hpp"
#include "scenario/scenario.hpp"

namespace trajopt::scenario {

// The exponential model's pressure at its reference altitude: the given one, else hydrostatic
// for its own density profile, p = ρ0 g H with g = μ/(R + h_ref)² (docs/model.md §4.6).
inline double exponential_reference_pressure_pa(const ExponentialAtmosphere& e, const Body& body) {
  if (e.reference_pressure_pa) return *e.reference_pressure_pa;
  const double r = body.radius_m + e.reference_altitude_m;
  return e.surface_density_kgpm3 * body.mu_m3ps2 / (r * r) * e.scale_height_m;
}

inline models::AtmosphereConfig atmosphere_model(const Atmosphere& a, const Body& body) {
  models::AtmosphereConfig c;
  c.adiabatic_index = a.gas.adiabatic_index;
  c.specific_gas_constant = a.gas.universal_gas_constant_jpmolk / a.gas.molar_mass_kgpmol;
  switch (a.model) {
    case AtmosphereModel::none:
      c.kind = models::AtmosphereKind::none;  // vacuum: ρ = 0, p = 0, no speed of sound
      break;
    case AtmosphereModel::mars_gram_2005_fit: {
      c.kind = models::AtmosphereKind::mars_gram_2005_fit;
      const auto& f = a.mars_gram_2005_fit;
      auto& m = c.fit;
      m.temperature_boundaries_km.clear();
      m.temperature_coefficients.clear();
      for (std::size_t i = 0; i < f.temperature_sections.size(); ++i) {
        if (i > 0) m.temperature_boundaries_km.push_back(f.temperature_sections[i].lower_altitude_km);
        m.temperature_coefficients.push_back(f.temperature_sections[i].coefficients_k);
      }
      m.log_density_coefficients = f.log_density_coefficients;
      m.upper_limit_km = f.top_altitude_km();
      m.scale_height_above_km = f.upper_density_scale_height_m / 1000.0;
      m.temperature_above_k = f.upper_temperature_k;
      break;
    }
    case AtmosphereModel::exponential:
      c.kind = models::AtmosphereKind::exponential;
      c.exponential.density_kgpm3 = a.exponential.surface_density_kgpm3;
      c.exponential.scale_height_m = a.exponential.scale_height_m;
      c.exponential.reference_altitude_m = a.exponential.reference_altitude_m;
      c.exponential.temperature_k = a.exponential.temperature_k.value_or(0.0);  // 0: none
      c.exponential.pressure_pa = exponential_reference_pressure_pa(a.exponential, body);
      break;
    case AtmosphereModel::table:
      c.kind = models::AtmosphereKind::tabulated;
      for (const auto& r : a.table) {
        c.table.altitude_m.push_back(r.altitude_m);
        c.table.temperature_k.push_back(r.temperature_k);
        c.table.density_kgpm3.push_back(r.density_kgpm3);
        if (r.pressure_pa) c.table.pressure_pa.push_back(*r.pressure_pa);
      }
      break;
  }
  return c;
}

}  // namespace trajopt::scenario
