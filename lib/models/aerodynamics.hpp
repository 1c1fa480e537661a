#pragma once
// Aerodynamics (docs/model.md §5): drag coefficient C_D(M) as a piecewise-linear
// table, constant outside, and the drag acceleration along −V_G.
//
// Segments of a table with knots M_0 < … < M_{n−1}: segment 0 is M < M_0 (C_D = C_0),
// segment k ∈ [1, n−1] is [M_{k−1}, M_k) (linear), segment n is M ≥ M_{n−1} (C_D = C_{n−1}).
// The segment is chosen by the ODE's Mode; each knot is a switching surface M = M_k, written
// without a square root as M² − M_k² = V_G²/a² − M_k² (smooth at V_G = 0, on the pad).
// A constant C_D is a table without knots: one segment, no Mach number needed.
#include <limits>
#include <stdexcept>
#include <vector>

#include "core/vec3.hpp"

namespace trajopt::models {

struct DragCoefficientTable {
  // Default: the Whitehead (2004) curve as used by Petrovic-T (docs/model.md §5).
  std::vector<double> mach{0.5, 1.0, 1.3, 2.5, 4.0};
  std::vector<double> cd{0.2, 0.4, 0.57, 0.4, 0.3};
  static DragCoefficientTable constant(double cd) { return {{}, {cd}}; }
};

struct AerodynamicsConfig {
  DragCoefficientTable drag_coefficient;
  double reference_area_m2 = 0.091;  // Trinidad et al. 2012 (docs/model.md §9)
};

class DragCoefficient {
 public:
  DragCoefficient() : DragCoefficient(DragCoefficientTable{}) {}
  explicit DragCoefficient(const DragCoefficientTable& t) : mach_(t.mach), cd_(t.cd) {
    const bool constant = mach_.empty() && cd_.size() == 1;
    if (!constant && (mach_.empty() || mach_.size() != cd_.size()))
      throw std::invalid_argument("drag coefficient table: need matching, non-empty mach and cd columns (or one constant cd)");
    for (std::size_t i = 0; i < mach_.size(); ++i)
      if (i > 0 && !(mach_[i] > mach_[i - 1])) throw std::invalid_argument("drag coefficient table: mach must increase strictly");
    for (double c : cd_)
      if (!(c >= 0)) throw std::invalid_argument("drag coefficient table: cd must be ≥ 0");
  }
  // True when C_D depends on Mach (a table with knots), which then needs a speed of sound.
  bool depends_on_mach() const { return !mach_.empty(); }
  int num_segments() const { return static_cast<int>(mach_.size()) + 1; }
  const std::vector<double>& knots() const { return mach_; }
  int segment_at(double mach) const {
    int k = 0;
    while (k < static_cast<int>(mach_.size()) && mach >= mach_[k]) ++k;
    return k;
  }
  double lower_mach(int seg) const { return seg <= 0 ? -std::numeric_limits<double>::infinity() : mach_[seg - 1]; }
  double upper_mach(int seg) const {
    return seg >= static_cast<int>(mach_.size()) ? std::numeric_limits<double>::infinity() : mach_[seg];
  }
  // True where C_D does not depend on M (the end segments): Mach then need not be traced.
  bool is_constant(int seg) const { return seg <= 0 || seg >= static_cast<int>(mach_.size()); }
  double constant_value(int seg) const { return seg <= 0 ? cd_.front() : cd_.back(); }

  template <class S>
  S value(const S& mach, int seg) const {
    if (is_constant(seg)) return S(constant_value(seg));
    const double slope = (cd_[seg] - cd_[seg - 1]) / (mach_[seg] - mach_[seg - 1]);
    return cd_[seg - 1] + slope * (mach - mach_[seg - 1]);
  }
  double value(double mach) const { return value(mach, segment_at(mach)); }

 private:
  std::vector<double> mach_, cd_;
};

// Drag acceleration −½ ρ C_D S |V_G| V_G / m: written with |V_G| V_G (not V_G² V̂_G), so
// V_G = 0 gives exactly 0, never 0/0.
template <class S>
Vec3<S> drag_acceleration(const Vec3<S>& ground_velocity, const S& ground_speed, const S& density, const S& cd,
                          double reference_area_m2, const S& mass) {
  const S k = (-0.5 * reference_area_m2) * density * cd * ground_speed / mass;
  return ground_velocity * k;
}

}  // namespace trajopt::models
