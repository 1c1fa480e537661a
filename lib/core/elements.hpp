#pragma once
// Orbital elements and coordinate conversions, with the corrected seed formulas
// (docs/model.md §11; errata PL-1, PL-2, PL-12…PL-14 of docs/model.md §12).
//
// Angles in radians. Kepler elements are for elliptic orbits (0 ≤ e < 1). Conversions from a
// state are double-only (they branch on values); the flight-path/heading helpers are
// scalar-generic where that is cheap.
#include <algorithm>
#include <cmath>

#include "core/constants.hpp"
#include "core/frames.hpp"
#include "core/vec3.hpp"

namespace trajopt::elements {

struct KeplerElements {
  double semi_major_axis_m = 0;
  double eccentricity = 0;
  double inclination_rad = 0;
  double raan_rad = 0;               // Ω, right ascension of the ascending node
  double argument_of_periapsis_rad = 0;  // ω
  double true_anomaly_rad = 0;       // θ
};

struct CartesianState {
  Vec3<double> r, v;
};

// ---- anomalies -------------------------------------------------------------------------------

// Kepler's equation M = E − e sin E by Newton's method with the corrected step
// E_{i+1} = E_i + (M − E_i + e sin E_i)/(1 − e cos E_i) (Petrovic-LS eq. 8.12, erratum PL-13).
// The start E_0 = M (seed) is replaced by π for e > 0.8, which keeps Newton monotone.
inline double solve_kepler(double mean_anomaly, double e, double tol = 1e-15, int max_iter = 50) {
  const double M = std::remainder(mean_anomaly, constants::two_pi);  // in [−π, π]
  double E = (e > 0.8) ? (M >= 0 ? constants::pi : -constants::pi) : M;
  for (int k = 0; k < max_iter; ++k) {
    const double dE = (M - E + e * std::sin(E)) / (1.0 - e * std::cos(E));
    E += dE;
    if (std::abs(dE) <= tol * (1.0 + std::abs(E))) break;
  }
  return E + (mean_anomaly - M);  // restore the revolution count
}

// θ = 2 atan[ sqrt((1+e)/(1−e)) tan(E/2) ] (eq. 8.13), in the quadrant-safe half-angle form.
inline double true_from_eccentric_anomaly(double E, double e) {
  return 2.0 * std::atan2(std::sqrt(1.0 + e) * std::sin(0.5 * E), std::sqrt(1.0 - e) * std::cos(0.5 * E));
}
// E = 2 atan[ sqrt((1−e)/(1+e)) tan(θ/2) ] (eq. 8.24).
inline double eccentric_from_true_anomaly(double theta, double e) {
  return 2.0 * std::atan2(std::sqrt(1.0 - e) * std::sin(0.5 * theta), std::sqrt(1.0 + e) * std::cos(0.5 * theta));
}
inline double mean_from_eccentric_anomaly(double E, double e) { return E - e * std::sin(E); }

// ---- Kepler ↔ Cartesian (Petrovic-LS eqs. 8.14–8.23, n2 = cos ω sin i per erratum PL-14) -----

inline CartesianState cartesian_from_kepler(const KeplerElements& el, double mu) {
  const double a = el.semi_major_axis_m, e = el.eccentricity, th = el.true_anomaly_rad;
  const double cO = std::cos(el.raan_rad), sO = std::sin(el.raan_rad);
  const double cw = std::cos(el.argument_of_periapsis_rad), sw = std::sin(el.argument_of_periapsis_rad);
  const double ci = std::cos(el.inclination_rad), si = std::sin(el.inclination_rad);
  const double l1 = cO * cw - sO * sw * ci, l2 = -cO * sw - sO * cw * ci;
  const double m1 = sO * cw + cO * sw * ci, m2 = -sO * sw + cO * cw * ci;
  const double n1 = sw * si, n2 = cw * si;
  const double p = a * (1.0 - e * e);
  const double r = p / (1.0 + e * std::cos(th));
  const double xi = r * std::cos(th), eta = r * std::sin(th);
  const double h = std::sqrt(mu * p);
  const double vxi = -(mu / h) * std::sin(th), veta = (mu / h) * (e + std::cos(th));
  return {{l1 * xi + l2 * eta, m1 * xi + m2 * eta, n1 * xi + n2 * eta},
          {l1 * vxi + l2 * veta, m1 * vxi + m2 * veta, n1 * vxi + n2 * veta}};
}

// Inverse (eqs. 8.20–8.23). ω and θ use atan2 of the study's sign tests, which is the same
// quadrant rule without the arccos precision loss. Degenerate cases: for an equatorial orbit
// (|N| = 0) the node is taken along +x (Ω = 0); for a circular orbit (e = 0) the periapsis is
// taken at the node (ω = 0).
inline KeplerElements kepler_from_cartesian(const Vec3<double>& r, const Vec3<double>& v, double mu) {
  KeplerElements el;
  const double rn = norm(r), v2 = squared_norm(v);
  const Vec3<double> h = cross(r, v);
  const double hn = norm(h);
  el.semi_major_axis_m = 1.0 / (2.0 / rn - v2 / mu);
  const Vec3<double> ev = cross(v, h) / mu - r / rn;
  el.eccentricity = norm(ev);
  el.inclination_rad = std::acos(std::clamp(h.z / hn, -1.0, 1.0));
  Vec3<double> N{-h.y, h.x, 0.0};  // ẑ × h
  double Nn = norm(N);
  if (Nn <= 1e-15 * hn) {
    N = {1.0, 0.0, 0.0};
    Nn = 1.0;
  }
  const Vec3<double> Nu = N / Nn, hu = h / hn;
  el.raan_rad = std::atan2(Nu.y, Nu.x);
  Vec3<double> eu = Nu;  // circular: periapsis at the node
  if (el.eccentricity > 1e-14) eu = ev / el.eccentricity;
  el.argument_of_periapsis_rad = std::atan2(dot(cross(Nu, eu), hu), dot(Nu, eu));
  el.true_anomaly_rad = std::atan2(dot(cross(eu, r), hu), dot(eu, r));
  return el;
}

// Apsis radii from the elements of a state: r_p,a = a (1 ∓ e). Valid for e < 1.
struct Apsides {
  double periapsis_m = 0, apoapsis_m = 0;
};
inline Apsides apsides_from_state(const Vec3<double>& r, const Vec3<double>& v, double mu) {
  const double rn = norm(r), v2 = squared_norm(v);
  const double a = 1.0 / (2.0 / rn - v2 / mu);
  const double hn = norm(cross(r, v));
  const double e = std::sqrt(std::max(0.0, 1.0 - hn * hn / (mu * a)));
  return {a * (1.0 - e), a * (1.0 + e)};
}

// Petrovic-LS eq. 6.11 with the corrected sign assignment (erratum PL-1): for a bound arc
// (r V² − 2μ < 0) the "+" root is the pericentre and the "−" root the apocentre.
// γ is the (inertial) flight-path angle.
inline Apsides apsides_from_flight_state(double r, double V, double gamma, double mu) {
  const double den = r * V * V - 2.0 * mu;
  const double hv = r * V * std::cos(gamma);
  const double disc = std::sqrt((mu * r) * (mu * r) + r * den * hv * hv);
  return {(-mu * r + disc) / den, (-mu * r - disc) / den};
}

// Petrovic-LS eq. 6.13: speed at radius r_a on the conic through (r, V).
inline double speed_at_radius(double r, double V, double r_target, double mu) {
  return std::sqrt(V * V - 2.0 * mu * (1.0 / r - 1.0 / r_target));
}
// Vis-viva speed at radius r on an orbit of semi-major axis a.
inline double vis_viva_speed(double r, double a, double mu) { return std::sqrt(mu * (2.0 / r - 1.0 / a)); }

// Petrovic-LS eq. 6.14 with the corrected sign (PL-2): ΔV = sqrt(μ (2/r_a − 1/a_target)) − V_a > 0 when
// the burn raises the speed at apocentre.
inline double insertion_delta_v(double r_a, double V_a, double a_target, double mu) {
  return vis_viva_speed(r_a, a_target, mu) - V_a;
}

// ---- spherical state (Petrovic-LS §8.3.1, erratum PL-12) ------------------------------------
// Position (r, δ, λ) and velocity (V, γ, χ) in the frame the Cartesian state is given in
// (inertial velocity in I; for ground-relative values pass the Mars-fixed state).
struct SphericalState {
  double radius_m = 0, latitude_rad = 0, longitude_rad = 0;
  double speed_mps = 0, flight_path_angle_rad = 0, heading_rad = 0;
};

inline SphericalState spherical_from_cartesian(const Vec3<double>& r, const Vec3<double>& v) {
  SphericalState s;
  const double rho2 = r.x * r.x + r.y * r.y, rho = std::sqrt(rho2);
  s.radius_m = norm(r);
  s.latitude_rad = std::atan2(r.z, rho);
  s.longitude_rad = std::atan2(r.y, r.x);
  s.speed_mps = norm(v);
  const double rdot = dot(r, v) / s.radius_m;
  // Corrected rates: λ̇ = (x ẏ − y ẋ)/(x² + y²), δ̇ = (r ż − z ṙ)/(r sqrt(x² + y²)).
  const double lam_dot = (r.x * v.y - r.y * v.x) / rho2;
  const double del_dot = (s.radius_m * v.z - r.z * rdot) / (s.radius_m * rho);
  const double v_north = s.radius_m * del_dot, v_east = rho * lam_dot;
  s.flight_path_angle_rad = std::atan2(rdot, std::hypot(v_north, v_east));
  s.heading_rad = std::atan2(v_east, v_north);  // χ = atan2(V_east, V_north), not arccos
  return s;
}

inline CartesianState cartesian_from_spherical(const SphericalState& s) {
  const double cd = std::cos(s.latitude_rad), sd = std::sin(s.latitude_rad);
  const double cl = std::cos(s.longitude_rad), sl = std::sin(s.longitude_rad);
  const double cg = std::cos(s.flight_path_angle_rad), sg = std::sin(s.flight_path_angle_rad);
  const double cx = std::cos(s.heading_rad), sx = std::sin(s.heading_rad);
  const double r = s.radius_m;
  // Eq. 8.8 with ṙ = V sinγ, r δ̇ = V cosγ cosχ, r cosδ λ̇ = V cosγ sinχ.
  const double rdot = s.speed_mps * sg, vn = s.speed_mps * cg * cx, ve = s.speed_mps * cg * sx;
  return {{r * cd * cl, r * cd * sl, r * sd},
          {rdot * cd * cl - vn * sd * cl - ve * sl, rdot * cd * sl - vn * sd * sl + ve * cl, rdot * sd + vn * cd}};
}

// ---- flight-path angle, heading, ground speed ------------------------------------------------

// Flight-path angle of velocity w at position r (above the local horizontal), heading
// clockwise from north, both from the local NEU components. Scalar-generic.
template <class S>
S flight_path_angle(const Vec3<S>& r, const Vec3<S>& w) {
  const auto f = frames::local_neu(r);
  const Vec3<S> l = frames::to_local(f, w);
  return sm::atan2(l.z, sm::sqrt(l.x * l.x + l.y * l.y));
}
template <class S>
S heading(const Vec3<S>& r, const Vec3<S>& w) {
  const auto f = frames::local_neu(r);
  const Vec3<S> l = frames::to_local(f, w);
  return sm::atan2(l.y, l.x);
}
template <class S>
S ground_speed(const Vec3<S>& r, const Vec3<S>& v, double omega) {
  return norm(frames::ground_velocity(r, v, omega));
}

// Launch azimuth for inclination i from latitude δ_0 (Petrovic-LS eq. 6.9): χ_0 = asin(cos i / cos δ_0).
inline double launch_heading_for_inclination(double inclination_rad, double latitude_rad) {
  return std::asin(std::cos(inclination_rad) / std::cos(latitude_rad));
}

}  // namespace trajopt::elements
