#include "scenario/design.hpp"

#include <charconv>
#include <cstdio>
#include <cmath>
#include <limits>

#include "scenario/scenario.hpp"

namespace trajopt::scenario {
namespace {

std::vector<std::string_view> split(std::string_view key) {
  std::vector<std::string_view> parts;
  for (std::size_t p = 0;;) {
    const std::size_t q = key.find('.', p);
    parts.push_back(key.substr(p, q == std::string_view::npos ? std::string_view::npos : q - p));
    if (q == std::string_view::npos) return parts;
    p = q + 1;
  }
}

// A 1-based index "1".."n" as 0-based, or nullopt (why says what is wrong).
std::optional<std::size_t> index(std::string_view text, std::size_t n, const char* what, std::string& why) {
  std::size_t k = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), k);
  if (ec != std::errc() || end != text.data() + text.size() || k < 1 || k > n) {
    why = std::string(what) + " '" + std::string(text) + "' does not exist (" + what + "s are numbered 1.." +
          std::to_string(n) + ")";
    return std::nullopt;
  }
  return k - 1;
}

const char* angle_key(AngleField f) {
  switch (f) {
    case AngleField::elevation: return "elevation_deg";
    case AngleField::azimuth: return "azimuth_deg";
    case AngleField::epsilon: return "epsilon_deg";
    case AngleField::psi: return "psi_deg";
  }
  return "";
}

AngleProgram& angle_of(Phase& p, AngleField f) {
  switch (f) {
    case AngleField::elevation: return p.elevation_deg;
    case AngleField::azimuth: return p.azimuth_deg;
    case AngleField::epsilon: return p.epsilon_deg;
    case AngleField::psi: return p.psi_deg;
  }
  return p.elevation_deg;
}

const char* const bindable =
    "bindable keys: burns.N.start_s, burns.N.duration_s, guidance.phases.N.until_s, guidance.phases.N.<angle>_deg "
    "(a constant angle) or guidance.phases.N.<angle>_deg.deg.K (node K of a programme), guidance.phases.N.tan_a, "
    "guidance.phases.N.tan_b_per_s, vehicle.stages.N.thrust_n (vacuum_thrust_n)";

}  // namespace

std::optional<Binding> resolve_binding(std::string_view key, const Scenario& s, std::string& why) {
  const auto k = split(key);
  auto unbindable = [&]() -> std::optional<Binding> {
    why = "'" + std::string(key) + "' is not a numeric quantity a design variable can bind (" + bindable + ")";
    return std::nullopt;
  };
  if (k.size() == 3 && k[0] == "burns") {
    const auto i = index(k[1], s.burns.size(), "burn", why);
    if (!i) return std::nullopt;
    if (k[2] == "start_s") return BurnStart{*i};
    if (k[2] == "duration_s") return BurnDuration{*i};
    return unbindable();
  }
  if (k.size() == 3 && k[0] == "vehicle" && k[1] == "stages") return unbindable();
  if (k.size() == 4 && k[0] == "vehicle" && k[1] == "stages") {
    const auto i = index(k[2], s.vehicle.stages.size(), "stage", why);
    if (!i) return std::nullopt;
    if (k[3] != "thrust_n" && k[3] != "vacuum_thrust_n") return unbindable();
    const Stage& st = s.vehicle.stages[*i];
    const bool vacuum = k[3] == "vacuum_thrust_n";
    if (vacuum != st.nozzle_exit_area_m2.has_value()) {
      why = "stage " + std::string(k[2]) + (vacuum ? " gives thrust_n: bind vehicle.stages." : " gives vacuum_thrust_n: bind vehicle.stages.") +
            std::string(k[2]) + (vacuum ? ".thrust_n" : ".vacuum_thrust_n");
      return std::nullopt;
    }
    if (!st.thrust_table.empty()) {
      why = "stage " + std::string(k[2]) + " has a thrust_table: its thrust_n is not used";
      return std::nullopt;
    }
    return StageThrust{*i, vacuum};
  }
  if (k.size() >= 4 && k[0] == "guidance" && k[1] == "phases") {
    const auto i = index(k[2], s.guidance.phases.size(), "phase", why);
    if (!i) return std::nullopt;
    const Phase& ph = s.guidance.phases[*i];
    const std::string steering(to_string(ph.steering));
    if (k.size() == 4 && k[3] == "until_s") {
      if (!std::isfinite(ph.until_s)) {
        why = "phase " + std::string(k[2]) + " has no until_s (the last phase lasts to the end)";
        return std::nullopt;
      }
      return PhaseEnd{*i};
    }
    if (k.size() == 4 && (k[3] == "tan_a" || k[3] == "tan_b_per_s")) {
      if (ph.steering != Steering::linear_tangent) {
        why = "phase " + std::string(k[2]) + " steers '" + steering + "': " + std::string(k[3]) +
              " belongs to steering linear_tangent";
        return std::nullopt;
      }
      if (k[3] == "tan_a") return TangentOffset{*i};
      return TangentRate{*i};
    }
    for (AngleField f : {AngleField::elevation, AngleField::azimuth, AngleField::epsilon, AngleField::psi}) {
      if (k[3] != angle_key(f)) continue;
      const AngleProgram& a = angle_of(const_cast<Phase&>(ph), f);  // read only
      if (!a.used()) {
        why = "phase " + std::string(k[2]) + " (steering '" + steering + "') does not use " + angle_key(f);
        return std::nullopt;
      }
      if (k.size() == 4) {
        if (!a.is_constant()) {
          why = std::string(angle_key(f)) + " of phase " + std::string(k[2]) + " is a programme: bind one node, " +
                std::string(key) + ".deg.K";
          return std::nullopt;
        }
        return AngleNode{*i, f, 0, true};
      }
      if (k.size() == 6 && k[4] == "deg") {
        if (a.is_constant()) {
          why = std::string(angle_key(f)) + " of phase " + std::string(k[2]) + " is a constant angle: bind " +
                std::string(k[0]) + "." + std::string(k[1]) + "." + std::string(k[2]) + "." + std::string(k[3]);
          return std::nullopt;
        }
        const auto n = index(k[5], a.deg.size(), "node", why);
        if (!n) return std::nullopt;
        return AngleNode{*i, f, *n, false};
      }
      return unbindable();
    }
  }
  return unbindable();
}

std::string binding_key(const Binding& b) {
  struct V {
    static std::string n(std::size_t i) { return std::to_string(i + 1); }
    std::string operator()(const BurnStart& x) const { return "burns." + n(x.burn) + ".start_s"; }
    std::string operator()(const BurnDuration& x) const { return "burns." + n(x.burn) + ".duration_s"; }
    std::string operator()(const PhaseEnd& x) const { return "guidance.phases." + n(x.phase) + ".until_s"; }
    std::string operator()(const TangentOffset& x) const { return "guidance.phases." + n(x.phase) + ".tan_a"; }
    std::string operator()(const TangentRate& x) const { return "guidance.phases." + n(x.phase) + ".tan_b_per_s"; }
    std::string operator()(const StageThrust& x) const {
      return "vehicle.stages." + n(x.stage) + (x.vacuum ? ".vacuum_thrust_n" : ".thrust_n");
    }
    std::string operator()(const AngleNode& x) const {
      return "guidance.phases." + n(x.phase) + "." + angle_key(x.field) + (x.constant ? "" : ".deg." + n(x.node));
    }
  };
  return std::visit(V{}, b);
}

double& bound_value(Scenario& s, const Binding& b) {
  struct V {
    Scenario& s;
    double& operator()(const BurnStart& x) const { return s.burns.at(x.burn).start_s; }
    double& operator()(const BurnDuration& x) const { return s.burns.at(x.burn).duration_s; }
    double& operator()(const PhaseEnd& x) const { return s.guidance.phases.at(x.phase).until_s; }
    double& operator()(const TangentOffset& x) const { return s.guidance.phases.at(x.phase).tan_a; }
    double& operator()(const TangentRate& x) const { return s.guidance.phases.at(x.phase).tan_b_per_s; }
    double& operator()(const StageThrust& x) const { return s.vehicle.stages.at(x.stage).thrust_n; }
    double& operator()(const AngleNode& x) const { return angle_of(s.guidance.phases.at(x.phase), x.field).deg.at(x.node); }
  };
  return std::visit(V{s}, b);
}

double bound_value(const Scenario& s, const Binding& b) { return bound_value(const_cast<Scenario&>(s), b); }

void apply_design(Scenario& s, const Design& d, const double* x) {
  for (std::size_t i = 0; i < d.variables.size(); ++i) bound_value(s, d.variables[i].target) = x[i];
  for (std::size_t k : d.separation_follows_burns) {
    double last_end = -1;
    for (const auto& b : s.burns)
      if (b.stage == static_cast<int>(k) + 1) last_end = b.start_s + b.duration_s;
    if (last_end >= 0) s.vehicle.stages.at(k).separation_s = last_end;
  }
}

std::string order_problem(const Scenario& s, const Binding& b) {
  auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return std::string(buf);
  };
  if (std::holds_alternative<BurnStart>(b) || std::holds_alternative<BurnDuration>(b)) {
    const std::size_t i = std::holds_alternative<BurnStart>(b) ? std::get<BurnStart>(b).burn : std::get<BurnDuration>(b).burn;
    const Burn& cur = s.burns[i];
    if (i > 0 && cur.start_s < s.burns[i - 1].start_s + s.burns[i - 1].duration_s)
      return "burn " + std::to_string(i + 1) + " would start at " + num(cur.start_s) + " s, before burn " +
             std::to_string(i) + " ends at " + num(s.burns[i - 1].start_s + s.burns[i - 1].duration_s) + " s";
    if (i + 1 < s.burns.size() && s.burns[i + 1].start_s < cur.start_s + cur.duration_s)
      return "burn " + std::to_string(i + 1) + " would end at " + num(cur.start_s + cur.duration_s) +
             " s, after burn " + std::to_string(i + 2) + " starts at " + num(s.burns[i + 1].start_s) + " s";
  }
  if (const auto* p = std::get_if<PhaseEnd>(&b)) {
    const auto& ph = s.guidance.phases;
    const std::size_t i = p->phase;
    if (i > 0 && !(ph[i].until_s > ph[i - 1].until_s))
      return "phase " + std::to_string(i + 1) + " would end at " + num(ph[i].until_s) + " s, not after phase " +
             std::to_string(i) + " at " + num(ph[i - 1].until_s) + " s";
    if (i + 1 < ph.size() && !(ph[i + 1].until_s > ph[i].until_s))
      return "phase " + std::to_string(i + 1) + " would end at " + num(ph[i].until_s) + " s, not before phase " +
             std::to_string(i + 2) + " at " + num(ph[i + 1].until_s) + " s";
  }
  return "";
}

Domain binding_domain(const Binding& b) {
  constexpr double none = -std::numeric_limits<double>::infinity();
  struct V {
    Domain operator()(const BurnStart&) const { return {0.0, false, "a burn start"}; }
    Domain operator()(const BurnDuration&) const { return {0.0, true, "a burn duration"}; }
    Domain operator()(const PhaseEnd&) const { return {0.0, true, "a phase end time"}; }
    Domain operator()(const TangentOffset&) const { return {none, false, ""}; }
    Domain operator()(const TangentRate&) const { return {none, false, ""}; }
    Domain operator()(const StageThrust&) const { return {0.0, true, "a thrust"}; }
    Domain operator()(const AngleNode&) const { return {none, false, ""}; }
  };
  return std::visit(V{}, b);
}

const char* binding_unit(const Binding& b) {
  struct V {
    const char* operator()(const BurnStart&) const { return "s"; }
    const char* operator()(const BurnDuration&) const { return "s"; }
    const char* operator()(const PhaseEnd&) const { return "s"; }
    const char* operator()(const TangentOffset&) const { return "1"; }
    const char* operator()(const TangentRate&) const { return "1/s"; }
    const char* operator()(const StageThrust&) const { return "N"; }
    const char* operator()(const AngleNode&) const { return "deg"; }
  };
  return std::visit(V{}, b);
}

std::string_view to_string(Objective o) {
  switch (o) {
    case Objective::max_final_mass: return "max_final_mass";
    case Objective::min_propellant: return "min_propellant";
    case Objective::min_glom: return "min_glom";
    case Objective::max_payload: return "max_payload";
  }
  return "?";
}

}  // namespace trajopt::scenario
