#include "collocation/ascent_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

#include "collocation/ascent_dynamics.hpp"
#include "collocation/ascent_path.hpp"
#include "collocation/hermite_simpson.hpp"
#include "collocation/ipopt_adapter.hpp"
#include "collocation/nlp.hpp"
#include "core/constants.hpp"
#include "core/elements.hpp"
#include "core/frames.hpp"
#include "mission/ascent_from_scenario.hpp"
#include "mission/program_evaluation.hpp"
#include "mission/propagation_run.hpp"
#include "mission/systems.hpp"
#include "mission/trajectory_rows.hpp"

namespace trajopt::collocation {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();
constexpr int nx = ode::AscentSystem::N;

[[noreturn]] void unrefinable(const std::string& why) {
  throw std::invalid_argument("optimiser.refine: collocation: " + why);
}

// The thrust direction of the scenario's own steering at (t, x) in mode m: the thrust
// acceleration is the right-hand side minus that of the same mode with nothing burning.
Vec3<double> flown_thrust_direction(const ode::AscentSystem& sys, double t, const double* x, const ode::AscentMode& m) {
  std::array<double, nx> f{}, c{};
  sys.rhs(t, x, f.data(), m);
  ode::AscentMode coast = m;
  coast.burn = -1;
  coast.stage = -1;
  coast.groups = 0;
  sys.rhs(t, x, c.data(), coast);
  const Vec3<double> a{f[3] - c[3], f[4] - c[4], f[5] - c[5]};
  const double n = norm(a);
  return n > 0 ? a / n : Vec3<double>{0, 0, 0};
}

// The trajectory row at time t on the given side of an event there (rows at an event: before,
// then after).
const output::TrajectoryRow& row_at(const std::vector<output::TrajectoryRow>& rows, double t, bool after) {
  const double tol = 1e-9 * std::max(1.0, std::abs(t));
  const output::TrajectoryRow* hit = nullptr;
  for (const auto& r : rows) {
    if (std::abs(r.t_s - t) > tol) continue;
    if (!hit || after) hit = &r;
  }
  if (!hit) unrefinable(fmt::format("the guess propagation has no state at t = {} s", t));
  return *hit;
}

std::array<double, nx> state_of(const output::TrajectoryRow& r) {
  return {r.x_m, r.y_m, r.z_m, r.vx_mps, r.vy_mps, r.vz_mps, r.mass_kg};
}

// The path constraints of a phase from t0 in mode m: the altitude never below the model's impact
// surface (the parametrised problem's propagation ends there as a failure) nor, after the vertical
// rise, below target.min_altitude_m; the target's q and acceleration limits.
std::shared_ptr<const PointConstraints> path_constraints(const scenario::Scenario& s, const ode::AscentSystem& flown,
                                                         std::shared_ptr<const ode::AscentSystem> sys,
                                                         const ode::AscentMode& m, double t0) {
  AscentPathLimits l;
  const auto& end = flown.config().end;
  if (end.stop_at_impact) l.min_altitude_m = flown.config().launch.altitude_m - end.impact_margin_m;
  if (s.target) {
    const bool after_rise = t0 + 1e-9 * std::max(1.0, t0) >= flown.rise_end_s();
    if (s.target->min_altitude_m && after_rise)
      l.min_altitude_m = std::max(l.min_altitude_m.value_or(-inf), *s.target->min_altitude_m);
    l.max_dynamic_pressure_pa = s.target->max_dynamic_pressure_pa;
    l.max_acceleration_mps2 = s.target->max_acceleration_mps2;
  }
  if (!l.any()) return nullptr;
  return std::make_shared<AscentPathConstraints>(std::move(sys), m, l);
}

}  // namespace

AscentCollocation ascent_collocation(const scenario::Scenario& s, const std::vector<double>& x,
                                     const AscentRefineOptions& options) {
  if (!s.program_mode()) unrefinable("needs a scenario in program mode (a design section)");
  if (s.design->objective != scenario::Objective::max_final_mass)
    unrefinable("supports design.objective max_final_mass only");
  if (!s.target || !s.target->elements) unrefinable("needs target.elements");
  if (s.propagation.stop_at != scenario::StopAt::cutoff) unrefinable("needs propagation.stop_at: cutoff");
  if (x.size() != s.design->variables.size()) unrefinable("design point of the wrong size");
  const scenario::Scenario c = mission::program_scenario(s, x.data());
  const ode::AscentSystem flown(mission::ascent_config_explicit(c));
  const double t_end = flown.config().end.end_time_s;
  if (!std::isfinite(t_end)) unrefinable("no finite end time");

  // The same configuration with every guidance phase flown by the `angles` law (its angles are
  // the controls, passed to the right-hand side).
  ode::AscentConfig cc = flown.config();
  for (auto& ph : cc.phases) {
    ph.law = models::SteeringLaw::angles;
    ph.elevation = models::AngleProgram::constant(0.0);
    ph.azimuth = models::AngleProgram::constant(0.0);
  }
  AscentCollocation ac;
  auto sys = std::make_shared<const ode::AscentSystem>(cc);
  ac.system = sys;

  // Phases: between consecutive time events of that configuration (phase starts, burn starts and
  // ends, jettisons, separations: every kink the model has in time).
  std::vector<double> bounds{0.0};
  for (double e : sys->time_events())
    if (e < t_end - 1e-9 * std::max(1.0, t_end)) bounds.push_back(e);
  bounds.push_back(t_end);
  const int np = static_cast<int>(bounds.size()) - 1;

  // The final time is free when a design variable is the duration of the last burn.
  auto& P = ac.problem;
  P.states = nx;
  P.controls = 2;
  for (double b : bounds) P.times.push_back({b, false, 0, 0});
  {
    std::size_t last = 0;
    for (std::size_t i = 1; i < c.burns.size(); ++i)
      if (c.burns[i].start_s + c.burns[i].duration_s > c.burns[last].start_s + c.burns[last].duration_s) last = i;
    for (const auto& v : s.design->variables)
      if (const auto* d = std::get_if<scenario::BurnDuration>(&v.target); d && d->burn == last && !c.burns.empty()) {
        const double start = c.burns[last].start_s;
        auto& tf = P.times.back();
        tf.free = true;
        tf.lower = std::max(start + v.lower, bounds[bounds.size() - 2]);
        tf.upper = start + v.upper;
        if (!(tf.lower <= tf.value && tf.value <= tf.upper)) unrefinable("the cutoff lies outside its bounds");
      }
  }

  // Initial meshes and the guess propagation sampled at every collocation point.
  std::vector<Mesh> meshes;
  std::vector<double> sample_times;
  for (int p = 0; p < np; ++p) {
    const double d = bounds[p + 1] - bounds[p];
    meshes.push_back(Mesh::uniform(std::max(4, static_cast<int>(std::ceil(d / options.initial_interval_s)))));
    for (int j = 0; j < meshes.back().points(); ++j) sample_times.push_back(bounds[p] + meshes.back().point_tau(j) * d);
  }
  std::sort(sample_times.begin(), sample_times.end());
  sample_times.erase(std::unique(sample_times.begin(), sample_times.end()), sample_times.end());
  const auto x0 = flown.initial_state();
  const mission::PropagationReport rep = mission::run_propagation(
      flown, c.integrator, 0.0, mission::to_state<nx>(x0), t_end, 0.0, true, sample_times);
  if (!rep.success() || std::abs(rep.final_time_s - t_end) > 1e-9 * std::max(1.0, t_end))
    unrefinable(fmt::format("the guess propagation failed: {}", rep.message));

  // Names: the guidance phase's, numbered when it spans several collocation phases.
  std::map<int, int> spans;
  std::vector<int> guidance_of;
  for (int p = 0; p < np; ++p) {
    const double tm = 0.5 * (bounds[p] + bounds[p + 1]);
    const ode::AscentMode m = sys->initial_mode(tm, x0.data());
    guidance_of.push_back(m.phase);
    ++spans[m.phase];
  }
  std::map<int, int> seen;
  const double mu = s.body.mu_m3ps2;
  const auto& stg = s.vehicle.stages;
  ac.mass_reference_kg = s.vehicle.payload_kg + (stg.empty() ? 0.0 : stg.back().inert_kg);
  if (!(ac.mass_reference_kg > 0)) ac.mass_reference_kg = 1.0;

  ac.guess.times = bounds;
  const auto& el = *s.target->elements;
  const bool plane_targeted = el.inclination_deg || el.raan_deg;
  double previous_azimuth = std::nan("");
  for (int p = 0; p < np; ++p) {
    const auto& mesh = meshes[static_cast<std::size_t>(p)];
    const double t0 = bounds[p], t1 = bounds[p + 1], dt = 1e-7 * (t1 - t0);
    PhaseSolution g;
    std::vector<ode::AscentMode> point_modes;
    for (int j = 0; j < mesh.points(); ++j) {
      const double t = t0 + mesh.point_tau(j) * (t1 - t0);
      const auto xs = state_of(row_at(rep.trajectory, t, j == 0));
      g.x.insert(g.x.end(), xs.begin(), xs.end());
      const double tm = std::clamp(t, t0 + dt, t1 - dt);  // the mode inside this phase
      point_modes.push_back(sys->initial_mode(tm, xs.data()));
      const Vec3<double> u = flown_thrust_direction(flown, tm, xs.data(), flown.initial_mode(tm, xs.data()));
      const auto f = frames::local_neu(Vec3<double>{xs[0], xs[1], xs[2]});
      const double un = dot(u, f.north), ue = dot(u, f.east), uu = dot(u, f.up);
      const double elevation = norm(u) > 0 ? std::atan2(uu, std::hypot(un, ue)) : 0.0;
      double azimuth = std::hypot(un, ue) > 1e-9 ? std::atan2(ue, un) : std::nan("");  // undefined when vertical
      if (std::isfinite(azimuth) && std::isfinite(previous_azimuth))
        azimuth = previous_azimuth + std::remainder(azimuth - previous_azimuth, constants::two_pi);
      if (std::isfinite(azimuth)) previous_azimuth = azimuth;
      g.u.insert(g.u.end(), {elevation, azimuth});
    }
    // The phase's mode, and no state-dependent kink inside it along the guess (the atmosphere
    // and C_D enter the right-hand side only through the drag).
    const ode::AscentMode mode = point_modes[point_modes.size() / 2];
    const bool mach_dependent = sys->drag_coefficient().depends_on_mach();
    for (const auto& m : point_modes)
      if (mode.drag_on && (m.atmosphere_section != mode.atmosphere_section ||
                           (mach_dependent && m.cd_segment != mode.cd_segment)))
        unrefinable(fmt::format("the guess crosses an atmosphere section or C_D(Mach) segment boundary between "
                                "{} s and {} s: state-dependent model kinks inside a phase are not handled",
                                t0, t1));
    ac.modes.push_back(mode);
    Phase ph;
    const int gi = guidance_of[static_cast<std::size_t>(p)];
    ph.name = cc.phases[static_cast<std::size_t>(gi)].name;
    if (spans[gi] > 1) ph.name += fmt::format(".{}", ++seen[gi]);
    ph.dynamics = std::make_shared<AscentPhaseDynamics>(sys, mode);
    ph.mesh = mesh;
    ph.state_lower.assign(nx, -inf);
    ph.state_upper.assign(nx, inf);
    ph.state_lower[6] = ac.mass_reference_kg;  // never below the empty last stage with its payload
    ph.controls_fixed = mode.burn < 0 && mode.groups == 0;  // a coast: the direction does nothing
    // No target on the orbit plane: the azimuth is held at the scenario's own steering (a
    // rotation of the ascent about the launch vertical changes only the body-rotation gain, a
    // nearly flat direction that the solver wanders along; docs/formulation.md §11).
    if (!plane_targeted) ph.controls_held = {false, true};
    ph.path = path_constraints(s, flown, sys, mode, t0);
    ph.control_lower = {-0.5 * constants::pi, -inf};
    ph.control_upper = {0.5 * constants::pi, inf};
    ac.phase_names.push_back(ph.name);
    P.phases.push_back(std::move(ph));
    ac.guess.phases.push_back(std::move(g));
  }
  // Azimuths undefined on the way up (vertical thrust): the next defined one, else 90°.
  {
    double next = 0.5 * constants::pi;
    for (int p = np - 1; p >= 0; --p) {
      auto& u = ac.guess.phases[static_cast<std::size_t>(p)].u;
      for (int j = static_cast<int>(u.size()) / 2 - 1; j >= 0; --j) {
        if (std::isfinite(u[2 * j + 1]))
          next = u[2 * j + 1];
        else
          u[2 * j + 1] = next;
      }
    }
  }
  // Jumps: the model's own event action at each boundary (jettison, staging).
  for (int b = 1; b < np; ++b) {
    const auto before = state_of(row_at(rep.trajectory, bounds[b], false));
    const double tb = bounds[b];
    ode::AscentMode m = sys->initial_mode(tb - 1e-7 * (bounds[b] - bounds[b - 1]), before.data());
    auto after = before;
    sys->on_time_event(tb, after.data(), m);
    std::vector<double> jump(nx);
    for (int i = 0; i < nx; ++i) jump[i] = after[i] - before[i];
    P.jumps.push_back(std::move(jump));
  }
  P.initial_state.assign(x0.begin(), x0.end());
  auto target = std::make_shared<const ElementConstraints>(mission::element_goals(*s.target->elements), mu);
  ac.target = target;
  P.final_constraints = target;
  P.objective_weights.assign(nx, 0.0);
  P.objective_weights[6] = -1.0 / ac.mass_reference_kg;
  const double R = s.body.radius_m;
  const double V = std::sqrt(mu / R);
  P.state_scale = {R, R, R, V, V, V, flown.config().initial_mass_kg};
  P.control_scale = {1.0, 1.0};
  P.time_scale = t_end;
  ac.guess_final_mass_kg = rep.final_x[6];
  ac.guess_final_time_s = rep.final_time_s;
  P.validate();
  return ac;
}

namespace {

// The refined steering of sol (on the meshes of p): the controls' quadratics sampled at 1/q_n of
// every interval become piecewise-linear `angles` programmes, one guidance phase per collocation
// phase, within (h/q_n)²/8·|u''| of them (docs/formulation.md §11); the last burn ends at the
// refined cutoff.
ode::AscentConfig refined_steering(const AscentCollocation& ac, const Problem& p, const Solution& sol) {
  constexpr int q_n = 32;
  ode::AscentConfig c = ac.system->config();
  c.phases.clear();
  for (std::size_t q = 0; q < p.phases.size(); ++q) {
    const auto& mesh = p.phases[q].mesh;
    const auto& ph = sol.phases[q];
    const double t0 = sol.times[q], t1 = sol.times[q + 1];
    models::GuidancePhase gp;
    gp.name = ac.phase_names[q];
    gp.start_s = t0;
    gp.law = models::SteeringLaw::angles;
    gp.thrust_n = ac.system->config().phases[static_cast<std::size_t>(ac.modes[q].phase)].thrust_n;
    gp.elevation.time_s.clear();
    gp.elevation.angle_deg.clear();
    gp.azimuth = gp.elevation;
    for (int k = 0; k < mesh.intervals(); ++k) {
      const double ta = t0 + mesh.tau[k] * (t1 - t0), tb = t0 + mesh.tau[k + 1] * (t1 - t0);
      for (int i = 0; i < q_n || (i == q_n && k + 1 == mesh.intervals()); ++i) {
        double u[2];
        const double sq = static_cast<double>(i) / q_n;
        quadratic_control(2, sq, &ph.u[2 * (2 * k)], &ph.u[2 * (2 * k + 1)], &ph.u[2 * (2 * k + 2)], u);
        const double t = ta + sq * (tb - ta);
        gp.elevation.time_s.push_back(t);
        gp.elevation.angle_deg.push_back(u[0] / constants::deg);
        gp.azimuth.time_s.push_back(t);
        gp.azimuth.angle_deg.push_back(u[1] / constants::deg);
      }
    }
    c.phases.push_back(std::move(gp));
  }
  const int last_burn = ac.modes.back().burn;
  if (last_burn < 0) throw std::invalid_argument("the last phase does not burn");
  auto& b = c.burns[static_cast<std::size_t>(last_burn)];
  b.duration_s = sol.times.back() - b.start_s;
  c.end.end_time_s = sol.times.back();
  return c;
}

// The final state and the path extrema (docs/formulation.md §10) of the refined steering flown by
// DOPRI8(7) at rtol 1e-12; throws on failure.
struct Flight {
  std::vector<double> final_x;
  ode::PathExtremaValues path;
};
Flight fly_refined(const scenario::Scenario& s, const AscentCollocation& ac, const Problem& p, const Solution& sol) {
  const ode::AscentSystem vsys(refined_steering(ac, p, sol));
  scenario::Integrator integ = s.integrator;
  integ.method = scenario::Method::dopri87;
  integ.rtol = 1e-12;
  ode::AscentOutcome outcome;
  outcome.track_path = true;
  const mission::PropagationReport rep =
      mission::run_propagation(vsys, integ, 0.0, mission::to_state<nx>(vsys.initial_state()), sol.times.back(), 0.0,
                               false, std::span<const double>{}, false, nullptr, std::function<void(double)>{}, false,
                               static_cast<integrators::Trace<ode::AscentSystem>*>(nullptr), &outcome);
  if (!rep.success() || rep.final_x.size() != static_cast<std::size_t>(nx))
    throw std::runtime_error("propagation " + rep.message);
  return {rep.final_x, outcome.path_values()};
}

const double* final_state(const Solution& sol) {
  const auto& last = sol.phases.back().x;
  return &last[last.size() - nx];
}

}  // namespace

AscentRefinement refine_ascent(const scenario::Scenario& s, const std::vector<double>& x,
                               const AscentRefineOptions& options) {
  const double cpu0 = mission::process_cpu_seconds();
  const AscentCollocation ac = ascent_collocation(s, x, options);
  AscentRefinement out;
  out.guess_final_mass_kg = ac.guess_final_mass_kg;
  out.guess_final_time_s = ac.guess_final_time_s;
  RefineSettings set;
  set.error_tolerance = options.error_tolerance;
  set.objective_tolerance = options.objective_tolerance_kg / ac.mass_reference_kg;
  set.max_mesh_iterations = options.max_mesh_iterations;
  RefineResult r = refine(ac.problem, ac.guess, set);
  out.success = r.success;
  out.message = r.message;
  out.log = r.log;

  // Verification: the refined steering re-propagated. The collocation's own discretisation error
  // (and that of the sampled steering) moves the re-propagated elements a little off the
  // collocation's; a solution on the edge of a tolerance then lands just outside it. Where it
  // does, the targets are shifted by that bias and the last mesh solved again from its solution
  // (at most twice): the re-propagated orbit is what has to be within tolerance.
  const auto& goals = ac.target->goals();
  auto slack = [&](std::size_t k) { return s.optimiser.constraint_tolerance * mission::element_unit(goals[k].element); };
  std::vector<double> propagated;
  auto fly = [&] {
    propagated.clear();
    out.verification.clear();
    try {
      const Flight f = fly_refined(s, ac, r.problem, r.solution);
      out.propagated_final_mass_kg = f.final_x[6];
      out.propagated_path = f.path;
      propagated = ac.target->values(f.final_x.data());
    } catch (const std::exception& e) {
      out.verification = std::string("the re-propagation failed: ") + e.what();
    }
  };
  auto outside = [&] {
    for (std::size_t k = 0; k < goals.size(); ++k)
      if (!(std::abs(propagated[k] - goals[k].target.value) <= goals[k].target.tolerance + slack(k))) return true;
    return false;
  };
  fly();
  std::vector<mission::ElementGoal> aimed = goals;
  for (int correction = 1; correction <= 2 && out.success && !propagated.empty() && outside(); ++correction) {
    const std::vector<double> achieved = ac.target->values(final_state(r.solution));
    for (std::size_t k = 0; k < goals.size(); ++k) aimed[k].target.value -= propagated[k] - achieved[k];
    Problem q = r.problem;
    q.final_constraints = std::make_shared<const ElementConstraints>(aimed, s.body.mu_m3ps2);
    const Nlp nlp(q, r.solution);
    const IpoptReport rep = solve_with_ipopt(nlp, nlp.start(), set.ipopt);
    MeshIteration log = r.log.back();
    log.iteration = static_cast<int>(r.log.size()) + 1;
    log.objective = nlp.objective(rep.z.data());
    log.objective_change = log.objective - r.log.back().objective;
    log.ipopt_iterations = rep.iterations;
    log.cpu_s = rep.cpu_s;
    log.status = "target_bias_correction:" + rep.status;
    r.log.push_back(log);
    out.log = r.log;
    if (!rep.success) {
      out.success = false;
      out.message = fmt::format("target bias correction {}: Ipopt did not converge ({})", correction, rep.status);
      break;
    }
    r.solution = nlp.solution(rep.z.data());
    const auto errors = mesh_errors(r.problem, r.solution);
    out.log.back().max_error = 0;
    for (const auto& e : errors)
      for (double v : e) out.log.back().max_error = std::max(out.log.back().max_error, v);
    r.log.back().max_error = out.log.back().max_error;
    fly();
  }

  const Solution& sol = r.solution;
  const int np = static_cast<int>(r.problem.phases.size());
  out.final_mass_kg = final_state(sol)[6];
  out.final_time_s = sol.times.back();
  // Rows at every collocation point, and the controls as directions.
  for (int p = 0; p < np; ++p) {
    const auto& mesh = r.problem.phases[p].mesh;
    const auto& ph = sol.phases[p];
    const double t0 = sol.times[p], t1 = sol.times[p + 1];
    for (int j = 0; j < mesh.points(); ++j) {
      const double t = t0 + mesh.point_tau(j) * (t1 - t0);
      Eigen::Matrix<double, nx, 1> xs;
      for (int i = 0; i < nx; ++i) xs[i] = ph.x[j * nx + i];
      output::TrajectoryRow row = mission::trajectory_row(*ac.system, t, xs, ac.modes[p]);
      row.phase = ac.phase_names[p];
      out.trajectory.push_back(row);
      const double el = ph.u[2 * j], az = ph.u[2 * j + 1];
      const Vec3<double> u = models::thrust_direction_angles(Vec3<double>{xs[0], xs[1], xs[2]}, el, az);
      out.controls.push_back({t, ac.phase_names[p], u.x, u.y, u.z, el / constants::deg,
                              std::remainder(az / constants::deg, 360.0)});
    }
  }
  const std::vector<double> achieved = ac.target->values(final_state(sol));
  out.verified = !propagated.empty();
  for (std::size_t k = 0; k < goals.size(); ++k) {
    ElementMiss m;
    m.name = mission::element_name(goals[k].element);
    m.target = goals[k].target.value;
    m.tolerance = goals[k].target.tolerance;
    m.collocation = achieved[k];
    m.propagated = propagated.empty() ? std::nan("") : propagated[k];
    // feasible as the parametrised problem judges it: within the tolerance plus
    // optimiser.constraint_tolerance of the element's unit
    if (!propagated.empty() && !(std::abs(m.propagated - m.target) <= m.tolerance + slack(k))) {
      out.verified = false;
      out.verification += fmt::format("{}{} re-propagated {} is {:.3g} from the target {} (tolerance {})",
                                      out.verification.empty() ? "" : "; ", m.name, m.propagated,
                                      m.propagated - m.target, m.target, m.tolerance);
    }
    out.elements.push_back(m);
  }
  // The path limits on the re-propagation's located extrema, as the parametrised problem judges
  // them (the minimum altitude is checked at the collocation points only: the re-propagation's
  // minimum includes the pad).
  if (s.target && !propagated.empty()) {
    auto check = [&](const char* name, const std::optional<double>& limit, double value, double unit) {
      if (limit && !(value <= *limit + s.optimiser.constraint_tolerance * unit)) {
        out.verified = false;
        out.verification += fmt::format("{}re-propagated {} {} is above the limit {}", out.verification.empty() ? "" : "; ",
                                        name, value, *limit);
      }
    };
    check("max_dynamic_pressure", s.target->max_dynamic_pressure_pa, out.propagated_path.max_dynamic_pressure_pa,
          AscentPathConstraints::dynamic_pressure_unit_pa);
    check("max_acceleration", s.target->max_acceleration_mps2, out.propagated_path.max_sensed_acceleration_mps2,
          AscentPathConstraints::acceleration_unit_mps2);
  }
  out.cpu_s = mission::process_cpu_seconds() - cpu0;
  return out;
}

output::CsvTable controls_table(const std::vector<ControlRow>& rows) {
  output::CsvTable t({"t_s", "phase", "ux", "uy", "uz", "pitch_deg", "yaw_deg"});
  for (const auto& r : rows) {
    t.add(r.t_s).add(r.phase).add(r.ux).add(r.uy).add(r.uz).add(r.pitch_deg).add(r.yaw_deg);
    t.end_row();
  }
  return t;
}

output::CsvTable refine_log_table(const std::vector<MeshIteration>& rows) {
  output::CsvTable t({"mesh_iteration", "intervals", "phase_intervals", "variables", "constraints", "jacobian_nonzeros",
                      "objective", "objective_change", "max_relative_error", "ipopt_iterations", "cpu_s", "status"});
  for (const auto& r : rows) {
    std::string per;
    for (int k : r.phase_intervals) per += (per.empty() ? "" : " ") + std::to_string(k);
    t.add(r.iteration).add(r.intervals).add(per).add(r.variables).add(r.constraints).add(r.nonzeros);
    t.add(r.objective).add(r.objective_change).add(r.max_error).add(r.ipopt_iterations).add(r.cpu_s).add(r.status);
    t.end_row();
  }
  return t;
}

}  // namespace trajopt::collocation
