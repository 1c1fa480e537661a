#include "sweep/plan.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cstdint>
#include <filesystem>

#include "scenario/emit.hpp"
#include "scenario/error.hpp"
#include "scenario/load.hpp"
#include "scenario/tree.hpp"

namespace trajopt::sweep {

using scenario::ScenarioError;

std::string hash_text(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

std::vector<std::string> case_values(const SweepSpec& spec, std::size_t index) {
  std::vector<std::string> v(spec.axes.size());
  if (spec.combine == Combine::zip) {
    for (std::size_t a = 0; a < spec.axes.size(); ++a) v[a] = spec.axes[a].values[index];
    return v;
  }
  for (std::size_t a = spec.axes.size(); a-- > 0;) {  // the last axis varies fastest
    const std::size_t n = spec.axes[a].values.size();
    v[a] = spec.axes[a].values[index % n];
    index /= n;
  }
  return v;
}

std::string case_dir_name(const SweepSpec& spec, std::size_t index, const std::vector<std::string>& values) {
  // The last component, with its parent where it says nothing alone (psi_T1.value, stages.2).
  auto last = [](const std::string& key) {
    std::size_t cut = key.rfind('.');
    const std::string leaf = key.substr(cut + 1);
    const bool generic = leaf == "value" || leaf == "lower" || leaf == "upper" || leaf == "active" || leaf == "scale" ||
                         leaf.find_first_not_of("0123456789") == std::string::npos;
    if (generic && cut != std::string::npos && cut > 0) cut = key.rfind('.', cut - 1);
    return cut == std::string::npos ? key : key.substr(cut + 1);
  };
  const std::size_t n = case_count(spec);
  const int width = std::max<int>(4, static_cast<int>(fmt::format("{}", n > 0 ? n - 1 : 0).size()));
  std::string name = fmt::format("{:0{}}-", index, width), pairs;
  for (std::size_t a = 0; a < spec.axes.size(); ++a) {
    std::string key = last(spec.axes[a].key);
    for (std::size_t b = 0; b < spec.axes.size(); ++b)
      if (b != a && last(spec.axes[b].key) == key) key = spec.axes[a].key;
    pairs += (a ? "+" : "") + key + "=" + values[a];
  }
  for (char& c : pairs)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' || c == '=' || c == '+'))
      c = '_';
  constexpr std::size_t max_pairs = 100;  // file names stay well under NAME_MAX
  if (pairs.size() > max_pairs) pairs.resize(max_pairs);
  return name + pairs;
}

namespace {

// Names the sweep file's line of the override a case's scenario rejected.
[[noreturn]] void rethrow_for_case(const SweepSpec& spec, const Case& c, const ScenarioError& e) {
  const std::string prefix = "--set ";
  if (e.file().rfind(prefix, 0) != 0) throw e;  // the base scenario itself is invalid
  const std::string assignment = e.file().substr(prefix.size());
  std::string where = "sweep.set";
  int line = spec.axes_line;
  for (std::size_t i = 0; i < spec.sets.size(); ++i)
    if (spec.sets[i] == assignment) line = spec.set_lines[i];
  std::string values;
  for (std::size_t a = 0; a < spec.axes.size(); ++a) {
    values += (a ? ", " : "") + spec.axes[a].key + "=" + c.values[a];
    if (spec.axes[a].key + "=" + c.values[a] == assignment) {
      line = spec.axes[a].line;
      where = fmt::format("sweep.axes.{}", a + 1);
    }
  }
  throw ScenarioError(spec.file, line, where,
                      fmt::format("case {} ({}): {}", c.index, values, ScenarioError::format("", 0, e.key(), e.message())));
}

}  // namespace

Plan make_plan(const SweepSpec& spec) {
  Plan plan{spec, {}};
  const std::size_t n = case_count(spec);
  // The base tree is read once; each case applies its overrides to a copy, as load_scenario does.
  const scenario::Node base = scenario::load_tree(spec.scenario);
  std::string dir = std::filesystem::path(spec.scenario).parent_path().string();
  if (dir.empty()) dir = ".";
  std::string command = to_string(spec.command);
  for (const auto& a : spec.args) command += " " + a;
  plan.cases.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    Case c;
    c.index = i;
    c.values = case_values(spec, i);
    c.sets = spec.sets;
    for (std::size_t a = 0; a < spec.axes.size(); ++a) c.sets.push_back(spec.axes[a].key + "=" + c.values[a]);
    c.dir = case_dir_name(spec, i, c.values);
    try {
      scenario::Node root = base;
      for (const auto& s : c.sets) scenario::apply_set(root, s, dir);
      const scenario::Scenario sc = scenario::scenario_from_tree(root);
      c.hash = hash_text("trajopt " + command + "\n" + scenario::to_yaml(sc));
    } catch (const ScenarioError& e) {
      rethrow_for_case(spec, c, e);
    } catch (const std::exception& e) {
      throw ScenarioError(spec.scenario, 0, "", std::string("cannot load scenario: ") + e.what());
    }
    plan.cases.push_back(std::move(c));
  }
  return plan;
}

}  // namespace trajopt::sweep
