#include "collocation/orbit_target.hpp"

#include <cmath>

#include "core/constants.hpp"

namespace trajopt::collocation {
namespace {

using D = Dual<6>;

// The goal's element in its unit (m, 1, deg), angles within 180° of the target.
D element_of(const mission::ElementGoal& g, const OrbitElements<D>& el) {
  auto angle = [&](const D& rad) {
    const D deg = rad / constants::deg;
    return deg + (std::remainder(deg.v - g.target.value, 360.0) - (deg.v - g.target.value));
  };
  switch (g.element) {
    case mission::Element::semi_major_axis: return el.semi_major_axis;
    case mission::Element::eccentricity: return el.eccentricity;
    case mission::Element::inclination: return el.inclination / constants::deg;
    case mission::Element::raan: return angle(el.raan);
    case mission::Element::arg_periapsis: return angle(el.arg_periapsis);
  }
  return D(std::nan(""));
}

std::vector<D> dual_values(const std::vector<mission::ElementGoal>& goals, const double* x, double mu) {
  const Vec3<D> r{D::variable(x[0], 0), D::variable(x[1], 1), D::variable(x[2], 2)};
  const Vec3<D> v{D::variable(x[3], 3), D::variable(x[4], 4), D::variable(x[5], 5)};
  const OrbitElements<D> el = orbit_elements(r, v, mu);
  std::vector<D> out;
  for (const auto& g : goals) out.push_back(element_of(g, el));
  return out;
}

}  // namespace

void ElementConstraints::evaluate(const double* x, double* g, double* jac) const {
  const int n = 7;  // the ascent state: r, v, m (the mass does not enter)
  const std::vector<D> d = dual_values(goals_, x, mu_);
  for (std::size_t k = 0; k < goals_.size(); ++k) {
    const double unit = mission::element_unit(goals_[k].element);
    g[k] = (d[k].v - goals_[k].target.value) / unit;
    if (!jac) continue;
    for (int i = 0; i < n; ++i) jac[k * n + i] = i < 6 ? d[k].d[i] / unit : 0.0;
  }
}

std::vector<double> ElementConstraints::values(const double* x) const {
  std::vector<double> out;
  for (const D& d : dual_values(goals_, x, mu_)) out.push_back(d.v);
  return out;
}

}  // namespace trajopt::collocation
