#include "bench_lists.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <optional>
#include <string_view>

#include "integrators/taylor/taylor_stepper.hpp"
#include "core/text.hpp"
#include "output/csv.hpp"

namespace trajopt::app {
namespace {

double parse_positive(const std::string& raw, const char* option, const char* what) {
  const std::optional<double> number = output::parse_number(raw);
  if (!number || !std::isfinite(*number)) throw BenchListError(fmt::format("{}: '{}' is not a number", option, raw));
  const double v = *number;
  if (!(v > 0.0)) throw BenchListError(fmt::format("{}: {} must be > 0, got {}", option, what, raw));
  return v;
}

// An order, or "auto" (0: the order from the tolerance, as integrator.order: auto).
int parse_order(const std::string& raw) {
  const std::string s = trim(raw);
  if (s == "auto") return 0;
  long long v = 0;
  const auto* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, v);
  if (s.empty() || r.ec != std::errc() || r.ptr != end)
    throw BenchListError(fmt::format("--orders: '{}' is neither an integer nor auto", raw));
  if (v < 1 || v > taylor::TaylorOptions::max_order)
    throw BenchListError(fmt::format("--orders: TSI order must be an integer in 1…{}, got {}",
                                     taylor::TaylorOptions::max_order, raw));
  return static_cast<int>(v);
}

scenario::Method parse_method(const std::string& raw) {
  const std::string s = trim(raw);
  for (auto m : {scenario::Method::rk4, scenario::Method::rkf45, scenario::Method::rkf78,
                 scenario::Method::dopri87, scenario::Method::tsi})
    if (s == scenario::to_string(m)) return m;
  throw BenchListError(
      fmt::format("--integrators: unknown integrator '{}' (expected rk4, rkf45, rkf78, dopri87, tsi)", raw));
}

}  // namespace

mission::BenchGrid parse_bench_lists(const std::vector<std::string>& integrators, const std::vector<std::string>& orders,
                                     const std::vector<std::string>& tolerances, const std::vector<std::string>& steps) {
  mission::BenchGrid g;
  for (const auto& m : integrators) g.methods.push_back(parse_method(m));
  for (const auto& o : orders) g.orders.push_back(parse_order(o));
  for (const auto& t : tolerances) {
    const double v = parse_positive(t, "--tolerances", "tolerance");
    if (!(v < 1.0)) throw BenchListError(fmt::format("--tolerances: relative tolerance must be < 1, got {}", t));
    g.tolerances.push_back(v);
  }
  for (const auto& h : steps) g.steps.push_back(parse_positive(h, "--steps", "step size"));
  return g;
}

}  // namespace trajopt::app
