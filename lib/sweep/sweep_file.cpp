#include "sweep/sweep_file.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "scenario/error.hpp"
#include "scenario/tree.hpp"

namespace trajopt::sweep {

namespace fs = std::filesystem;
using scenario::MapEntry;
using scenario::Node;
using scenario::ScenarioError;

const char* to_string(Command c) {
  switch (c) {
    case Command::run: return "run";
    case Command::propagate: return "propagate";
    case Command::bench: return "bench";
  }
  return "?";
}

const char* to_string(Combine c) { return c == Combine::zip ? "zip" : "product"; }

namespace {

// Most values one range or linspace may expand to (memory guard; the case count has its own).
constexpr std::size_t max_axis_values = 10'000'000;

struct Reader {
  std::string file;

  [[noreturn]] void fail(int line, const std::string& key, const std::string& msg) const {
    throw ScenarioError(file, line, key, msg);
  }

  // Rejects keys outside `known` with a did-you-mean.
  void only(const Node& map, const std::string& path, const std::vector<std::string>& known) const {
    for (const MapEntry& e : map.entries) {
      bool ok = false;
      for (const auto& k : known) ok = ok || k == e.key;
      if (ok) continue;
      const std::string near = scenario::closest(e.key, known);
      std::string valid;
      for (const auto& k : known) valid += (valid.empty() ? "" : ", ") + k;
      fail(e.key_pos.line, path + "." + e.key,
           "unknown key" + (near.empty() ? "" : " (did you mean '" + near + "'?)") + "; valid keys: " + valid);
    }
  }

  const std::string& scalar(const MapEntry& e, const std::string& key) const {
    if (!e.value.is_scalar() || e.value.text.empty())
      fail(e.key_pos.line, key, "expected a value, found " + std::string(scenario::kind_name(e.value)));
    return e.value.text;
  }

  double number(const std::string& text, int line, const std::string& key) const {
    double v = 0;
    const char* b = text.data();
    const char* end = b + text.size();
    if (!text.empty() && *b == '+') ++b;
    auto [p, ec] = std::from_chars(b, end, v);
    if (ec != std::errc() || p != end || !std::isfinite(v)) fail(line, key, "expected a finite number, found '" + text + "'");
    return v;
  }

  long long integer(const std::string& text, int line, const std::string& key, long long lo, long long hi) const {
    long long v = 0;
    auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || p != text.data() + text.size())
      fail(line, key, "expected an integer, found '" + text + "'");
    if (v < lo || v > hi) fail(line, key, fmt::format("must be between {} and {}, found {}", lo, hi, v));
    return v;
  }

  std::vector<std::string> scalar_list(const MapEntry& e, const std::string& key) const {
    if (!e.value.is_seq()) fail(e.key_pos.line, key, "expected a list, found " + std::string(scenario::kind_name(e.value)));
    std::vector<std::string> out;
    for (std::size_t i = 0; i < e.value.items.size(); ++i) {
      const Node& it = e.value.items[i];
      if (!it.is_scalar() || it.text.empty())
        fail(it.pos.line, fmt::format("{}.{}", key, i + 1), "expected a value, found " + std::string(scenario::kind_name(it)));
      out.push_back(it.text);
    }
    return out;
  }
};

// A value as `--set` gets it: 15 significant digits remove the noise of start + k·step
// (0.1·3 → 0.3), then the shortest text that reads back to that double.
std::string axis_number(double v) {
  double clean = std::stod(fmt::format("{:.15g}", v));
  if (clean == 0) clean = 0;  // no "-0"
  return fmt::format("{}", clean);
}

// range(start, stop, step): start + k·step up to stop, stop included when a step lands on it.
std::vector<std::string> expand_range(const Reader& r, const std::vector<std::string>& a, int line, const std::string& key) {
  if (a.size() != 3) r.fail(line, key, fmt::format("range takes 3 numbers (start, stop, step), found {}", a.size()));
  const double start = r.number(a[0], line, key), stop = r.number(a[1], line, key), step = r.number(a[2], line, key);
  if (step == 0) r.fail(line, key, "range step is zero");
  const double span = (stop - start) / step;
  if (span < -1e-9) r.fail(line, key, fmt::format("range is empty: step {} goes away from stop {}", a[2], a[1]));
  const double n = std::floor(span + 1e-9) + 1;
  if (!(n <= static_cast<double>(max_axis_values)))
    r.fail(line, key, fmt::format("range has more than {} values", max_axis_values));
  std::vector<std::string> out;
  for (std::size_t k = 0; k < static_cast<std::size_t>(n); ++k) out.push_back(axis_number(start + static_cast<double>(k) * step));
  return out;
}

// linspace(start, stop, count): count evenly spaced values, both ends included.
std::vector<std::string> expand_linspace(const Reader& r, const std::vector<std::string>& a, int line, const std::string& key) {
  if (a.size() != 3) r.fail(line, key, fmt::format("linspace takes 3 values (start, stop, count), found {}", a.size()));
  const double start = r.number(a[0], line, key), stop = r.number(a[1], line, key);
  const long long n = r.integer(a[2], line, key, 1, static_cast<long long>(max_axis_values));
  std::vector<std::string> out;
  for (long long k = 0; k < n; ++k) {
    const double v = n == 1 ? start : k == n - 1 ? stop : start + (stop - start) * static_cast<double>(k) / static_cast<double>(n - 1);
    out.push_back(axis_number(v));
  }
  return out;
}

// "range(a, b, c)" / "linspace(a, b, n)" written as one string: the function name and its arguments.
bool split_call(const std::string& text, std::string& fn, std::vector<std::string>& args) {
  const auto open = text.find('(');
  if (open == std::string::npos || text.back() != ')') return false;
  fn = text.substr(0, open);
  while (!fn.empty() && fn.back() == ' ') fn.pop_back();
  if (fn != "range" && fn != "linspace") return false;
  std::stringstream in(text.substr(open + 1, text.size() - open - 2));
  std::string part;
  while (std::getline(in, part, ',')) {
    const auto b = part.find_first_not_of(' '), e = part.find_last_not_of(' ');
    args.push_back(b == std::string::npos ? "" : part.substr(b, e - b + 1));
  }
  return true;
}

Axis read_axis(const Reader& r, const Node& n, const std::string& path) {
  if (!n.is_map()) r.fail(n.pos.line, path, "expected a mapping {key: …, values|range|linspace: …}, found " + std::string(scenario::kind_name(n)));
  r.only(n, path, {"key", "values", "range", "linspace"});
  Axis a;
  a.line = n.pos.line;
  const MapEntry* key = n.find("key");
  if (!key) r.fail(n.pos.line, path + ".key", "missing: the scenario key this axis sets");
  a.key = r.scalar(*key, path + ".key");
  if (a.key.find('=') != std::string::npos || a.key.find(' ') != std::string::npos)
    r.fail(key->key_pos.line, path + ".key", "'" + a.key + "' is not a dotted scenario key");
  int given = 0;
  for (const char* k : {"values", "range", "linspace"}) {
    const MapEntry* e = n.find(k);
    if (!e) continue;
    ++given;
    const std::string here = path + "." + k;
    std::string fn = k;
    std::vector<std::string> args;
    if (fn == "values" && e->value.is_scalar() && split_call(e->value.text, fn, args)) {
    } else if (fn == "values") {
      if (e->value.is_null() || (e->value.is_seq() && e->value.items.empty()))
        r.fail(e->key_pos.line, here, "axis is empty: give at least one value");
      a.values = r.scalar_list(*e, here);
      continue;
    } else {
      args = r.scalar_list(*e, here);
    }
    a.values = fn == "range" ? expand_range(r, args, e->key_pos.line, here) : expand_linspace(r, args, e->key_pos.line, here);
  }
  if (given != 1) r.fail(n.pos.line, path, "give exactly one of values, range, linspace");
  return a;
}

std::string read_text(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw ScenarioError(path, 0, "", "is a directory, not a sweep file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path, 0, "", "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

SweepSpec load_sweep(const std::string& path) {
  const Reader r{path};
  const Node root = scenario::parse_yaml_text(read_text(path), path);
  r.only(root, "", {"sweep"});
  const MapEntry* top = root.find("sweep");
  if (!top || !top->value.is_map()) r.fail(top ? top->key_pos.line : 1, "sweep", "expected a mapping of sweep keys");
  const Node& s = top->value;
  r.only(s, "sweep", {"name", "scenario", "command", "args", "set", "combine", "axes", "summary_keys", "case_timeout_s",
                      "threads_per_case", "slurm"});
  SweepSpec spec;
  spec.file = path;
  spec.name = fs::path(path).stem().string();
  std::string dir = fs::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  for (const MapEntry& e : s.entries) {
    const std::string key = "sweep." + e.key;
    const int line = e.key_pos.line;
    if (e.key == "name") {
      spec.name = r.scalar(e, key);
      if (spec.name.find('/') != std::string::npos || spec.name == "." || spec.name == "..")
        r.fail(line, key, "'" + spec.name + "' is not a plain folder name");
    } else if (e.key == "scenario") {
      fs::path p(r.scalar(e, key));
      if (p.is_relative()) p = fs::path(dir) / p;
      spec.scenario = p.lexically_normal().string();
    } else if (e.key == "command") {
      const std::string c = r.scalar(e, key);
      if (c == "run") spec.command = Command::run;
      else if (c == "propagate") spec.command = Command::propagate;
      else if (c == "bench") spec.command = Command::bench;
      else r.fail(line, key, "'" + c + "' is not a sweep command (run, propagate, bench)");
    } else if (e.key == "args") {
      spec.args = r.scalar_list(e, key);
    } else if (e.key == "set") {
      if (!e.value.is_map()) r.fail(line, key, "expected a mapping of scenario keys to values");
      for (const MapEntry& kv : e.value.entries) {
        spec.sets.push_back(kv.key + "=" + r.scalar(kv, key + "." + kv.key));
        spec.set_lines.push_back(kv.key_pos.line);
      }
    } else if (e.key == "combine") {
      const std::string c = r.scalar(e, key);
      if (c == "product") spec.combine = Combine::product;
      else if (c == "zip") spec.combine = Combine::zip;
      else r.fail(line, key, "'" + c + "' is not product or zip");
    } else if (e.key == "axes") {
      spec.axes_line = line;
      if (!e.value.is_seq() || e.value.items.empty()) r.fail(line, key, "expected a non-empty list of axes");
      for (std::size_t i = 0; i < e.value.items.size(); ++i) {
        Axis a = read_axis(r, e.value.items[i], fmt::format("{}.{}", key, i + 1));
        for (const Axis& b : spec.axes)
          if (b.key == a.key) r.fail(a.line, key, fmt::format("axis key '{}' repeated (first at line {})", a.key, b.line));
        spec.axes.push_back(std::move(a));
      }
    } else if (e.key == "summary_keys") {
      spec.summary_keys = r.scalar_list(e, key);
    } else if (e.key == "case_timeout_s") {
      spec.case_timeout_s = r.number(r.scalar(e, key), line, key);
      if (!(spec.case_timeout_s > 0)) r.fail(line, key, "must be positive");
    } else if (e.key == "threads_per_case") {
      spec.threads_per_case = static_cast<int>(r.integer(r.scalar(e, key), line, key, 1, 1024));
    } else if (e.key == "slurm") {
      if (!e.value.is_map()) r.fail(line, key, "expected a mapping");
      r.only(e.value, key, {"cases_per_task", "throttle", "task_time_limit_s", "partition"});
      for (const MapEntry& k : e.value.entries) {
        const std::string sk = key + "." + k.key;
        const std::string v = r.scalar(k, sk);
        if (k.key == "cases_per_task") spec.slurm.cases_per_task = static_cast<int>(r.integer(v, k.key_pos.line, sk, 1, 1000000));
        else if (k.key == "throttle") spec.slurm.throttle = static_cast<int>(r.integer(v, k.key_pos.line, sk, 0, 1000000));
        else if (k.key == "task_time_limit_s") {
          spec.slurm.task_time_limit_s = r.number(v, k.key_pos.line, sk);
          if (!(spec.slurm.task_time_limit_s > 0)) r.fail(k.key_pos.line, sk, "must be positive");
        } else spec.slurm.partition = v;
      }
    }
  }
  if (spec.scenario.empty()) r.fail(top->key_pos.line, "sweep.scenario", "missing: the base scenario file");
  if (spec.axes.empty()) r.fail(top->key_pos.line, "sweep.axes", "missing: at least one axis");
  if (spec.combine == Combine::zip)
    for (const Axis& a : spec.axes)
      if (a.values.size() != spec.axes.front().values.size())
        r.fail(a.line, "sweep.axes", fmt::format("zip needs axes of equal length: '{}' has {} values, '{}' has {}", a.key,
                                                 a.values.size(), spec.axes.front().key, spec.axes.front().values.size()));
  return spec;
}

std::size_t case_count(const SweepSpec& s) {
  if (s.axes.empty()) return 0;
  if (s.combine == Combine::zip) return s.axes.front().values.size();
  std::size_t n = 1;
  for (const Axis& a : s.axes) {
    if (a.values.size() != 0 && n > std::numeric_limits<std::size_t>::max() / a.values.size())
      return std::numeric_limits<std::size_t>::max();
    n *= a.values.size();
  }
  return n;
}

}  // namespace trajopt::sweep
