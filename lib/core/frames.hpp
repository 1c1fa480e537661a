#pragma once
// Reference frames (docs/model.md §1).
//
//   I  Mars-centred inertial; coincides with the Mars-fixed frame R at t = 0 (Ω_P = t_O = 0,
//      which removes the sources' Ω_P sign ambiguity, erratum PL-11 of docs/model.md §12).
//   R  Mars-fixed, rotating with Ω about +z.
//   local north-east-up (NEU) at a position r: Up = r/|r|, East ∝ ẑ × Up, North = Up × East.
//      (N, E, U) is left-handed; (N, E, −U) is the sources' right-handed vertical frame V.
//
// Templates over the scalar type S use only smooth operations (no branches on S). The local
// frame is singular on the polar axis (x = y = 0), as the sources' frame is (PT-W5).
#include "core/constants.hpp"
#include "core/vec3.hpp"

namespace trajopt::frames {

template <class S>
struct LocalFrame {
  Vec3<S> north, east, up;
};

// Local north-east-up unit vectors at position r (any frame; components in that frame).
template <class S>
LocalFrame<S> local_neu(const Vec3<S>& r) {
  const S rn = norm(r);
  const S rho = sm::sqrt(r.x * r.x + r.y * r.y);  // distance from the spin axis
  Vec3<S> up = r / rn;
  // ẑ × r = (−y, x, 0); its norm is rho.
  Vec3<S> east{-r.y / rho, r.x / rho, S(0.0)};
  Vec3<S> north = cross(up, east);
  return {north, east, up};
}

// Components of a vector w in the local frame: (north, east, up).
template <class S>
Vec3<S> to_local(const LocalFrame<S>& f, const Vec3<S>& w) {
  return {dot(f.north, w), dot(f.east, w), dot(f.up, w)};
}

// Ω × r for a rotation about +z.
template <class S>
Vec3<S> rotation_velocity(const Vec3<S>& r, double omega) {
  return {-omega * r.y, omega * r.x, S(0.0)};
}

// Ground-relative velocity expressed in I: V_G = V − Ω × r (Petrovic-T eq. 6.41).
template <class S>
Vec3<S> ground_velocity(const Vec3<S>& r, const Vec3<S>& v, double omega) {
  return {v.x + omega * r.y, v.y - omega * r.x, v.z};
}

// Rotation angle of R relative to I at time t: Θ = Ω t.
// Components of a vector given in I expressed in R (passive rotation T_z(Θ)).
inline Vec3<double> inertial_to_fixed(const Vec3<double>& w, double t, double omega) {
  const double c = std::cos(omega * t), s = std::sin(omega * t);
  return {c * w.x + s * w.y, -s * w.x + c * w.y, w.z};
}
inline Vec3<double> fixed_to_inertial(const Vec3<double>& w, double t, double omega) {
  const double c = std::cos(omega * t), s = std::sin(omega * t);
  return {c * w.x - s * w.y, s * w.x + c * w.y, w.z};
}

// Position and velocity, I → R: r_R = T r_I, v_R = T (v_I − Ω × r_I).
struct PositionVelocity {
  Vec3<double> r, v;
};
inline PositionVelocity state_inertial_to_fixed(const Vec3<double>& r, const Vec3<double>& v,
                                                double t, double omega) {
  return {inertial_to_fixed(r, t, omega), inertial_to_fixed(ground_velocity(r, v, omega), t, omega)};
}
inline PositionVelocity state_fixed_to_inertial(const Vec3<double>& r, const Vec3<double>& v,
                                                double t, double omega) {
  const Vec3<double> ri = fixed_to_inertial(r, t, omega);
  return {ri, fixed_to_inertial(v, t, omega) + rotation_velocity(ri, omega)};
}

// Spherical (geodetic-free) coordinates on the reference sphere of radius R:
// latitude δ = atan2(z, sqrt(x²+y²)), longitude λ = atan2(y, x), altitude h = |r| − R.
struct SphericalPosition {
  double latitude_rad = 0, longitude_rad = 0, altitude_m = 0;
};
inline SphericalPosition spherical_from_cartesian(const Vec3<double>& r,
                                                  double reference_radius = constants::mars::reference_radius) {
  return {std::atan2(r.z, std::hypot(r.x, r.y)), std::atan2(r.y, r.x), norm(r) - reference_radius};
}
template <class S>
Vec3<S> cartesian_from_spherical(const S& latitude_rad, const S& longitude_rad, const S& altitude_m,
                                 double reference_radius = constants::mars::reference_radius) {
  const S rr = altitude_m + reference_radius;
  const S cd = sm::cos(latitude_rad);
  return {rr * cd * sm::cos(longitude_rad), rr * cd * sm::sin(longitude_rad), rr * sm::sin(latitude_rad)};
}

}  // namespace trajopt::frames
