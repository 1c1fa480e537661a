#pragma once
// Central gravity with optional J2 (docs/model.md §3; J2 = 1960.45e-6 of Petrovic-LS §3.2).
#include "core/constants.hpp"
#include "core/vec3.hpp"

namespace trajopt::models {

struct GravityModel {
  double mu = constants::mars::mu;                       // [m^3/s^2]
  double reference_radius_m = constants::mars::reference_radius;  // J2 reference radius
  bool use_j2 = false;
  double j2 = constants::mars::j2;
};

// a = −μ r/|r|³ [+ J2 term about +z]. The J2 flag is configuration, not a branch on S.
template <class S>
Vec3<S> gravity_acceleration(const Vec3<S>& r, const GravityModel& g) {
  const S r2 = squared_norm(r);
  const S rn = sm::sqrt(r2);
  const S inv_r3 = 1.0 / (r2 * rn);
  Vec3<S> a = r * (-g.mu * inv_r3);
  if (g.use_j2) {
    // a_J2 = −(3/2) J2 μ R² / r⁵ · (x(1 − 5z²/r²), y(1 − 5z²/r²), z(3 − 5z²/r²))
    const S zr2 = (r.z * r.z) / r2;
    const S k = (-1.5 * g.j2 * g.mu * g.reference_radius_m * g.reference_radius_m) * inv_r3 / r2;
    const S fxy = k * (1.0 - 5.0 * zr2);
    a += Vec3<S>{r.x * fxy, r.y * fxy, r.z * (k * (3.0 - 5.0 * zr2))};
  }
  return a;
}

// Gravity potential Φ with a = ∇Φ (for energy-conservation tests):
// Φ = μ/r − (J2 μ R²/(2 r³)) (3 z²/r² − 1).
template <class S>
S gravity_potential(const Vec3<S>& r, const GravityModel& g) {
  const S r2 = squared_norm(r);
  const S rn = sm::sqrt(r2);
  S phi = g.mu / rn;
  if (g.use_j2) {
    phi = phi - (0.5 * g.j2 * g.mu * g.reference_radius_m * g.reference_radius_m) / (r2 * rn) *
                    (3.0 * (r.z * r.z) / r2 - 1.0);
  }
  return phi;
}

}  // namespace trajopt::models
