#pragma once
// Low-thrust force laws in the velocity frame (VF, docs/model.md §10.3: x̂ tangential along v,
// ŷ normal in the orbital plane toward the concave side, ẑ binormal along +h), and the
// General Discrete Force Model (GDFM, VandenBroeck §5.5): a table t → (F_x, F_y, F_z)
// interpolated by one natural cubic spline per component (erratum VB-13, docs/model.md §12: a standard
// C² natural spline), |F| = ‖interpolated vector‖ (VandenBroeck §5.5: never negative).
//
// Between two knots each component is an exact cubic in t, selected by its segment index (the
// system's Mode), so the traced right-hand side is polynomial in t there and the knots are time
// events (no step crosses a knot). Outside [t_0, t_n] the end values are
// held (segment −1 before the first knot, n−1 after the last).
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <vector>

#include "core/vec3.hpp"

namespace trajopt::models {

// One cubic piece a + b·dt + c·dt² + d·dt³, dt = t − t0.
struct CubicPiece {
  double t0 = 0, a = 0, b = 0, c = 0, d = 0;
  bool is_constant() const { return b == 0 && c == 0 && d == 0; }
  template <class S>
  S eval(const S& t) const {
    if (is_constant()) return S(a);  // a branch on table data, not on the scalar
    const S dt = t - t0;
    return a + dt * (b + dt * (c + dt * d));
  }
  double derivative(double t, int k) const {
    const double dt = t - t0;
    switch (k) {
      case 0: return a + dt * (b + dt * (c + dt * d));
      case 1: return b + dt * (2 * c + 3 * d * dt);
      case 2: return 2 * c + 6 * d * dt;
      case 3: return 6 * d;
      default: return 0.0;
    }
  }
};

// Natural cubic spline through (t_i, y_i), t strictly increasing, ≥ 2 points: s'' = 0 at both
// ends, C² inside. Second derivatives M_i from the tridiagonal system
//   h_{i−1} M_{i−1} + 2(h_{i−1} + h_i) M_i + h_i M_{i+1} = 6[(y_{i+1}−y_i)/h_i − (y_i−y_{i−1})/h_{i−1}]
// solved by the Thomas algorithm (diagonally dominant, no pivoting needed).
class NaturalCubicSpline {
 public:
  NaturalCubicSpline() = default;
  NaturalCubicSpline(const std::vector<double>& t, const std::vector<double>& y) {
    const std::size_t n = t.size();
    if (n < 2 || y.size() != n) throw std::invalid_argument("NaturalCubicSpline: needs >= 2 points, t and y of equal size");
    for (std::size_t i = 1; i < n; ++i)
      if (!(t[i] > t[i - 1])) throw std::invalid_argument("NaturalCubicSpline: t must be strictly increasing");
    std::vector<double> M(n, 0.0);
    if (n > 2) {
      const std::size_t m = n - 2;  // unknowns M_1..M_{n−2}
      std::vector<double> diag(m), upper(m), rhs(m);
      for (std::size_t k = 0; k < m; ++k) {
        const std::size_t i = k + 1;
        const double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
        diag[k] = 2.0 * (h0 + h1);
        upper[k] = h1;
        rhs[k] = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
      }
      for (std::size_t k = 1; k < m; ++k) {  // forward elimination; sub-diagonal = h_{i−1}
        const double lower = t[k + 1] - t[k];
        const double w = lower / diag[k - 1];
        diag[k] -= w * upper[k - 1];
        rhs[k] -= w * rhs[k - 1];
      }
      M[m] = rhs[m - 1] / diag[m - 1];
      for (std::size_t k = m - 1; k-- > 0;) M[k + 1] = (rhs[k] - upper[k] * M[k + 2]) / diag[k];
    }
    pieces_.resize(n - 1);
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const double h = t[i + 1] - t[i];
      CubicPiece& p = pieces_[i];
      p.t0 = t[i];
      p.a = y[i];
      p.b = (y[i + 1] - y[i]) / h - h * (2.0 * M[i] + M[i + 1]) / 6.0;
      p.c = 0.5 * M[i];
      p.d = (M[i + 1] - M[i]) / (6.0 * h);
    }
    knots_ = t;
    end_value_ = y.back();
  }

  const std::vector<double>& knots() const { return knots_; }
  int num_pieces() const { return static_cast<int>(pieces_.size()); }
  // Segment k ∈ [−1, n−1]: −1 before t_0, n−1 after t_{n−1} (held constant), else a cubic.
  CubicPiece piece(int k) const {
    if (k < 0) return {knots_.front(), pieces_.front().a, 0, 0, 0};
    if (k >= num_pieces()) return {knots_.back(), end_value_, 0, 0, 0};
    return pieces_[static_cast<std::size_t>(k)];
  }
  int segment_of(double t) const {
    if (t < knots_.front()) return -1;
    for (int k = 0; k < num_pieces(); ++k)
      if (t < knots_[static_cast<std::size_t>(k) + 1]) return k;
    return num_pieces();
  }
  double operator()(double t) const { return piece(segment_of(t)).derivative(t, 0); }

 private:
  std::vector<CubicPiece> pieces_;
  std::vector<double> knots_;
  double end_value_ = 0;
};

enum class VfThrustLaw { none, constant, table };

// Thrust in the velocity frame [N] and the mass flow; see the header comment.
class VfThrust {
 public:
  VfThrust() = default;  // no thrust
  static VfThrust constant(double tangential_n, double normal_n, double binormal_n) {
    VfThrust f;
    f.law_ = VfThrustLaw::constant;
    f.constant_ = {tangential_n, normal_n, binormal_n};
    if (tangential_n == 0 && normal_n == 0 && binormal_n == 0) f.law_ = VfThrustLaw::none;
    return f;
  }
  // rows (t, F_x, F_y, F_z), t strictly increasing, ≥ 2 rows.
  static VfThrust table(const std::vector<std::array<double, 4>>& rows) {
    VfThrust f;
    f.law_ = VfThrustLaw::table;
    std::vector<double> t, c[3];
    for (const auto& r : rows) {
      t.push_back(r[0]);
      for (int j = 0; j < 3; ++j) c[j].push_back(r[static_cast<std::size_t>(j) + 1]);
    }
    for (int j = 0; j < 3; ++j) f.spline_[static_cast<std::size_t>(j)] = NaturalCubicSpline(t, c[j]);
    return f;
  }

  VfThrustLaw law() const { return law_; }
  bool thrusting() const { return law_ != VfThrustLaw::none; }
  // Only the tangential component is non-zero in every segment (then the VF needs no ŷ, ẑ —
  // which matters where r × v = 0, e.g. the no-gravity straight line of VandenBroeck Table 6.1).
  bool tangential_only() const {
    if (law_ == VfThrustLaw::constant) return constant_.y == 0 && constant_.z == 0;
    if (law_ == VfThrustLaw::none) return true;
    for (int j = 1; j < 3; ++j)
      for (int k = -1; k <= spline_[0].num_pieces(); ++k) {
        const CubicPiece p = spline_[static_cast<std::size_t>(j)].piece(k);
        if (p.a != 0 || !p.is_constant()) return false;
      }
    return true;
  }

  // Segment bookkeeping (the Mode of the systems). Without a table there is one segment 0.
  int segment_of(double t) const { return law_ == VfThrustLaw::table ? spline_[0].segment_of(t) : 0; }
  // First knot strictly after t within segment k's end, or +inf.
  double next_knot(int k) const {
    if (law_ != VfThrustLaw::table) return std::numeric_limits<double>::infinity();
    const auto& kn = spline_[0].knots();
    const int next = k + 1;
    if (next >= static_cast<int>(kn.size())) return std::numeric_limits<double>::infinity();
    return kn[static_cast<std::size_t>(next)];
  }
  const std::vector<double>& knots() const { return spline_[0].knots(); }

  // (F_x, F_y, F_z) in the VF at t in segment k (exact polynomial of t).
  template <class S>
  Vec3<S> force(const S& t, int k) const {
    switch (law_) {
      case VfThrustLaw::none: return {S(0.0), S(0.0), S(0.0)};
      case VfThrustLaw::constant: return {S(constant_.x), S(constant_.y), S(constant_.z)};
      case VfThrustLaw::table:
      default:
        return {spline_[0].piece(k).eval(t), spline_[1].piece(k).eval(t), spline_[2].piece(k).eval(t)};
    }
  }
  // |F| = ‖(F_x, F_y, F_z)‖ (docs/model.md §10.3). For a constant law or a constant segment the norm is
  // folded into a double (no √ in the tape).
  template <class S>
  S magnitude(const S& t, int k) const {
    if (law_ == VfThrustLaw::none) return S(0.0);
    if (law_ == VfThrustLaw::constant) return S(std::hypot(constant_.x, std::hypot(constant_.y, constant_.z)));  // exact for one axis
    bool all_const = true;
    for (const auto& s : spline_) all_const = all_const && s.piece(k).is_constant();
    if (all_const) {
      const Vec3<double> f = force(0.0, k);
      return S(std::hypot(f.x, std::hypot(f.y, f.z)));
    }
    return norm(force(t, k));
  }
  double magnitude_at(double t) const { return magnitude(t, segment_of(t)); }
  const NaturalCubicSpline& spline(int component) const { return spline_[static_cast<std::size_t>(component)]; }

 private:
  VfThrustLaw law_ = VfThrustLaw::none;
  Vec3<double> constant_{0.0, 0.0, 0.0};
  std::array<NaturalCubicSpline, 3> spline_{};
};

}  // namespace trajopt::models
