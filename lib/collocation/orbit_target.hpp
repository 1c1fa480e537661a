#pragma once
// The program-mode target (docs/formulation.md §7) as final constraints of the collocation
// problem: each targeted Kepler element of the final state (frame I) within its tolerance,
// row (value − target)/unit ∈ [−tol/unit, tol/unit] with the units of the parametrised problem
// (1 km, 10⁻³, 0.1°). The elements are computed scalar-generically (smooth formulas valid for
// an inclined, eccentric ellipse; kepler_from_cartesian in core/elements.hpp is the double
// reference with the degenerate cases) so that dual numbers give their exact gradient.
#include <vector>

#include "core/dual.hpp"
#include "core/scalar.hpp"
#include "core/vec3.hpp"
#include "collocation/problem.hpp"
#include "mission/program_problem.hpp"

namespace trajopt::collocation {

// a [m], e, i, Ω, ω [rad] of the state (r, v).
template <class S>
struct OrbitElements {
  S semi_major_axis, eccentricity, inclination, raan, arg_periapsis;
};
template <class S>
OrbitElements<S> orbit_elements(const Vec3<S>& r, const Vec3<S>& v, double mu) {
  const S rn = norm(r);
  const Vec3<S> h = cross(r, v);
  const Vec3<S> ev = cross(v, h) / mu - r / rn;
  const Vec3<S> node{-h.y, h.x, S(0.0)};  // ẑ × h
  OrbitElements<S> el;
  el.semi_major_axis = 1.0 / (2.0 / rn - squared_norm(v) / mu);
  el.eccentricity = norm(ev);
  el.inclination = sm::atan2(sm::sqrt(h.x * h.x + h.y * h.y), h.z);
  el.raan = sm::atan2(node.y, node.x);
  // atan2 of (N × e)·ĥ and N·e: both scaled by |N||e| > 0, which atan2 ignores
  el.arg_periapsis = sm::atan2(dot(cross(node, ev), h) / norm(h), dot(node, ev));
  return el;
}

class ElementConstraints final : public FinalConstraints {
 public:
  ElementConstraints(std::vector<mission::ElementGoal> goals, double mu) : goals_(std::move(goals)), mu_(mu) {}
  int size() const override { return static_cast<int>(goals_.size()); }
  double lower(int r) const override { return -bound(r); }
  double upper(int r) const override { return bound(r); }
  void evaluate(const double* x, double* g, double* jac) const override;
  // The achieved element values (m, 1, deg; angles within 180° of their target).
  std::vector<double> values(const double* x) const;
  const std::vector<mission::ElementGoal>& goals() const { return goals_; }

 private:
  double bound(int r) const {
    const auto& gl = goals_[static_cast<std::size_t>(r)];
    return gl.target.tolerance / mission::element_unit(gl.element);
  }
  std::vector<mission::ElementGoal> goals_;
  double mu_;
};

}  // namespace trajopt::collocation
