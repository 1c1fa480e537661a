#pragma once
// One trajectory.csv row per system kind: the raw state plus derived columns.
#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "core/constants.hpp"
#include "core/elements.hpp"
#include "core/frames.hpp"
#include "ode/ascent.hpp"
#include "ode/falling_body.hpp"
#include "ode/lowthrust.hpp"
#include "ode/two_body.hpp"
#include "output/result_tables.hpp"

namespace trajopt::mission {

namespace detail {
template <class X>
output::TrajectoryRow state_columns(double t, const X& x) {
  output::TrajectoryRow r;
  r.t_s = t;
  r.x_m = x[0];
  r.y_m = x[1];
  r.z_m = x[2];
  r.vx_mps = x[3];
  r.vy_mps = x[4];
  r.vz_mps = x[5];
  return r;
}
}  // namespace detail

inline output::TrajectoryRow trajectory_row(const ode::AscentSystem& sys, double t,
                                            const Eigen::Matrix<double, 7, 1>& x,
                                            const ode::AscentMode& m) {
  auto r = detail::state_columns(t, x);
  r.mass_kg = x[6];
  const auto d = sys.diagnose(t, x.data(), m);
  r.altitude_m = d.altitude_m;
  r.latitude_deg = d.latitude_deg;
  r.longitude_deg = d.longitude_deg;
  r.ground_speed_mps = d.ground_speed_mps;
  r.flight_path_angle_deg = d.flight_path_angle_deg;
  r.heading_deg = d.heading_deg;
  r.mach = d.mach;
  r.dynamic_pressure_pa = d.dynamic_pressure_pa;
  r.drag_n = d.drag_n;
  r.thrust_n = d.thrust_n;
  r.phase = std::string(d.phase);
  return r;
}

// Flat-ground falling body: altitude is z, the body frame is the local one (no rotation).
inline output::TrajectoryRow trajectory_row(const ode::FallingBodySystem&, double t,
                                            const Eigen::Matrix<double, 6, 1>& x,
                                            const ode::FallingBodySystem::Mode&) {
  auto r = detail::state_columns(t, x);
  r.mass_kg = std::numeric_limits<double>::quiet_NaN();  // point mass without a mass state
  r.altitude_m = x[2];
  r.ground_speed_mps = std::sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5]);
  const double horizontal = std::hypot(x[3], x[4]);
  r.flight_path_angle_deg = r.ground_speed_mps > 0 ? std::atan2(x[5], horizontal) / constants::deg : 0.0;
  r.heading_deg = horizontal > 0 ? std::atan2(x[4], x[3]) / constants::deg : 0.0;
  r.phase = "free_fall";
  return r;
}

// Two-body orbit about the scenario body; inertial flight-path angle and heading (no rotation).
inline output::TrajectoryRow trajectory_row(const ode::TwoBodySystem& sys, double t,
                                            const Eigen::Matrix<double, 6, 1>& x,
                                            const ode::TwoBodySystem::Mode&) {
  auto r = detail::state_columns(t, x);
  r.mass_kg = std::numeric_limits<double>::quiet_NaN();
  const Vec3<double> p{x[0], x[1], x[2]}, v{x[3], x[4], x[5]};
  const auto sp = frames::spherical_from_cartesian(p, sys.config().gravity.reference_radius_m);
  r.altitude_m = sp.altitude_m;
  r.latitude_deg = sp.latitude_rad / constants::deg;
  r.longitude_deg = sp.longitude_rad / constants::deg;
  r.ground_speed_mps = norm(v);
  r.flight_path_angle_deg = elements::flight_path_angle(p, v) / constants::deg;
  r.heading_deg = elements::heading(p, v) / constants::deg;
  r.phase = "orbit";
  return r;
}

// Low-thrust (docs/model.md §10.3): Cartesian state (converted from USM7 where that is the
// representation), altitude above the body's reference sphere, inertial flight-path angle and
// heading, thrust_n = |F(t)| of the interpolated velocity-frame thrust. The USM7 elements are
// not columns of trajectory.csv (output::TrajectoryRow has no place for them).
namespace detail {
template <class Sys, class X>
output::TrajectoryRow lowthrust_row(const Sys& sys, double t, const X& x,
                                    const ode::LowThrustMode& m) {
  const auto c = sys.cartesian(x.data());
  output::TrajectoryRow r;
  r.t_s = t;
  r.x_m = c.r.x;
  r.y_m = c.r.y;
  r.z_m = c.r.z;
  r.vx_mps = c.v.x;
  r.vy_mps = c.v.y;
  r.vz_mps = c.v.z;
  r.mass_kg = x[Sys::N - 1];
  const auto sp = frames::spherical_from_cartesian(c.r, sys.config().body_radius_m);
  r.altitude_m = sp.altitude_m;
  r.latitude_deg = sp.latitude_rad / constants::deg;
  r.longitude_deg = sp.longitude_rad / constants::deg;
  r.ground_speed_mps = norm(c.v);
  r.flight_path_angle_deg = norm(c.r) > 0 ? elements::flight_path_angle(c.r, c.v) / constants::deg : 0.0;
  r.heading_deg = norm(c.r) > 0 ? elements::heading(c.r, c.v) / constants::deg : 0.0;
  r.thrust_n = sys.thrust_n(t, m);
  r.phase = r.thrust_n > 0 ? "thrust" : "coast";
  return r;
}
}  // namespace detail

inline output::TrajectoryRow trajectory_row(const ode::LowThrustCartesianSystem& sys, double t,
                                            const Eigen::Matrix<double, 7, 1>& x, const ode::LowThrustMode& m) {
  return detail::lowthrust_row(sys, t, x, m);
}
inline output::TrajectoryRow trajectory_row(const ode::LowThrustUsmSystem& sys, double t,
                                            const Eigen::Matrix<double, 8, 1>& x, const ode::LowThrustMode& m) {
  return detail::lowthrust_row(sys, t, x, m);
}

}  // namespace trajopt::mission
