#pragma once
// The ascent parameters of parameter mode (docs/formulation.md §1) as one typed table: name,
// unit, physical domain, default and meaning. The table drives the loader (keys, defaults, domain
// checks), `check`'s output, parameters.csv (rows written and read) and the "ascent_parameters"
// section of SCHEMA.md (generated, tests/scenario/schema_section_test.cpp). Everywhere else a
// parameter is addressed by AscentParameter, a value vector by index(AscentParameter).
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace trajopt::scenario {

// In seed order (the order of value vectors, parameters.csv and the scenario's list).
enum class AscentParameter : std::size_t { t_v, t_T1, T_T1, eps_T1, psi_T1, t_1, t_c1, t_2, t_T2, eps_T2, T_T2, a, e, i };

// The values a parameter may take, checked on value, lower and upper.
enum class ParameterDomain {
  time,             // >= 0 s
  thrust,           // >= 0 N
  angle,            // any finite value (degrees)
  inclination,      // [0, 180] deg
  eccentricity,     // [0, 1): an elliptic target orbit
  semi_major_axis,  // > body.radius_m
};

// Where the value of a parameter the scenario does not give comes from (it is then fixed).
enum class ParameterDefault {
  required,                // the key must be given
  zero,
  stage1_thrust,           // vehicle.stages.1.thrust_n
  stage2_thrust,           // vehicle.stages.2.thrust_n
  target_semi_major_axis,  // R + (h_p + h_a)/2 of target
  target_eccentricity,     // (r_a − r_p)/(r_a + r_p) of target
  target_inclination,      // target.inclination_deg
};

struct AscentParameterInfo {
  AscentParameter id;
  std::string_view name;
  std::string_view unit;  // s, N, deg, m, 1
  ParameterDomain domain;
  ParameterDefault fallback;
  std::string_view meaning;  // one line, for SCHEMA.md
};

// One row per AscentParameter, in its order.
inline constexpr auto ascent_parameter_table = std::to_array<AscentParameterInfo>({
    {AscentParameter::t_v, "t_v", "s", ParameterDomain::time, ParameterDefault::zero, "vertical-rise duration"},
    {AscentParameter::t_T1, "t_T1", "s", ParameterDomain::time, ParameterDefault::zero,
     "duration of the first thruster control phase"},
    {AscentParameter::T_T1, "T_T1", "N", ParameterDomain::thrust, ParameterDefault::stage1_thrust,
     "thrust during the first control phase"},
    {AscentParameter::eps_T1, "eps_T1", "deg", ParameterDomain::angle, ParameterDefault::zero,
     "elevation gimbal ε_T1 (first control phase)"},
    {AscentParameter::psi_T1, "psi_T1", "deg", ParameterDomain::angle, ParameterDefault::zero,
     "azimuth gimbal ψ_T1 (first control phase)"},
    {AscentParameter::t_1, "t_1", "s", ParameterDomain::time, ParameterDefault::required, "stage-1 burn time"},
    {AscentParameter::t_c1, "t_c1", "s", ParameterDomain::time, ParameterDefault::zero,
     "coast between stage-1 burnout and stage-2 ignition"},
    {AscentParameter::t_2, "t_2", "s", ParameterDomain::time, ParameterDefault::required, "stage-2 burn time"},
    {AscentParameter::t_T2, "t_T2", "s", ParameterDomain::time, ParameterDefault::zero,
     "start of the second control phase after stage-2 ignition"},
    {AscentParameter::eps_T2, "eps_T2", "deg", ParameterDomain::angle, ParameterDefault::zero, "elevation gimbal ε_T2"},
    {AscentParameter::T_T2, "T_T2", "N", ParameterDomain::thrust, ParameterDefault::stage2_thrust,
     "thrust during the second control phase"},
    {AscentParameter::a, "a", "m", ParameterDomain::semi_major_axis, ParameterDefault::target_semi_major_axis,
     "target semi-major axis"},
    {AscentParameter::e, "e", "1", ParameterDomain::eccentricity, ParameterDefault::target_eccentricity,
     "target eccentricity"},
    {AscentParameter::i, "i", "deg", ParameterDomain::inclination, ParameterDefault::target_inclination,
     "target inclination"},
});
inline constexpr std::size_t ascent_parameter_count = ascent_parameter_table.size();

constexpr std::size_t index(AscentParameter p) { return static_cast<std::size_t>(p); }
constexpr const AscentParameterInfo& info(AscentParameter p) { return ascent_parameter_table[index(p)]; }

constexpr bool table_in_enum_order() {
  for (std::size_t k = 0; k < ascent_parameter_count; ++k)
    if (index(ascent_parameter_table[k].id) != k) return false;
  return true;
}
// The k-th row describes AscentParameter k.
static_assert(table_in_enum_order(), "ascent_parameter_table rows must follow the AscentParameter order");

// The parameter of that name; nullopt if there is none.
std::optional<AscentParameter> ascent_parameter_named(std::string_view name);

// The domain as a sentence ("must be >= 0 (a time)"), `radius` naming the body radius in the
// semi-major axis rule (the value in a message, the key in SCHEMA.md); empty for `angle`.
std::string domain_rule(ParameterDomain d, const std::string& radius);
bool in_domain(ParameterDomain d, double x, double body_radius_m);

// SCHEMA.md's table of the parameters (between its "generated" markers).
std::string ascent_parameters_schema_table();

// One ascent parameter as the scenario gives it (every default applied).
struct Parameter {
  AscentParameter id = AscentParameter::t_v;
  double value = 0;
  double lower = 0;
  double upper = 0;
  bool active = false;
  double scale = 1;  // typical magnitude for the optimiser's scaling (> 0)
  std::string_view name() const { return info(id).name; }
  std::string_view unit() const { return info(id).unit; }
  friend bool operator==(const Parameter&, const Parameter&) = default;
};

}  // namespace trajopt::scenario
