#pragma once
// Physical constants and unit conversions. Mars values are those of the Petrovic-T author's code
// (docs/model.md §3), the defaults of configs/mars.yaml.
namespace trajopt::constants {

inline constexpr double pi = 3.14159265358979323846;
inline constexpr double deg = pi / 180.0;          // multiply degrees by this to get radians
inline constexpr double two_pi = 2.0 * pi;
inline constexpr double g0 = 9.80665;              // standard gravity [m/s^2], rocket equation
inline constexpr double universal_gas_constant = 8.3144598;  // [J/(mol K)] (docs/model.md §4.5)
inline constexpr double speed_of_light = 299792458.0;  // [m/s]: no trajectory state moves faster

namespace mars {
inline constexpr double mu = 4.2828314e13;         // [m^3/s^2]
inline constexpr double reference_radius = 3396.0e3;  // MOLA reference sphere [m]
inline constexpr double rotation_rate = 7.088e-5;  // [rad/s] about +z
inline constexpr double j2 = 1960.45e-6;           // Petrovic-LS §3.2 (optional)
inline constexpr double molar_mass = 0.04334;      // CO2 atmosphere [kg/mol]
inline constexpr double adiabatic_index = 1.35;
// R* = R/M_a = 191.842635 J/(kg K) (docs/model.md §4.5)
inline constexpr double specific_gas_constant = universal_gas_constant / molar_mass;
}  // namespace mars

}  // namespace trajopt::constants
