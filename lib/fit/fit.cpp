#include "fit/fit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

namespace trajopt::fit {
namespace {

using LPoly = std::vector<long double>;  // monomial coefficients in u, p0 first

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

LPoly mul(const LPoly& a, const LPoly& b) {
  LPoly r(a.size() + b.size() - 1, 0.0L);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) r[i + j] += a[i] * b[j];
  return r;
}
LPoly axpy(long double s, const LPoly& a, LPoly y) {
  if (y.size() < a.size()) y.resize(a.size(), 0.0L);
  for (std::size_t i = 0; i < a.size(); ++i) y[i] += s * a[i];
  return y;
}
// Legendre P_n in monomials: (n+1)P_{n+1} = (2n+1) u P_n − n P_{n−1}.
LPoly legendre(int n) {
  LPoly p0{1.0L}, p1{0.0L, 1.0L};
  if (n == 0) return p0;
  for (int k = 1; k < n; ++k) {
    LPoly up = mul(LPoly{0.0L, 1.0L}, p1);
    LPoly p2 = axpy(static_cast<long double>(2 * k + 1) / (k + 1), up, LPoly{});
    p2 = axpy(-static_cast<long double>(k) / (k + 1), p0, p2);
    p0 = std::move(p1);
    p1 = std::move(p2);
  }
  return p1;
}
double horner(const std::vector<double>& c, double u) {
  double p = 0;
  for (std::size_t i = c.size(); i-- > 0;) p = p * u + c[i];
  return p;
}
double horner(const LPoly& c, double u) {
  double p = 0;
  for (std::size_t i = c.size(); i-- > 0;) p = p * u + static_cast<double>(c[i]);
  return p;
}

// ---------------------------------------------------------------- polynomial sections ----

struct Pin {
  bool active = false;
  double value = 0, slope = 0;  // slope in per km
};

struct Term {
  LPoly poly;          // basis function in u
  int column = -1;     // unknown, or −1: known coefficient `known`
  double known = 0;
};

struct Layout {
  double lo = 0, hi = 0, c = 0, w = 1;
  int order = 0;
  std::vector<Term> terms;
  int unknowns() const {
    int n = 0;
    for (const auto& t : terms) n += t.column >= 0;
    return n;
  }
};

int effective_order(int order, Continuity cont) { return cont == Continuity::slope ? std::max(order, 3) : order; }

// Basis functions of a section (see fit.hpp). Node columns/values come from the caller.
struct EndRef {
  int column = -1;
  double known = 0;
};

Layout make_layout(double lo, double hi, int order, Continuity cont, EndRef vl, EndRef vr, EndRef sl, EndRef sr, int& next) {
  Layout L;
  L.lo = lo;
  L.hi = hi;
  L.c = 0.5 * (lo + hi);
  L.w = 0.5 * (hi - lo);
  L.order = order;
  const long double w = L.w;
  if (order == 0) {
    L.terms.push_back({LPoly{1.0L}, vl.column, vl.known});
    return L;
  }
  if (cont != Continuity::slope) {
    L.terms.push_back({LPoly{0.5L, -0.5L}, vl.column, vl.known});
    L.terms.push_back({LPoly{0.5L, 0.5L}, vr.column, vr.known});
    for (int j = 2; j <= order; ++j) {
      // (P_j − P_{j−2})/sqrt(2(2j−1)): the normalised integrated Legendre (Lobatto) bubble.
      LPoly b = axpy(-1.0L, legendre(j - 2), legendre(j));
      for (auto& x : b) x /= std::sqrt(2.0L * (2 * j - 1));
      L.terms.push_back({b, next++, 0});
    }
    return L;
  }
  // Cubic Hermite on u ∈ [−1, 1]; slope functions scaled by w so that their coefficient is d/dh.
  L.terms.push_back({LPoly{0.5L, -0.75L, 0.0L, 0.25L}, vl.column, vl.known});
  L.terms.push_back({LPoly{0.5L, 0.75L, 0.0L, -0.25L}, vr.column, vr.known});
  L.terms.push_back({LPoly{0.25L * w, -0.25L * w, -0.25L * w, 0.25L * w}, sl.column, sl.known});
  L.terms.push_back({LPoly{-0.25L * w, -0.25L * w, 0.25L * w, 0.25L * w}, sr.column, sr.known});
  const LPoly q2 = mul(LPoly{1.0L, 0.0L, -1.0L}, LPoly{1.0L, 0.0L, -1.0L});
  for (int j = 4; j <= order; ++j) L.terms.push_back({mul(q2, legendre(j - 4)), next++, 0});
  return L;
}

// Layouts of consecutive sections [b_k, b_{k+1}] with the continuity's shared end unknowns; the
// first node may be pinned (known value/slope) for the sequential section search.
std::vector<Layout> make_layouts(const std::vector<double>& breaks, const std::vector<int>& orders, Continuity cont, Pin pin,
                                 int& ncols) {
  int next = 0;
  std::vector<Layout> out;
  const std::size_t S = orders.size();
  auto fresh = [&] { return EndRef{next++, 0}; };
  EndRef v_prev = pin.active ? EndRef{-1, pin.value} : EndRef{};
  EndRef s_prev = pin.active ? EndRef{-1, pin.slope} : EndRef{};
  bool have_prev = pin.active && cont != Continuity::none;
  for (std::size_t k = 0; k < S; ++k) {
    const int p = effective_order(orders[k], cont);
    EndRef vl, vr, sl, sr;
    if (!have_prev || cont == Continuity::none) {
      vl = fresh();
      if (cont == Continuity::slope) sl = fresh();
    } else {
      vl = v_prev;  // shared with (or pinned by) the section below
      sl = s_prev;
    }
    if (p == 0) {
      vr = vl;  // a constant: one value for both ends
    } else {
      vr = fresh();
      if (cont == Continuity::slope) sr = fresh();
    }
    out.push_back(make_layout(breaks[k], breaks[k + 1], p, cont, vl, vr, sl, sr, next));
    v_prev = vr;
    s_prev = sr;
    have_prev = true;
  }
  ncols = next;
  return out;
}

struct PolyFit {
  std::vector<PolynomialSection> sections;
  std::vector<double> residual, leverage;       // per row of [i0, i1]
  std::vector<std::size_t> first_row;          // per section, relative to i0; plus end
  std::vector<int> unknowns;                    // per section
  SolveRecord record;
};

// Rows i0..i1 (inclusive) of (h, y); breaks[0] = h[i0], breaks.back() = h[i1]; a row at an
// interior break belongs to the upper section.
PolyFit fit_sections(const std::vector<double>& h, const std::vector<double>& y, std::size_t i0, std::size_t i1,
                     const std::vector<double>& breaks, const std::vector<int>& orders, Continuity cont, Pin pin,
                     bool leverage, int& solves) {
  int ncols = 0;
  const auto layouts = make_layouts(breaks, orders, cont, pin, ncols);
  const std::size_t m = i1 - i0 + 1;
  PolyFit f;
  f.first_row.push_back(0);
  std::size_t sec = 0;
  std::vector<int> row_section(m);
  for (std::size_t r = 0; r < m; ++r) {
    while (sec + 1 < layouts.size() && h[i0 + r] >= breaks[sec + 1]) {
      ++sec;
      f.first_row.push_back(r);
    }
    row_section[r] = static_cast<int>(sec);
  }
  while (f.first_row.size() < layouts.size()) f.first_row.push_back(m);
  f.first_row.push_back(m);
  std::vector<double> x;
  if (ncols > 0) {
    SparseSystem A(static_cast<int>(m), ncols);
    A.reserve(m * static_cast<std::size_t>(layouts.front().terms.size() + 2));
    for (std::size_t r = 0; r < m; ++r) {
      const Layout& L = layouts[static_cast<std::size_t>(row_section[r])];
      const double u = (h[i0 + r] - L.c) / L.w;
      double rhs = y[i0 + r];
      for (const auto& t : L.terms) {
        const double v = horner(t.poly, u);
        if (t.column >= 0)
          A.add(static_cast<int>(r), t.column, v);
        else
          rhs -= v * t.known;
      }
      A.rhs[r] = rhs;
    }
    SparseSolveOptions so;
    so.leverage = leverage;
    const auto sol = solve_least_squares(A, so);
    ++solves;
    x = sol.x;
    f.leverage = sol.leverage;
    f.record = {"", A.rows, A.cols, A.value.size(), SparseMethod::spqr, sol.assemble_s, sol.solve_s, sol.leverage_s};
  }
  if (f.leverage.empty()) f.leverage.assign(m, 0.0);
  for (const auto& L : layouts) {
    LPoly p{0.0L};
    for (const auto& t : L.terms) p = axpy(t.column >= 0 ? static_cast<long double>(x[static_cast<std::size_t>(t.column)]) : t.known, t.poly, p);
    PolynomialSection s;
    s.lower_km = L.lo;
    s.upper_km = L.hi;
    s.order = L.order;
    s.centre_km = L.c;
    s.half_width_km = L.w;
    s.coefficients_u.resize(static_cast<std::size_t>(L.order) + 1, 0.0);
    for (std::size_t i = 0; i < s.coefficients_u.size() && i < p.size(); ++i) s.coefficients_u[i] = static_cast<double>(p[i]);
    s.coefficients_km = monomials_in_km(s.coefficients_u, s.centre_km, s.half_width_km);
    f.sections.push_back(std::move(s));
    f.unknowns.push_back(L.unknowns());
  }
  f.residual.resize(m);
  for (std::size_t r = 0; r < m; ++r)
    f.residual[r] = y[i0 + r] - f.sections[static_cast<std::size_t>(row_section[r])].value(h[i0 + r]);
  return f;
}

// ---------------------------------------------------------------- spreads and criteria ----

struct Spread {
  std::vector<double> per_row;  // max_j |y_j − y| at each row
  double explicit_value = 0;    // > 0: use instead
  bool available() const { return explicit_value > 0 || !per_row.empty(); }
};

Spread make_spread(const std::vector<double>& y, const std::vector<std::vector<double>>& others, double explicit_value) {
  Spread s;
  s.explicit_value = explicit_value;
  if (others.empty()) return s;
  s.per_row.assign(y.size(), 0.0);
  for (const auto& o : others)
    for (std::size_t i = 0; i < y.size(); ++i) s.per_row[i] = std::max(s.per_row[i], std::abs(o[i] - y[i]));
  return s;
}

// Maximum spread over the rows of [a, b] widened to at least `window` km.
double spread_over(const Spread& s, const std::vector<double>& h, double a, double b, double window) {
  if (s.explicit_value > 0) return s.explicit_value;
  if (s.per_row.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (b - a < window) {
    const double mid = 0.5 * (a + b);
    a = mid - 0.5 * window;
    b = mid + 0.5 * window;
  }
  auto lo = std::lower_bound(h.begin(), h.end(), a) - h.begin();
  auto hi = std::upper_bound(h.begin(), h.end(), b) - h.begin();
  double m = 0;
  for (auto i = lo; i < hi; ++i) m = std::max(m, s.per_row[static_cast<std::size_t>(i)]);
  return m;
}

SectionStats stats_of(const std::string& quantity, int index, double lo, double hi, int order, const std::vector<double>& res,
                      const std::vector<double>* lev, double lev_const, std::size_t r0, std::size_t r1, int unknowns, double spread,
                      const FitCriteria& cr) {
  SectionStats st;
  st.quantity = quantity;
  st.section = index;
  st.lower_km = lo;
  st.upper_km = hi;
  st.order = order;
  st.rows = r1 - r0;
  double ss = 0, mx = 0, maxlev = 0;
  for (std::size_t r = r0; r < r1; ++r) {
    ss += res[r] * res[r];
    mx = std::max(mx, std::abs(res[r]));
    maxlev = std::max(maxlev, lev ? (*lev)[r] : lev_const);
  }
  const double n = static_cast<double>(st.rows);
  st.rms_error = n > 0 ? std::sqrt(ss / n) : 0;
  st.max_error = mx;
  const double dof = std::max(1.0, n - unknowns);
  st.max_prediction_std = std::sqrt(ss / dof) * std::sqrt(1 + maxlev);  // polyval's δ, worst row
  st.max_curves_difference = spread;
  st.checked = std::isfinite(spread);
  if (st.checked) {
    st.std_limit = spread / cr.std_factor;
    st.max_limit = cr.max_factor * spread;
    st.pass = st.max_prediction_std <= st.std_limit && st.max_error <= st.max_limit;
  } else {
    st.std_limit = st.max_limit = std::numeric_limits<double>::quiet_NaN();
  }
  return st;
}

double stddev(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double s = 0;
  for (double x : v) s += (x - mean) * (x - mean);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

// Seed Table 7.3 statistics of a ln ρ model given on the rows.
struct DensityReference {
  double max_curves_kgpm3 = std::numeric_limits<double>::quiet_NaN();
  double max_std_kgpm3 = std::numeric_limits<double>::quiet_NaN();
};
DensityReference density_reference(const FitData& d, const FitCriteria& cr) {
  DensityReference r;
  if (!d.neighbours.empty()) {
    r.max_curves_kgpm3 = 0;
    r.max_std_kgpm3 = 0;
    std::vector<double> diff(d.rows());
    for (const auto& n : d.neighbours) {
      for (std::size_t i = 0; i < d.rows(); ++i) {
        diff[i] = n.density_kgpm3[i] - d.density_kgpm3[i];
        r.max_curves_kgpm3 = std::max(r.max_curves_kgpm3, std::abs(diff[i]));
      }
      r.max_std_kgpm3 = std::max(r.max_std_kgpm3, stddev(diff));
    }
  }
  if (cr.density_spread_kgpm3 > 0) r.max_curves_kgpm3 = cr.density_spread_kgpm3;
  if (cr.density_std_spread_kgpm3 > 0) r.max_std_kgpm3 = cr.density_std_spread_kgpm3;
  return r;
}

void density_domain_stats(const FitData& d, const std::vector<double>& ln_fit, const DensityReference& ref, const FitCriteria& cr,
                          DensityStats& ds, SectionStats& row) {
  std::vector<double> diff(d.rows());
  double mx = 0, ss = 0;
  for (std::size_t i = 0; i < d.rows(); ++i) {
    diff[i] = std::exp(ln_fit[i]) - d.density_kgpm3[i];
    mx = std::max(mx, std::abs(diff[i]));
    ss += diff[i] * diff[i];
  }
  ds.max_diff_kgpm3 = mx;
  ds.std_diff_kgpm3 = stddev(diff);
  ds.max_curves_diff_kgpm3 = ref.max_curves_kgpm3;
  ds.max_curves_std_kgpm3 = ref.max_std_kgpm3;
  row.quantity = "density_kgpm3";
  row.section = 1;
  row.lower_km = d.altitude_km.front();
  row.upper_km = d.altitude_km.back();
  row.rows = d.rows();
  row.rms_error = std::sqrt(ss / static_cast<double>(d.rows()));
  row.max_error = mx;
  row.max_prediction_std = ds.std_diff_kgpm3;
  row.max_curves_difference = ref.max_curves_kgpm3;
  row.std_limit = ref.max_std_kgpm3;
  row.max_limit = cr.max_factor * ref.max_curves_kgpm3;
  row.checked = std::isfinite(ref.max_curves_kgpm3) && std::isfinite(ref.max_std_kgpm3);
  row.pass = !row.checked || (mx <= row.max_limit && ds.std_diff_kgpm3 <= row.std_limit);
}

void need_spreads(const FitData& d, const std::string& what) {
  throw FitInputError(d.file, 0,
                      fmt::format("the table has one curve only, so the criteria have no spread between neighbouring curves for {}; "
                                  "give it with --criteria (temperature_spread_k=, log_density_spread=, density_spread_kgpm3=, "
                                  "density_std_spread_kgpm3=) or fix the structure (--temperature-breaks/--temperature-orders, "
                                  "--density-order)",
                                  what));
}

// ---------------------------------------------------------------- (a) temperature ----

struct Candidate {
  PolyFit fit;
  SectionStats stats;
};

void fit_temperature_polynomial(const FitData& d, const FitOptions& o, AtmosphereFit& out) {
  const auto& h = d.altitude_km;
  const auto& T = d.temperature_k;
  const auto& cr = o.criteria;
  std::vector<std::vector<double>> others;
  for (const auto& n : d.neighbours) others.push_back(n.temperature_k);
  const Spread spread = make_spread(T, others, cr.temperature_spread_k);
  const std::size_t n = h.size();
  std::vector<double> breaks;
  std::vector<int> orders;

  if (!o.temperature_breaks_km.empty() || !o.temperature_orders.empty()) {
    breaks.push_back(h.front());
    for (double b : o.temperature_breaks_km) {
      if (!(b > breaks.back()) || !(b < h.back()))
        throw FitInputError(d.file, 0, fmt::format("temperature break {} km: breaks must increase strictly inside ({}, {}) km", b, h.front(), h.back()));
      breaks.push_back(b);
    }
    breaks.push_back(h.back());
    orders = o.temperature_orders;
    if (orders.empty()) {
      if (!spread.available()) need_spreads(d, "temperature");
      // Fixed breaks, automatic orders: the lowest order per section that passes.
      orders.assign(breaks.size() - 1, cr.max_order);
    }
    if (orders.size() != breaks.size() - 1)
      throw FitInputError(d.file, 0, fmt::format("{} temperature orders for {} sections", orders.size(), breaks.size() - 1));
    for (int p : orders)
      if (p < 0 || p > 20) throw FitInputError(d.file, 0, fmt::format("temperature order {} outside 0..20", p));
  } else {
    if (!spread.available()) need_spreads(d, "temperature");
    // Sequential search: each section pinned to the end of the previous one (same continuity).
    std::size_t i0 = 0;
    Pin pin;
    breaks.push_back(h.front());
    const int pmax = cr.max_order;
    auto try_fit = [&](std::size_t j, int p) {
      Candidate c;
      c.fit = fit_sections(h, T, i0, j, {h[i0], h[j]}, {p}, o.continuity, pin, true, out.solves);
      const double sp = spread_over(spread, h, h[i0], h[j], cr.window_km);
      c.stats = stats_of("temperature_k", 0, h[i0], h[j], effective_order(p, o.continuity), c.fit.residual, &c.fit.leverage, 0, 0,
                         c.fit.residual.size(), c.fit.unknowns[0], sp, cr);
      return c;
    };
    while (i0 + 1 < n) {
      std::size_t lo = i0 + 1;
      while (lo + 1 < n && (h[lo] - h[i0] < cr.min_section_km || lo - i0 < static_cast<std::size_t>(pmax) + 3)) ++lo;
      std::size_t end;
      if (n - 1 - i0 <= static_cast<std::size_t>(pmax) + 3 || try_fit(n - 1, pmax).stats.pass) {
        end = n - 1;
      } else if (!try_fit(lo, pmax).stats.pass) {
        end = lo;  // even the shortest section fails: keep it short, reported as failing
      } else {
        std::size_t good = lo, bad = n - 1;  // pass(good), !pass(bad)
        while (bad - good > 1) {
          const std::size_t mid = good + (bad - good) / 2;
          (try_fit(mid, pmax).stats.pass ? good : bad) = mid;
        }
        end = good;
      }
      int chosen = pmax;
      for (int p = 0; p < pmax; ++p) {
        if (o.continuity == Continuity::slope && p > 0 && p < 3) continue;
        if (end - i0 < static_cast<std::size_t>(p) + 2) break;
        if (try_fit(end, p).stats.pass) {
          chosen = p;
          break;
        }
      }
      const Candidate c = try_fit(end, chosen);
      const auto& s = c.fit.sections[0];
      orders.push_back(chosen);
      if (o.continuity == Continuity::none) {
        // Independent sections: the next one starts at the first row this one could not fit
        // (a jump in the data sits between rows end and end+1).
        if (end + 1 >= n - 1) {
          breaks.push_back(h[n - 1]);
          break;
        }
        breaks.push_back(h[end + 1]);
        i0 = end + 1;
      } else {
        pin = {true, s.value(h[end]), s.derivative(h[end])};
        breaks.push_back(h[end]);
        i0 = end;
      }
    }
  }
  // Orders chosen per section with fixed breaks (automatic orders): lowest passing order, each
  // section tried alone with free ends (the joint fit below only couples them).
  if (o.temperature_orders.empty() && !o.temperature_breaks_km.empty()) {
    for (std::size_t k = 0; k + 1 < breaks.size(); ++k) {
      const std::size_t a = static_cast<std::size_t>(std::lower_bound(h.begin(), h.end(), breaks[k]) - h.begin());
      std::size_t b = static_cast<std::size_t>(std::lower_bound(h.begin(), h.end(), breaks[k + 1]) - h.begin());
      if (k + 2 == breaks.size()) b = n - 1;
      for (int p = 0; p <= cr.max_order; ++p) {
        if (o.continuity == Continuity::slope && p > 0 && p < 3) continue;
        if (b <= a + static_cast<std::size_t>(p) + 1) break;
        auto f = fit_sections(h, T, a, b, {breaks[k], breaks[k + 1]}, {p}, Continuity::none, {}, true, out.solves);
        const double sp = spread_over(spread, h, breaks[k], breaks[k + 1], cr.window_km);
        if (stats_of("temperature_k", 0, breaks[k], breaks[k + 1], p, f.residual, &f.leverage, 0, 0, f.residual.size(), f.unknowns[0], sp, cr).pass) {
          orders[k] = p;
          break;
        }
      }
    }
  }
  // The joint fit: one sparse problem over all rows and sections. Sections that fail once the
  // joins couple them get one order more (up to max_order) or, at max_order, are split in two;
  // only when the structure was chosen automatically.
  const bool auto_orders = o.temperature_orders.empty();
  const bool auto_breaks = o.temperature_breaks_km.empty();
  PolyFit f;
  std::vector<SectionStats> st;
  for (int iter = 0;; ++iter) {
    f = fit_sections(h, T, 0, n - 1, breaks, orders, o.continuity, {}, true, out.solves);
    st.clear();
    for (std::size_t k = 0; k < f.sections.size(); ++k) {
      const auto& s = f.sections[k];
      const double sp = spread.available() ? spread_over(spread, h, s.lower_km, s.upper_km, cr.window_km) : std::numeric_limits<double>::quiet_NaN();
      st.push_back(stats_of("temperature_k", static_cast<int>(k) + 1, s.lower_km, s.upper_km, s.order, f.residual, &f.leverage, 0,
                            f.first_row[k], f.first_row[k + 1], f.unknowns[k], sp, cr));
    }
    if (!auto_orders || iter >= 20) break;
    std::vector<double> nb{breaks.front()};
    std::vector<int> no;
    bool changed = false;
    for (std::size_t k = 0; k < st.size(); ++k) {
      const bool fail = st[k].checked && !st[k].pass;
      const std::size_t r0 = f.first_row[k], r1 = f.first_row[k + 1];
      if (fail && effective_order(orders[k], o.continuity) < cr.max_order) {
        no.push_back(effective_order(orders[k], o.continuity) + 1);
        changed = true;
      } else if (fail && auto_breaks && r1 - r0 >= 2 * static_cast<std::size_t>(cr.max_order + 3) &&
                 h[r1 - 1] - h[r0] >= 2 * cr.min_section_km) {
        no.push_back(orders[k]);
        nb.push_back(h[r0 + (r1 - r0) / 2]);
        no.push_back(orders[k]);
        changed = true;
      } else {
        no.push_back(orders[k]);
      }
      nb.push_back(breaks[k + 1]);
    }
    if (!changed) break;
    breaks = std::move(nb);
    orders = std::move(no);
  }
  f.record.what = "temperature, all sections";
  out.final_solves.push_back(f.record);
  out.temperature = f.sections;
  out.stats.insert(out.stats.end(), st.begin(), st.end());
}

// ---------------------------------------------------------------- (a) density ----

void fit_density_polynomial(const FitData& d, const FitOptions& o, AtmosphereFit& out) {
  const auto& h = d.altitude_km;
  const auto& cr = o.criteria;
  std::vector<std::vector<double>> others;
  for (const auto& nb : d.neighbours) others.push_back(nb.log_density);
  const Spread spread = make_spread(d.log_density, others, cr.log_density_spread);
  const DensityReference ref = density_reference(d, cr);
  const std::size_t n = h.size();
  const double sp = spread.available() ? spread_over(spread, h, h.front(), h.back(), cr.window_km) : std::numeric_limits<double>::quiet_NaN();
  auto evaluate = [&](int p, bool record) {
    PolyFit f = fit_sections(h, d.log_density, 0, n - 1, {h.front(), h.back()}, {p}, Continuity::none, {}, true, out.solves);
    SectionStats ln = stats_of("log_density", 1, h.front(), h.back(), p, f.residual, &f.leverage, 0, 0, n, f.unknowns[0], sp, cr);
    std::vector<double> lnfit(n);
    for (std::size_t i = 0; i < n; ++i) lnfit[i] = d.log_density[i] - f.residual[i];
    DensityStats ds;
    SectionStats row;
    density_domain_stats(d, lnfit, ref, cr, ds, row);
    ds.max_prediction_std_ln = ln.max_prediction_std;
    ds.max_diff_ln = ln.max_error;
    ds.max_curves_diff_ln = sp;
    ds.checked = ln.checked && row.checked;
    ds.pass = ln.pass && row.pass;
    if (record) {
      f.record.what = "log density";
      out.final_solves.push_back(f.record);
      out.log_density = f.sections;
      out.stats.push_back(ln);
      out.stats.push_back(row);
      out.density = ds;
    }
    return ds.checked && ds.pass;
  };
  int order = o.density_order;
  if (order <= 0) {
    if (!spread.available() || !std::isfinite(ref.max_curves_kgpm3)) need_spreads(d, "density");
    order = cr.max_density_order;
    for (int p = 1; p < cr.max_density_order; ++p)
      if (evaluate(p, false)) {
        order = p;
        break;
      }
  }
  evaluate(order, true);
}

// ---------------------------------------------------------------- (b) B-splines ----

struct SplineFit {
  BSpline spline;
  std::vector<double> residual;
  SolveRecord record;
};

SplineFit fit_spline(const std::vector<double>& h, const std::vector<double>& y, const std::vector<double>& breaks, const FitOptions& o,
                     int& solves) {
  SplineFit f;
  f.spline.degree = 3;
  f.spline.knots = BSpline::clamped_knots(breaks, 3);
  const std::size_t nc = breaks.size() + 2;
  const std::size_t m = h.size();
  const std::size_t npen = nc - 2;
  SparseSystem A(static_cast<int>(m + npen), static_cast<int>(nc));
  A.reserve(4 * m + 3 * npen);
  std::size_t mu = 3;
  for (std::size_t r = 0; r < m; ++r) {
    while (mu + 1 < nc && h[r] >= f.spline.knots[mu + 1]) ++mu;
    const auto N = f.spline.cubic_basis(h[r], mu);
    for (int k = 0; k < 4; ++k) A.add(static_cast<int>(r), static_cast<int>(mu - 3) + k, N[static_cast<std::size_t>(k)]);
    A.rhs[r] = y[r];
  }
  // Penalty on second divided differences over the Greville abscissae, times the local spacing²
  // (zero for any straight line: its coefficients are its values at the Greville points).
  std::vector<double> g(nc);
  for (std::size_t i = 0; i < nc; ++i) g[i] = (f.spline.knots[i + 1] + f.spline.knots[i + 2] + f.spline.knots[i + 3]) / 3.0;
  const double weight = std::sqrt(o.smoothing * static_cast<double>(m) / static_cast<double>(nc));
  for (std::size_t i = 0; i < npen; ++i) {
    const double d1 = g[i + 1] - g[i], d2 = g[i + 2] - g[i + 1], sp = 0.5 * (d1 + d2);
    const int row = static_cast<int>(m + i);
    A.add(row, static_cast<int>(i), weight * sp / d1);
    A.add(row, static_cast<int>(i + 1), -weight * sp * (1 / d1 + 1 / d2));
    A.add(row, static_cast<int>(i + 2), weight * sp / d2);
  }
  SparseSolveOptions so;
  so.method = o.solver;
  const auto sol = solve_least_squares(A, so);
  ++solves;
  f.spline.coefficients = sol.x;
  f.record = {"", A.rows, A.cols, A.value.size(), o.solver, sol.assemble_s, sol.solve_s, 0};
  f.residual.resize(m);
  for (std::size_t r = 0; r < m; ++r) f.residual[r] = y[r] - f.spline.value(h[r]);
  return f;
}

std::vector<double> uniform_breaks(double a, double b, double spacing) {
  const int k = std::max(1, static_cast<int>(std::ceil((b - a) / spacing - 1e-9)));
  std::vector<double> br;
  for (int i = 0; i <= k; ++i) br.push_back(i == k ? b : a + (b - a) * i / k);
  return br;
}

// Per knot interval statistics (R1 with the leverage approximated by 4/rows: each row sees 4
// coefficients; R2 exact).
std::vector<SectionStats> interval_stats(const std::string& q, const std::vector<double>& h, const std::vector<double>& breaks,
                                         const std::vector<double>& res, const Spread& spread, const FitCriteria& cr) {
  std::vector<SectionStats> out;
  std::size_t r = 0;
  for (std::size_t k = 0; k + 1 < breaks.size(); ++k) {
    const std::size_t r0 = r;
    while (r < h.size() && (h[r] < breaks[k + 1] || k + 2 == breaks.size())) ++r;
    const double sp = spread.available() ? spread_over(spread, h, breaks[k], breaks[k + 1], cr.window_km) : std::numeric_limits<double>::quiet_NaN();
    const std::size_t nrows = r - r0;
    const double lev = nrows > 0 ? 4.0 / static_cast<double>(nrows) : 0.0;
    out.push_back(stats_of(q, static_cast<int>(k) + 1, breaks[k], breaks[k + 1], 3, res, nullptr, lev, r0, r, nrows > 4 ? 4 : 0, sp, cr));
  }
  return out;
}

// Halves the intervals marked in `split` (those at least twice the minimum spacing wide) after
// refinement round `iteration`. false, breaks unchanged: nothing marked, the refinement budget
// spent, or no marked interval wide enough — the refinement loop ends.
bool refine(std::vector<double>& breaks, const std::vector<bool>& split, int iteration, const FitOptions& o) {
  if (std::none_of(split.begin(), split.end(), [](bool b) { return b; }) || iteration >= o.max_refinements) return false;
  std::vector<double> nb{breaks.front()};
  for (std::size_t k = 0; k + 1 < breaks.size(); ++k) {
    if (split[k] && breaks[k + 1] - breaks[k] >= 2 * o.min_knot_spacing_km) nb.push_back(0.5 * (breaks[k] + breaks[k + 1]));
    nb.push_back(breaks[k + 1]);
  }
  if (nb.size() == breaks.size()) return false;
  breaks = std::move(nb);
  return true;
}

void fit_bsplines(const FitData& d, const FitOptions& o, AtmosphereFit& out) {
  const auto& h = d.altitude_km;
  const auto& cr = o.criteria;
  std::vector<std::vector<double>> oT, oL;
  for (const auto& nb : d.neighbours) oT.push_back(nb.temperature_k), oL.push_back(nb.log_density);
  const Spread sT = make_spread(d.temperature_k, oT, cr.temperature_spread_k);
  const Spread sL = make_spread(d.log_density, oL, cr.log_density_spread);
  const DensityReference ref = density_reference(d, cr);

  // Temperature.
  std::vector<double> br = uniform_breaks(h.front(), h.back(), o.initial_knot_spacing_km);
  SplineFit fT;
  std::vector<SectionStats> stT;
  for (int it = 0;; ++it) {
    fT = fit_spline(h, d.temperature_k, br, o, out.solves);
    stT = interval_stats("temperature_k", h, br, fT.residual, sT, cr);
    std::vector<bool> split(stT.size());
    for (std::size_t k = 0; k < stT.size(); ++k) split[k] = stT[k].checked && !stT[k].pass;
    if (!refine(br, split, it, o)) break;
  }
  fT.record.what = "temperature B-spline";
  out.final_solves.push_back(fT.record);
  out.temperature_spline = fT.spline;

  // ln ρ, with the kg/m³ criteria R3/R4 steering refinement as well.
  br = uniform_breaks(h.front(), h.back(), o.initial_knot_spacing_km);
  SplineFit fL;
  std::vector<SectionStats> stL;
  DensityStats ds;
  SectionStats row;
  const std::size_t n = h.size();
  for (int it = 0;; ++it) {
    fL = fit_spline(h, d.log_density, br, o, out.solves);
    stL = interval_stats("log_density", h, br, fL.residual, sL, cr);
    std::vector<double> lnfit(n), drho(n);
    for (std::size_t i = 0; i < n; ++i) {
      lnfit[i] = d.log_density[i] - fL.residual[i];
      drho[i] = std::exp(lnfit[i]) - d.density_kgpm3[i];
    }
    ds = {};
    density_domain_stats(d, lnfit, ref, cr, ds, row);
    std::vector<bool> split(stL.size());
    std::vector<double> ss(stL.size(), 0.0);
    std::size_t r = 0;
    for (std::size_t k = 0; k < stL.size(); ++k) {
      double mx = 0;
      while (r < n && (h[r] < br[k + 1] || k + 1 == stL.size())) mx = std::max(mx, std::abs(drho[r])), ss[k] += drho[r] * drho[r], ++r;
      split[k] = (stL[k].checked && !stL[k].pass) || (row.checked && mx > row.max_limit);
    }
    if (row.checked && ds.std_diff_kgpm3 > row.std_limit) {
      // R4: split the intervals holding the larger half of Σ Δρ².
      std::vector<std::size_t> idx(ss.size());
      std::iota(idx.begin(), idx.end(), 0);
      std::sort(idx.begin(), idx.end(), [&](auto a, auto b) { return ss[a] > ss[b]; });
      const double total = std::accumulate(ss.begin(), ss.end(), 0.0);
      double acc = 0;
      for (auto k : idx) {
        if (acc >= 0.5 * total) break;
        split[k] = true;
        acc += ss[k];
      }
    }
    if (!refine(br, split, it, o)) break;
  }
  fL.record.what = "log density B-spline";
  out.final_solves.push_back(fL.record);
  out.log_density_spline = fL.spline;
  double mxp = 0, mxd = 0;
  bool pass_ln = true, checked_ln = true;
  for (const auto& s : stL) mxp = std::max(mxp, s.max_prediction_std), mxd = std::max(mxd, s.max_error), pass_ln &= s.pass, checked_ln &= s.checked;
  ds.max_prediction_std_ln = mxp;
  ds.max_diff_ln = mxd;
  ds.max_curves_diff_ln = sL.available() ? spread_over(sL, h, h.front(), h.back(), cr.window_km) : std::numeric_limits<double>::quiet_NaN();
  ds.checked = checked_ln && row.checked;
  ds.pass = pass_ln && row.pass;
  out.density = ds;
  out.stats.insert(out.stats.end(), stT.begin(), stT.end());
  out.stats.insert(out.stats.end(), stL.begin(), stL.end());
  out.stats.push_back(row);
}

}  // namespace

// ---------------------------------------------------------------- public ----

std::vector<double> monomials_in_km(const std::vector<double>& a, double centre, double half_width) {
  // Σ a_k ((h − c)/w)^k = Σ_k a_k w^−k Σ_i C(k,i) h^i (−c)^(k−i)
  const std::size_t n = a.size();
  std::vector<long double> out(n, 0.0L);
  const long double c = centre, w = half_width;
  for (std::size_t k = 0; k < n; ++k) {
    long double binom = 1.0L;  // C(k, i)
    const long double ak = static_cast<long double>(a[k]) / std::pow(w, static_cast<long double>(k));
    for (std::size_t i = 0; i <= k; ++i) {
      out[i] += ak * binom * std::pow(-c, static_cast<long double>(k - i));
      binom = binom * static_cast<long double>(k - i) / static_cast<long double>(i + 1);
    }
  }
  return {out.begin(), out.end()};
}

double PolynomialSection::value(double h_km) const { return horner(coefficients_u, (h_km - centre_km) / half_width_km); }

double PolynomialSection::derivative(double h_km) const {
  const double u = (h_km - centre_km) / half_width_km;
  double p = 0;
  for (std::size_t i = coefficients_u.size(); i-- > 1;) p = p * u + static_cast<double>(i) * coefficients_u[i];
  return p / half_width_km;
}

int AtmosphereFit::temperature_section(double h_km) const {
  int k = 0;
  while (k + 1 < static_cast<int>(temperature.size()) && h_km >= temperature[static_cast<std::size_t>(k) + 1].lower_km) ++k;
  return k;
}

double AtmosphereFit::temperature_at(double h_km) const {
  if (family == ModelFamily::bspline) return temperature_spline.value(h_km);
  return temperature[static_cast<std::size_t>(temperature_section(h_km))].value(h_km);
}

double AtmosphereFit::log_density_at(double h_km) const {
  if (family == ModelFamily::bspline) return log_density_spline.value(h_km);
  return log_density.front().value(h_km);
}

AtmosphereFit fit_atmosphere(const FitData& data, const FitOptions& o) {
  const double t0 = now_s();
  if (data.rows() < 3) throw FitInputError(data.file, 0, "need at least 3 rows");
  const auto& cr = o.criteria;
  if (!(cr.std_factor > 0) || !(cr.max_factor > 0) || cr.max_order < 0 || cr.max_order > 20 || cr.max_density_order < 1 ||
      cr.max_density_order > 20 || !(cr.window_km >= 0) || !(cr.min_section_km > 0))
    throw FitInputError(data.file, 0, "criteria out of range (std_factor, max_factor > 0; orders 0..20; window_km ≥ 0; min_section_km > 0)");
  if (o.family == ModelFamily::bspline && (!(o.smoothing >= 0) || !(o.initial_knot_spacing_km > 0) || !(o.min_knot_spacing_km > 0)))
    throw FitInputError(data.file, 0, "B-spline options out of range (smoothing ≥ 0, knot spacings > 0)");
  AtmosphereFit out;
  out.family = o.family;
  out.continuity = o.family == ModelFamily::bspline ? Continuity::slope : o.continuity;
  out.bottom_km = data.altitude_km.front();
  out.top_km = data.altitude_km.back();
  if (o.family == ModelFamily::polynomial) {
    fit_temperature_polynomial(data, o, out);
    fit_density_polynomial(data, o, out);
  } else {
    fit_bsplines(data, o, out);
  }
  out.criteria_checked = true;
  out.criteria_met = true;
  for (const auto& s : out.stats) {
    out.criteria_checked &= s.checked;
    out.criteria_met &= s.pass;
  }
  out.fit_s = now_s() - t0;
  return out;
}

}  // namespace trajopt::fit
