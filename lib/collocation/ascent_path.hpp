#pragma once
// Path constraints of an ascent collocation phase (docs/formulation.md §11): at every collocation
// point the altitude above a floor (the model's impact surface, and target.min_altitude_m after
// the vertical rise), the dynamic pressure below target.max_dynamic_pressure_pa and the sensed
// acceleration below target.max_acceleration_mps2 — the quantities of docs/formulation.md §10,
// computed as AscentSystem::path_sample does over the phase's right-hand side, with dual numbers for
// their exact Jacobian. Rows: (h − floor)/1 km ≥ 0, (q − limit)/1 kPa ≤ 0, (a − limit)/1 m/s² ≤ 0.
#include <memory>
#include <optional>
#include <vector>

#include "collocation/problem.hpp"
#include "ode/ascent.hpp"

namespace trajopt::collocation {

struct AscentPathLimits {
  std::optional<double> min_altitude_m, max_dynamic_pressure_pa, max_acceleration_mps2;
  bool any() const { return min_altitude_m || max_dynamic_pressure_pa || max_acceleration_mps2; }
};

class AscentPathConstraints final : public PointConstraints {
 public:
  // sys: flown with the `angles` law whose elevation and azimuth are the controls (as
  // AscentPhaseDynamics); mode: the phase's.
  AscentPathConstraints(std::shared_ptr<const ode::AscentSystem> sys, const ode::AscentMode& mode,
                        const AscentPathLimits& limits);
  int size() const override { return static_cast<int>(rows_.size()); }
  double lower(int r) const override;
  double upper(int r) const override;
  void evaluate(double t, const double* x, const double* u, double* c, double* jac) const override;

  static constexpr double altitude_unit_m = 1000.0, dynamic_pressure_unit_pa = 1000.0, acceleration_unit_mps2 = 1.0;

 private:
  enum class Kind { altitude, dynamic_pressure, acceleration };
  struct Row {
    Kind kind;
    double limit;
  };
  std::shared_ptr<const ode::AscentSystem> sys_;
  ode::AscentMode mode_;
  double thrust_n_ = 0;
  std::vector<Row> rows_;
};

}  // namespace trajopt::collocation
