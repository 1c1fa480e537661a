#include "collocation/ascent_path.hpp"

#include <array>
#include <limits>
#include <type_traits>

#include "collocation/dynamics.hpp"

namespace trajopt::collocation {
namespace {
constexpr double inf = std::numeric_limits<double>::infinity();
constexpr int nx = ode::AscentSystem::N;
constexpr int max_rows = 3;

// Dynamic pressure [Pa], sensed acceleration [m/s²] and altitude [m] of the state x whose rate is
// dxdt, in mode m, over any scalar: the quantities of AscentSystem::path_sample (docs/formulation.md
// §10) from the same model functions.
template <class S>
std::array<S, 3> path_quantities(const ode::AscentSystem& sys, const S* x, const S* dxdt, const ode::AscentMode& m) {
  const auto& body = sys.config().body;
  const Vec3<S> r{x[0], x[1], x[2]}, v{x[3], x[4], x[5]};
  const Vec3<S> sensed = Vec3<S>{dxdt[3], dxdt[4], dxdt[5]} - models::gravity_acceleration(r, body.gravity);
  const S acc = sm::sqrt(squared_norm(sensed));
  const S h = norm(r) - body.reference_radius_m;
  S q(0.0);
  if (sys.atmosphere().has_density())
    q = models::dynamic_pressure(sys.atmosphere().density(h, m.atmosphere_section),
                                 squared_norm(frames::ground_velocity(r, v, body.rotation_rate_radps)));
  return {q, acc, h};
}

}  // namespace

AscentPathConstraints::AscentPathConstraints(std::shared_ptr<const ode::AscentSystem> sys, const ode::AscentMode& mode,
                                             const AscentPathLimits& limits)
    : sys_(std::move(sys)), mode_(mode) {
  const auto& ph = sys_->config().phases[static_cast<std::size_t>(mode_.phase)];
  thrust_n_ = ph.thrust_n ? *ph.thrust_n : 0.0;
  if (limits.min_altitude_m) rows_.push_back({Kind::altitude, *limits.min_altitude_m});
  if (limits.max_dynamic_pressure_pa) rows_.push_back({Kind::dynamic_pressure, *limits.max_dynamic_pressure_pa});
  if (limits.max_acceleration_mps2) rows_.push_back({Kind::acceleration, *limits.max_acceleration_mps2});
}

double AscentPathConstraints::lower(int r) const {
  return rows_[static_cast<std::size_t>(r)].kind == Kind::altitude ? 0.0 : -inf;
}
double AscentPathConstraints::upper(int r) const {
  return rows_[static_cast<std::size_t>(r)].kind == Kind::altitude ? inf : 0.0;
}

void AscentPathConstraints::evaluate(double t, const double* x, const double* u, double* c, double* jac) const {
  double all[max_rows];
  double all_jac[max_rows * (nx + 3)];
  auto f = [this](const auto& tt, const auto* xx, const auto* uu, auto* out) {
    using S = std::decay_t<decltype(tt)>;
    const ode::AscentPhaseValues<S> pv{S(thrust_n_), uu[0], uu[1]};
    S dx[nx];
    sys_->rhs(tt, xx, dx, mode_, &pv);
    const auto [q, acc, h] = path_quantities(*sys_, xx, dx, mode_);
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      const Row& row = rows_[r];
      out[r] = row.kind == Kind::altitude           ? (h - row.limit) / altitude_unit_m
               : row.kind == Kind::dynamic_pressure ? (q - row.limit) / dynamic_pressure_unit_pa
                                                    : (acc - row.limit) / acceleration_unit_mps2;
    }
    for (std::size_t r = rows_.size(); r < max_rows; ++r) out[r] = S(0.0);
  };
  evaluate_with_duals<nx, 2, decltype(f), max_rows>(f, t, x, u, all, jac ? all_jac : nullptr);
  constexpr int cols = nx + 3;
  for (int r = 0; r < size(); ++r) {
    c[r] = all[r];
    if (jac)
      for (int k = 0; k < cols; ++k) jac[r * cols + k] = all_jac[r * cols + k];
  }
}

}  // namespace trajopt::collocation
