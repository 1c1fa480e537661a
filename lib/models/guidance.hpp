#pragma once
// Guidance: steering laws giving the unit thrust direction in frame I (docs/model.md §7).
//
//   vertical               thrust along Up = r/|r| (vertical rise; safe at V_G = 0)
//   angles                 elevation θ above the local horizontal and azimuth ψ clockwise from
//                          north in the local NEU frame: û = cosθ (cosψ N + sinψ E) + sinθ U
//   along_ground_velocity  gravity turn, û = V_G/|V_G| (undefined at V_G = 0: the phase
//                          sequence must put a vertical or angles phase first — the ODE's
//                          configuration check enforces it)
//   gimbal                 the gimbal angles ε_T, ψ_T relative to the body frame along V_G
//                          (Petrovic-T eqs. 6.25/6.27 with erratum PT-E4): x_B = V̂_G,
//                          y_B ∝ V_G × r, z_B = x_B × y_B (down at γ_G = 0), and the thrust in B
//                          (cψ cε, sψ cε, −sε).
//   linear_tangent         tan θ = a + b (t − t_start) with θ above the local horizontal and the
//                          azimuth ψ of `angles`: û = (cosψ N + sinψ E + tanθ U)/sqrt(1 + tan²θ)
//                          (no arctangent: the direction is algebraic in tan θ; docs/model.md §7)
//
// Angles are programmes in absolute time (seconds since lift-off): constant with one node,
// piecewise linear between nodes, constant before the first and after the last node. Each node
// is a time event; the active segment is part of the ODE's Mode.
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/constants.hpp"
#include "core/frames.hpp"
#include "core/vec3.hpp"

namespace trajopt::models {

enum class SteeringLaw { vertical, angles, along_ground_velocity, gimbal, linear_tangent };

struct AngleProgram {
  std::vector<double> time_s;     // nodes, strictly increasing (one node = constant)
  std::vector<double> angle_deg;  // values at the nodes

  static AngleProgram constant(double deg) { return {{0.0}, {deg}}; }

  void validate(const std::string& what) const {
    if (time_s.empty() || time_s.size() != angle_deg.size())
      throw std::invalid_argument(what + ": angle programme needs matching, non-empty time and angle lists");
    for (std::size_t i = 1; i < time_s.size(); ++i)
      if (!(time_s[i] > time_s[i - 1])) throw std::invalid_argument(what + ": angle programme times must increase strictly");
  }
  // Segment: 0 before node 0; k ∈ [1, n−1] between nodes k−1 and k; n after the last node.
  int segment_at(double t) const {
    int k = 0;
    while (k < static_cast<int>(time_s.size()) && t >= time_s[k]) ++k;
    return k;
  }
  template <class S>
  S value_rad(const S& t, int seg) const {
    const int n = static_cast<int>(time_s.size());
    if (seg <= 0) return S(angle_deg.front() * constants::deg);
    if (seg >= n) return S(angle_deg.back() * constants::deg);
    const double slope = (angle_deg[seg] - angle_deg[seg - 1]) / (time_s[seg] - time_s[seg - 1]) * constants::deg;
    return angle_deg[seg - 1] * constants::deg + slope * (t - time_s[seg - 1]);
  }
};

struct GuidancePhase {
  std::string name;
  double start_s = 0;  // the phase lasts until the next phase's start (the last one forever)
  SteeringLaw law = SteeringLaw::vertical;
  AngleProgram elevation = AngleProgram::constant(90.0);  // angles: θ; gimbal: ε_T
  AngleProgram azimuth = AngleProgram::constant(0.0);     // angles: ψ; gimbal: ψ_T
  std::optional<double> thrust_n;  // replaces the burning stage's thrust in this phase (T_T1, T_T2)
  double tan_a = 0;  // linear_tangent: tan θ = tan_a + tan_b_per_s (t − start_s)
  double tan_b_per_s = 0;
};

template <class S>
Vec3<S> thrust_direction_vertical(const Vec3<S>& r) {
  return r / norm(r);
}

template <class S>
Vec3<S> thrust_direction_angles(const Vec3<S>& r, const S& elevation_rad, const S& azimuth_rad) {
  const auto f = frames::local_neu(r);
  const S ce = sm::cos(elevation_rad);
  return f.north * (ce * sm::cos(azimuth_rad)) + f.east * (ce * sm::sin(azimuth_rad)) + f.up * sm::sin(elevation_rad);
}

// û of the linear-tangent law for tan θ = tan_elevation (any real) and azimuth ψ.
template <class S>
Vec3<S> thrust_direction_linear_tangent(const Vec3<S>& r, const S& tan_elevation, const S& azimuth_rad) {
  const auto f = frames::local_neu(r);
  const Vec3<S> u = f.north * sm::cos(azimuth_rad) + f.east * sm::sin(azimuth_rad) + f.up * tan_elevation;
  return u / sm::sqrt(1.0 + tan_elevation * tan_elevation);
}

template <class S>
Vec3<S> thrust_direction_along(const Vec3<S>& ground_velocity, const S& ground_speed) {
  return ground_velocity / ground_speed;
}

template <class S>
struct BodyFrame {
  Vec3<S> x, y, z;
};
// Body frame of Petrovic-T case 2 with erratum PT-E4 (docs/model.md §12): y_B ∝ V_G × r (not r × V_G).
template <class S>
BodyFrame<S> body_frame(const Vec3<S>& r, const Vec3<S>& ground_velocity, const S& ground_speed) {
  const Vec3<S> xb = ground_velocity / ground_speed;
  const Vec3<S> c = cross(ground_velocity, r);
  const Vec3<S> yb = c / norm(c);
  return {xb, yb, cross(xb, yb)};
}

template <class S>
Vec3<S> thrust_direction_gimbal(const Vec3<S>& r, const Vec3<S>& ground_velocity, const S& ground_speed,
                                const S& epsilon_rad, const S& psi_rad) {
  const auto b = body_frame(r, ground_velocity, ground_speed);
  const S ce = sm::cos(epsilon_rad);
  // T_BP (1, 0, 0)ᵀ = (cψ cε, sψ cε, −sε) (Petrovic-T eqs. 6.25, 6.27).
  return b.x * (sm::cos(psi_rad) * ce) + b.y * (sm::sin(psi_rad) * ce) - b.z * sm::sin(epsilon_rad);
}

}  // namespace trajopt::models
