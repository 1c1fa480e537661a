#pragma once
// The typed, validated scenario: plain structs, every default applied (see SCHEMA.md).
// Produced only by load_scenario() (load.hpp); printed back by to_yaml() (emit.hpp).
// Units are SI unless the field name says otherwise (_deg, _km).
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>
#include <string>
#include <vector>

#include "integrators/stepper.hpp"
#include "scenario/ascent_parameters.hpp"
#include "scenario/design.hpp"
#include "scenario/optimiser_options.hpp"
#include "scenario/output_options.hpp"

namespace trajopt::scenario {

inline constexpr double unbounded = std::numeric_limits<double>::infinity();

enum class Kind { ascent, falling_body, kepler, lowthrust };

struct Body {
  std::string name = "mars";
  double mu_m3ps2 = 4.2828314e13;
  double radius_m = 3396.0e3;           // reference sphere, altitude h = |r| − R
  double rotation_rate_radps = 7.088e-5;  // about +z
  double j2 = 0.0;
  friend bool operator==(const Body&, const Body&) = default;
};

// T(h) = Σ coefficients_k[i] · h_km^i on [lower_altitude_km, upper_altitude_km).
struct TemperatureSection {
  double lower_altitude_km = 0;
  double upper_altitude_km = 0;
  std::vector<double> coefficients_k;
  friend bool operator==(const TemperatureSection&, const TemperatureSection&) = default;
};

// Petrovic-T §7.2.1 fit (docs/model.md §4.1): ln ρ(h) = Σ log_density_coefficients[i] · h_km^i, h in km MOLA, valid up
// to the top of the last temperature section; above it ρ = ρ(top)·exp(−(h − top)/H), T = const.
struct MarsGramFit {
  std::vector<TemperatureSection> temperature_sections;
  std::vector<double> log_density_coefficients;
  double upper_density_scale_height_m = 25.0e3;
  double upper_temperature_k = 136.5;
  double top_altitude_km() const {
    return temperature_sections.empty() ? 0.0 : temperature_sections.back().upper_altitude_km;
  }
  friend bool operator==(const MarsGramFit&, const MarsGramFit&) = default;
};

// ρ = surface_density · exp(−(h − reference_altitude)/scale_height), T constant.
struct ExponentialAtmosphere {
  double surface_density_kgpm3 = 0;
  double scale_height_m = 0;
  double reference_altitude_m = 0;
  std::optional<double> temperature_k;  // absent: no speed of sound (Mach undefined)
  // Pressure at the reference altitude; absent: hydrostatic ρ0 g H (docs/model.md §4.6).
  std::optional<double> reference_pressure_pa;
  friend bool operator==(const ExponentialAtmosphere&, const ExponentialAtmosphere&) = default;
};

struct AtmosphereRow {
  double altitude_m = 0;
  double temperature_k = 0;
  double density_kgpm3 = 0;
  std::optional<double> pressure_pa;  // the optional fourth column (all rows or none)
  friend bool operator==(const AtmosphereRow&, const AtmosphereRow&) = default;
};

struct Gas {
  double adiabatic_index = 1.35;
  double molar_mass_kgpmol = 0.04334;
  double universal_gas_constant_jpmolk = 8.3144598;
  friend bool operator==(const Gas&, const Gas&) = default;
};

enum class AtmosphereModel { none, mars_gram_2005_fit, exponential, table };

struct Atmosphere {
  AtmosphereModel model = AtmosphereModel::none;
  MarsGramFit mars_gram_2005_fit;       // filled iff model == mars_gram_2005_fit
  ExponentialAtmosphere exponential;    // filled iff model == exponential
  std::vector<AtmosphereRow> table;     // filled iff model == table (altitude strictly increasing)
  Gas gas;
  friend bool operator==(const Atmosphere&, const Atmosphere&) = default;
};

struct CdPoint {
  double mach = 0;
  double cd = 0;
  friend bool operator==(const CdPoint&, const CdPoint&) = default;
};

enum class AerodynamicsModel { none, constant, mach_table };

struct Aerodynamics {
  AerodynamicsModel model = AerodynamicsModel::none;  // none: no drag
  double reference_area_m2 = 0;
  double cd = 0;                 // model constant
  std::vector<CdPoint> cd_mach;  // model mach_table: piecewise linear, constant outside
  friend bool operator==(const Aerodynamics&, const Aerodynamics&) = default;
};

struct Launch {
  double latitude_deg = 0;
  double longitude_deg = 0;
  double altitude_m = 0;
  friend bool operator==(const Launch&, const Launch&) = default;
};

struct ThrustPoint {
  double time_s = 0;  // since ignition of the stage
  double thrust_n = 0;
  double isp_s = 0;   // the stage isp_s when the table has only two columns
  friend bool operator==(const ThrustPoint&, const ThrustPoint&) = default;
};

// Parallel elements of a stage (strap-on boosters): `count` identical elements ignited together,
// each with its own propellant, burning until burn_time_s or until dry, then jettisoned.
struct ElementGroup {
  std::string name;
  int count = 1;
  double thrust_n = 0;                    // per element
  double isp_s = 0;
  std::vector<ThrustPoint> thrust_table;  // per element; empty: constant thrust_n, isp_s
  // Vacuum form (keys vacuum_thrust_n, vacuum_isp_s): thrust_n, isp_s are vacuum values and the
  // delivered thrust is thrust_n − p(h)·A_e (docs/model.md §6).
  std::optional<double> nozzle_exit_area_m2;
  double propellant_kg = 0;               // loaded per element
  double inert_kg = 0;                    // per element, jettisoned at the group's burnout
  std::optional<double> burn_time_s;      // absent: until the element runs dry
  double ignition_s = 0;                  // after the stage's ignition (unless after_group)
  std::optional<int> after_group;         // 1-based group of the same stage: ignite at its burnout
  friend bool operator==(const ElementGroup&, const ElementGroup&) = default;
};

struct Stage {
  std::string name;
  double inert_kg = 0;                  // dropped at separation (except the last stage)
  double inert_per_propellant = 0;      // inert = inert_kg + inert_per_propellant × loaded propellant
  std::optional<double> propellant_kg;  // absent: loaded propellant follows from the burns
  double thrust_n = 0;                  // constant thrust (seed: pressure-regulated); vacuum form: T_vac
  double isp_s = 0;
  std::vector<ThrustPoint> thrust_table;  // empty: constant thrust_n, isp_s
  std::optional<double> nozzle_exit_area_m2;  // vacuum form, as for ElementGroup
  // Absent: end of the stage's last burn (if it has burns in `burns`), otherwise decided by
  // the ascent problem (end of t_1 / t_2). Never applies to the last stage.
  std::optional<double> separation_s;
  // Drag reference area while this is the lowest stage attached; absent: aerodynamics'.
  std::optional<double> reference_area_m2;
  std::vector<ElementGroup> element_groups;  // ignite relative to the stage's first burn
  // Inert mass with `propellant_kg` loaded: inert_kg + inert_per_propellant · propellant_kg.
  double inert_with(double propellant_kg) const { return inert_kg + inert_per_propellant * propellant_kg; }
  friend bool operator==(const Stage&, const Stage&) = default;
};

struct Vehicle {
  double payload_kg = 0;
  std::optional<double> initial_mass_kg;  // override of payload + Σ(inert + propellant)
  std::vector<Stage> stages;
  friend bool operator==(const Vehicle&, const Vehicle&) = default;
};

struct Burn {
  int stage = 1;  // 1-based index into vehicle.stages
  double start_s = 0;
  double duration_s = 0;
  double throttle = 1.0;
  friend bool operator==(const Burn&, const Burn&) = default;
};

// Constant angle: t_s empty, deg = {value}. Program: piecewise linear through (t_s[i], deg[i]),
// constant outside; t_s strictly increasing. Empty deg: not used by the phase's steering.
struct AngleProgram {
  std::vector<double> t_s;
  std::vector<double> deg;
  bool is_constant() const { return t_s.empty() && deg.size() == 1; }
  bool used() const { return !deg.empty(); }
  friend bool operator==(const AngleProgram&, const AngleProgram&) = default;
};

enum class Steering { vertical, angles, along_ground_velocity, gimbal, linear_tangent };

struct Phase {
  std::string name;
  double until_s = unbounded;  // phase ends at this time (the last phase may be unbounded)
  Steering steering = Steering::vertical;
  AngleProgram elevation_deg;  // angles: above local horizontal
  AngleProgram azimuth_deg;    // angles, linear_tangent: clockwise from north
  // linear_tangent: tan(elevation above the local horizontal) = tan_a + tan_b_per_s (t − start),
  // start = the phase's start (the previous phase's until_s, 0 for the first).
  double tan_a = 0;
  double tan_b_per_s = 0;
  AngleProgram epsilon_deg;    // gimbal: seed ε_T relative to V_G
  AngleProgram psi_deg;        // gimbal: seed ψ_T relative to V_G
  friend bool operator==(const Phase&, const Phase&) = default;
};

struct Guidance {
  std::vector<Phase> phases;
  friend bool operator==(const Guidance&, const Guidance&) = default;
};

// One orbital element to reach within ± tolerance (angles in degrees, compared modulo 360).
struct ElementTarget {
  double value = 0;
  double tolerance = 0;
  friend bool operator==(const ElementTarget&, const ElementTarget&) = default;
};

// Program mode's target: any subset of the Kepler elements of the final state (frame I).
struct ElementsTarget {
  std::optional<ElementTarget> semi_major_axis_m;
  std::optional<ElementTarget> eccentricity;
  std::optional<ElementTarget> inclination_deg;
  std::optional<ElementTarget> raan_deg;
  std::optional<ElementTarget> arg_periapsis_deg;
  friend bool operator==(const ElementsTarget&, const ElementsTarget&) = default;
};

struct Target {
  // Program mode: the elements at the end of the propagation (the other fields are unused).
  std::optional<ElementsTarget> elements;
  double periapsis_altitude_m = 0;
  double apoapsis_altitude_m = 0;
  double inclination_deg = 0;
  double inclination_tolerance_deg = 0.2;
  double max_launch_angle_from_vertical_deg = 90;
  // Path limits (both modes; absent: unconstrained), on extrema located on the solution
  // (docs/formulation.md §10): dynamic pressure, sensed (non-gravitational) acceleration, and
  // the altitude from the end of the vertical rise on.
  std::optional<double> max_dynamic_pressure_pa;
  std::optional<double> max_acceleration_mps2;
  std::optional<double> min_altitude_m;
  friend bool operator==(const Target&, const Target&) = default;
};

// cutoff: at the end of the last burn (start_s + duration_s of the last entry of `burns`).
enum class StopAt { time, apoapsis, insertion, cutoff };

struct KeplerOrbit {
  double periapsis_altitude_m = 0;
  double apoapsis_altitude_m = 0;
  double inclination_deg = 0;
  double raan_deg = 0;
  double arg_periapsis_deg = 0;
  double true_anomaly_deg = 0;
  double periods = 1;
  friend bool operator==(const KeplerOrbit&, const KeplerOrbit&) = default;
};

struct FallingBody {
  double g_mps2 = 9.81;  // constant, downwards
  double initial_height_m = 0;
  double initial_velocity_mps = 0;  // positive up
  friend bool operator==(const FallingBody&, const FallingBody&) = default;
};

// kind lowthrust (docs/model.md §10.3): heliocentric / any-body low-thrust propagation.
enum class StateRepresentation { usm7, cartesian };
enum class ThrustLaw { none, constant, table };

// One row of a velocity-frame thrust table [N] (VandenBroeck Table 5.1): tangential (along v),
// normal (in-plane, toward the concave side), binormal (along +h).
struct VfThrustRow {
  double time_s = 0;
  double tangential_n = 0;
  double normal_n = 0;
  double binormal_n = 0;
  friend bool operator==(const VfThrustRow&, const VfThrustRow&) = default;
};

struct LowThrust {
  StateRepresentation state = StateRepresentation::usm7;
  bool gravity = true;  // false: thrust only (cartesian only)
  // Initial state: Kepler elements (from_orbit) or a Cartesian state in the inertial frame.
  bool from_orbit = true;
  double semi_major_axis_m = 0;
  double eccentricity = 0;
  double inclination_deg = 0;
  double raan_deg = 0;
  double arg_periapsis_deg = 0;
  double true_anomaly_deg = 0;
  std::array<double, 3> position_m{};
  std::array<double, 3> velocity_mps{};
  double initial_mass_kg = 0;
  double isp_s = 0;
  bool constant_mass = false;  // ṁ = 0 (VandenBroeck Table 6.1 test)
  ThrustLaw thrust_law = ThrustLaw::none;
  double tangential_n = 0, normal_n = 0, binormal_n = 0;  // law constant
  std::vector<VfThrustRow> thrust_table;                   // law table (natural cubic splines)
  friend bool operator==(const LowThrust&, const LowThrust&) = default;
};

struct Propagation {
  // kind ascent/falling_body: the end time for stop_at time (required then);
  // kind kepler: computed here as periods × Keplerian period of `kepler`.
  double end_time_s = 0;
  StopAt stop_at = StopAt::time;
  double max_time_s = 7200;  // hard limit for event-terminated propagations
  FallingBody falling_body;  // kind falling_body
  KeplerOrbit kepler;        // kind kepler
  LowThrust lowthrust;       // kind lowthrust
  friend bool operator==(const Propagation&, const Propagation&) = default;
};

// The integrator section is the integrators' own options struct (defaults, ranges, schema rows).
using integrators::IntegratorOptions;
using integrators::Method;
using Integrator = IntegratorOptions;
using TsiStepRule = integrators::StepSizeRule;
using TsiStepCheck = integrators::StepCheck;

struct Scenario {
  std::string name;
  Kind kind = Kind::ascent;
  Body body;
  Atmosphere atmosphere;        // ascent only (model none otherwise)
  Aerodynamics aerodynamics;    // ascent only
  Launch launch;                // ascent only
  Vehicle vehicle;              // ascent only
  std::vector<Burn> burns;      // ascent, explicit mode (empty in parameter mode)
  Guidance guidance;            // ascent, explicit mode (empty in parameter mode)
  std::vector<Parameter> ascent_parameters;  // ascent, parameter mode: one per AscentParameter, in its order
  std::optional<Target> target;              // required in parameter mode
  std::optional<Design> design;              // ascent, explicit mode: program mode (design.hpp)
  Propagation propagation;
  Integrator integrator;
  Optimiser optimiser;
  Output output;

  // Explicit mode: burns + guidance.phases given; parameter mode: the phase structure of
  // docs/formulation.md §1, driven by ascent_parameters.
  bool parameter_mode() const { return !ascent_parameters.empty(); }
  // Program mode: explicit mode with design variables (what `run` optimises there).
  bool program_mode() const { return design.has_value(); }
  // nullptr outside parameter mode.
  const Parameter* parameter(AscentParameter p) const {
    return index(p) < ascent_parameters.size() ? &ascent_parameters[index(p)] : nullptr;
  }
  friend bool operator==(const Scenario&, const Scenario&) = default;
};

std::string_view to_string(Kind);
std::string_view to_string(AtmosphereModel);
std::string_view to_string(AerodynamicsModel);
std::string_view to_string(Steering);
std::string_view to_string(StopAt);
using integrators::to_string;
std::string_view to_string(StateRepresentation);
std::string_view to_string(ThrustLaw);

}  // namespace trajopt::scenario
