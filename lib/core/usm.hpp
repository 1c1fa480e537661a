#pragma once
// Unified State Model, 7 elements (USM7; VandenBroeck ch. 3 and App. A; docs/model.md §10.3):
//   x = [C, R_f1, R_f2, ε1, ε2, ε3, η]
// C = μ/h (velocity-hodograph radius), (R_f1, R_f2) the hodograph offset (|R| = e C), and the
// unit quaternion (ε1, ε2, ε3, η) of the orbital frame F_e (ê1 radial, ê2 transverse, ê3 along
// +h) relative to the inertial frame. Conversions Kepler ↔ USM7 ↔ Cartesian, and the
// scalar-generic auxiliary quantities that the equations of variation use.
//
// Singularity: a pure retrograde orbit (i = 180°) has ε3 = η = 0, which zeroes the
// denominator ε3² + η² of λ and l (VandenBroeck A.4 step 1). Every conversion into or out of
// USM7 throws UsmSingularity there (it derives from std::invalid_argument, which the app
// reports as invalid input, exit 2) — never a silent NaN.
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/constants.hpp"
#include "core/elements.hpp"
#include "core/vec3.hpp"

namespace trajopt::usm {

struct UsmElements {
  double C = 0;    // [m/s]
  double Rf1 = 0;  // [m/s]
  double Rf2 = 0;  // [m/s]
  double e1 = 0, e2 = 0, e3 = 0, eta = 0;  // quaternion (ε_O1, ε_O2, ε_O3, η_O)
};

class UsmSingularity : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// √(ε3² + η²) below this: the orbit is retrograde to within ~1e-12 rad of i = 180°, where λ and
// l are 0/0 in double arithmetic (cos(π/2) itself is 6e-17, not 0).
inline constexpr double retrograde_threshold = 1e-12;

inline void check_not_retrograde(double e3, double eta, const char* where) {
  const double s = std::hypot(e3, eta);
  if (!(s > retrograde_threshold))
    throw UsmSingularity(std::string(where) +
                         ": USM7 is singular for a pure retrograde orbit (inclination 180 deg, "
                         "eps3 = eta = 0; sqrt(eps3^2 + eta^2) = " +
                         std::to_string(s) + "); use the cartesian state representation");
}

// ---- auxiliary quantities (docs/model.md §10.3), scalar-generic and branch-free -------------
template <class S>
struct UsmAux {
  S cos_lambda, sin_lambda;  // true longitude λ = Ω + ω + θ (3.13/3.14)
  S l;                       // (3.10) = tan(i/2) sin(u)
  S ve1, ve2;                // radial and transverse velocity (4.36/4.37)
};

template <class S>
UsmAux<S> usm_aux(const S& C, const S& Rf1, const S& Rf2, const S& e1, const S& e2, const S& e3, const S& eta) {
  UsmAux<S> a;
  const S den = e3 * e3 + eta * eta;
  a.cos_lambda = (eta * eta - e3 * e3) / den;
  a.sin_lambda = (2.0 * e3 * eta) / den;
  a.l = (e1 * e3 - e2 * eta) / den;
  a.ve1 = Rf1 * a.cos_lambda + Rf2 * a.sin_lambda;
  a.ve2 = C - Rf1 * a.sin_lambda + Rf2 * a.cos_lambda;
  return a;
}

// Columns ê1, ê2, ê3 of the active rotation of the (normalised) quaternion.
template <class S>
struct OrbitalFrame {
  Vec3<S> e1, e2, e3;
};

template <class S>
OrbitalFrame<S> orbital_frame(const S& q1, const S& q2, const S& q3, const S& q4) {
  const S n2 = q1 * q1 + q2 * q2 + q3 * q3 + q4 * q4;  // unit in exact arithmetic; divides drift out
  const S s = 2.0 / n2;
  OrbitalFrame<S> f;
  f.e1 = {1.0 - s * (q2 * q2 + q3 * q3), s * (q1 * q2 + q3 * q4), s * (q1 * q3 - q2 * q4)};
  f.e2 = {s * (q1 * q2 - q3 * q4), 1.0 - s * (q1 * q1 + q3 * q3), s * (q2 * q3 + q1 * q4)};
  f.e3 = {s * (q1 * q3 + q2 * q4), s * (q2 * q3 - q1 * q4), 1.0 - s * (q1 * q1 + q2 * q2)};
  return f;
}

// ---- USM7 → Cartesian (r = μ/(C v_e2) ê1, v = v_e1 ê1 + v_e2 ê2) --------------------------
inline elements::CartesianState cartesian_from_usm(const UsmElements& u, double mu) {
  check_not_retrograde(u.e3, u.eta, "cartesian_from_usm");
  const auto a = usm_aux(u.C, u.Rf1, u.Rf2, u.e1, u.e2, u.e3, u.eta);
  const auto f = orbital_frame(u.e1, u.e2, u.e3, u.eta);
  const double r = mu / (u.C * a.ve2);
  return {r * f.e1, a.ve1 * f.e1 + a.ve2 * f.e2};
}

// ---- Cartesian → USM7: ê1 = r̂, ê3 = ĥ, ê2 = ê3 × ê1 → quaternion (Shepperd's method, the
// largest of the four squared components first, so no catastrophic cancellation); then
// C = μ/h, v_e1 = v·ê1, v_e2 = v·ê2 and (4.38)/(4.39) for R_f1, R_f2. The quaternion sign is
// chosen with η ≥ 0 (q and −q are the same frame; A.3 may give either).
inline UsmElements usm_from_cartesian(const Vec3<double>& r, const Vec3<double>& v, double mu) {
  const double rn = norm(r);
  const Vec3<double> h = cross(r, v);
  const double hn = norm(h);
  if (!(rn > 0) || !(hn > 0))
    throw std::invalid_argument("usm_from_cartesian: zero position or zero angular momentum (USM7 needs h > 0)");
  const Vec3<double> E1 = r / rn, E3 = h / hn, E2 = cross(E3, E1);
  // DCM with columns E1, E2, E3: m[row][col]
  const double m00 = E1.x, m10 = E1.y, m20 = E1.z;
  const double m01 = E2.x, m11 = E2.y, m21 = E2.z;
  const double m02 = E3.x, m12 = E3.y, m22 = E3.z;
  const double tr = m00 + m11 + m22;
  double q1, q2, q3, q4;
  if (tr >= m00 && tr >= m11 && tr >= m22) {
    q4 = 0.5 * std::sqrt(1.0 + tr);
    const double k = 0.25 / q4;
    q1 = (m21 - m12) * k;
    q2 = (m02 - m20) * k;
    q3 = (m10 - m01) * k;
  } else if (m00 >= m11 && m00 >= m22) {
    q1 = 0.5 * std::sqrt(1.0 + 2.0 * m00 - tr);
    const double k = 0.25 / q1;
    q4 = (m21 - m12) * k;
    q2 = (m01 + m10) * k;
    q3 = (m02 + m20) * k;
  } else if (m11 >= m22) {
    q2 = 0.5 * std::sqrt(1.0 + 2.0 * m11 - tr);
    const double k = 0.25 / q2;
    q4 = (m02 - m20) * k;
    q1 = (m01 + m10) * k;
    q3 = (m12 + m21) * k;
  } else {
    q3 = 0.5 * std::sqrt(1.0 + 2.0 * m22 - tr);
    const double k = 0.25 / q3;
    q4 = (m10 - m01) * k;
    q1 = (m02 + m20) * k;
    q2 = (m12 + m21) * k;
  }
  if (q4 < 0) { q1 = -q1; q2 = -q2; q3 = -q3; q4 = -q4; }
  check_not_retrograde(q3, q4, "usm_from_cartesian");
  UsmElements u;
  u.e1 = q1; u.e2 = q2; u.e3 = q3; u.eta = q4;
  u.C = mu / hn;
  const double ve1 = dot(v, E1), ve2 = dot(v, E2);
  const auto a = usm_aux(u.C, 0.0, 0.0, q1, q2, q3, q4);  // only cos λ, sin λ are used here
  u.Rf1 = ve1 * a.cos_lambda - (ve2 - u.C) * a.sin_lambda;  // (4.38)
  u.Rf2 = ve1 * a.sin_lambda + (ve2 - u.C) * a.cos_lambda;  // (4.39)
  return u;
}

// ---- Kepler → USM7 (A.3; elliptic, e < 1) ----------------------------------------------------
inline UsmElements usm_from_kepler(const elements::KeplerElements& k, double mu) {
  const double a = k.semi_major_axis_m, e = k.eccentricity;
  if (!(e >= 0 && e < 1) || !(a > 0))
    throw std::invalid_argument("usm_from_kepler: elliptic elements needed (a > 0, 0 <= e < 1)");
  UsmElements u;
  u.C = std::sqrt(mu / (a * (1.0 - e * e)));  // (A.31)
  const double R = e * u.C;                   // (A.32)
  const double Ow = k.raan_rad + k.argument_of_periapsis_rad;
  u.Rf1 = -R * std::sin(Ow);  // (A.33)
  u.Rf2 = R * std::cos(Ow);   // (A.34)
  const double uu = k.argument_of_periapsis_rad + k.true_anomaly_rad;
  const double si = std::sin(0.5 * k.inclination_rad), ci = std::cos(0.5 * k.inclination_rad);
  u.e1 = si * std::cos(0.5 * (k.raan_rad - uu));  // (A.35)
  u.e2 = si * std::sin(0.5 * (k.raan_rad - uu));  // (A.36)
  u.e3 = ci * std::sin(0.5 * (k.raan_rad + uu));  // (A.37)
  u.eta = ci * std::cos(0.5 * (k.raan_rad + uu)); // (A.38)
  check_not_retrograde(u.e3, u.eta, "usm_from_kepler");
  return u;
}

inline double wrap_2pi(double a) {
  double w = std::fmod(a, constants::two_pi);
  if (w < 0) w += constants::two_pi;
  return w;
}

// ---- USM7 → Kepler (A.4). Angles wrapped to [0, 2π). Degenerate cases as in A.4: e = 0 ⇒
// ω = 0; i = 0 ⇒ Ω = 0. The inclination uses atan2 of the half-angle quaternion parts instead of
// acos(1 − 2(ε1² + ε2²)) (A.49), which loses half the digits near i = 0 and i = 180°.
inline elements::KeplerElements kepler_from_usm(const UsmElements& u, double mu) {
  check_not_retrograde(u.e3, u.eta, "kepler_from_usm");
  const auto x = usm_aux(u.C, u.Rf1, u.Rf2, u.e1, u.e2, u.e3, u.eta);
  const double lambda = std::atan2(x.sin_lambda, x.cos_lambda);  // (A.43)
  const double R = std::hypot(u.Rf1, u.Rf2);                     // (A.46)
  elements::KeplerElements k;
  k.eccentricity = R / u.C;
  k.semi_major_axis_m = mu / (2.0 * u.C * x.ve2 - (x.ve1 * x.ve1 + x.ve2 * x.ve2));  // (A.48)
  const double s12 = std::hypot(u.e1, u.e2), s34 = std::hypot(u.e3, u.eta);
  k.inclination_rad = 2.0 * std::atan2(s12, s34);
  if (s12 == 0.0) {
    k.raan_rad = 0.0;  // (A.50)
  } else {
    const double S = s12 * s34;
    k.raan_rad = wrap_2pi(std::atan2((u.e1 * u.e3 + u.e2 * u.eta) / S, (u.e1 * u.eta - u.e2 * u.e3) / S));  // (A.51)
  }
  if (R == 0.0) {
    k.argument_of_periapsis_rad = 0.0;                          // (A.53)
    k.true_anomaly_rad = wrap_2pi(lambda - k.raan_rad);         // (A.54)
  } else {
    k.true_anomaly_rad = wrap_2pi(std::atan2(x.ve1 / R, (x.ve2 - u.C) / R));                  // (A.56)
    k.argument_of_periapsis_rad = wrap_2pi(lambda - k.raan_rad - k.true_anomaly_rad);        // (A.58)
  }
  return k;
}

}  // namespace trajopt::usm
