#include "scenario/load.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <span>
#include <sstream>
#include <type_traits>
#include <variant>

#include "core/constants.hpp"
#include "core/options.hpp"
#include "core/text.hpp"
#include "output/csv.hpp"
#include "scenario/text_file.hpp"
#include "models/vehicle.hpp"
#include "scenario/ascent_parameters.hpp"
#include "scenario/atmosphere_model.hpp"
#include "scenario/element_model.hpp"
#include "scenario/mass_budget.hpp"
#include "scenario/tree.hpp"

namespace trajopt::scenario {

namespace fs = std::filesystem;

// ------------------------------------------------------------------------ enum name tables --

namespace {

template <class E>
struct EnumName {
  const char* name;
  E value;
};

constexpr EnumName<Kind> kind_names[] = {
    {"ascent", Kind::ascent}, {"falling_body", Kind::falling_body}, {"kepler", Kind::kepler},
    {"lowthrust", Kind::lowthrust}};
constexpr EnumName<StateRepresentation> state_names[] = {
    {"usm7", StateRepresentation::usm7}, {"cartesian", StateRepresentation::cartesian}};
constexpr EnumName<ThrustLaw> thrust_law_names[] = {
    {"none", ThrustLaw::none}, {"constant", ThrustLaw::constant}, {"table", ThrustLaw::table}};
constexpr EnumName<AtmosphereModel> atmosphere_names[] = {
    {"mars_gram_2005_fit", AtmosphereModel::mars_gram_2005_fit},
    {"exponential", AtmosphereModel::exponential},
    {"table", AtmosphereModel::table},
    {"none", AtmosphereModel::none}};
constexpr EnumName<AerodynamicsModel> aerodynamics_names[] = {
    {"none", AerodynamicsModel::none}, {"constant", AerodynamicsModel::constant}, {"mach_table", AerodynamicsModel::mach_table}};
constexpr EnumName<Steering> steering_names[] = {
    {"vertical", Steering::vertical},
    {"angles", Steering::angles},
    {"along_ground_velocity", Steering::along_ground_velocity},
    {"gimbal", Steering::gimbal},
    {"linear_tangent", Steering::linear_tangent}};
constexpr EnumName<StopAt> stop_names[] = {
    {"time", StopAt::time}, {"apoapsis", StopAt::apoapsis}, {"insertion", StopAt::insertion},
    {"cutoff", StopAt::cutoff}};
template <class E, std::size_t N>
std::string_view name_of(const EnumName<E> (&table)[N], E v) {
  for (const auto& e : table)
    if (e.value == v) return e.name;
  return "?";
}

}  // namespace

std::string_view to_string(Kind v) { return name_of(kind_names, v); }
std::string_view to_string(AtmosphereModel v) { return name_of(atmosphere_names, v); }
std::string_view to_string(AerodynamicsModel v) { return name_of(aerodynamics_names, v); }
std::string_view to_string(Steering v) { return name_of(steering_names, v); }
std::string_view to_string(StopAt v) { return name_of(stop_names, v); }
std::string_view to_string(StateRepresentation v) { return name_of(state_names, v); }
std::string_view to_string(ThrustLaw v) { return name_of(thrust_law_names, v); }

// ------------------------------------------------------------------------ scalar readers ----

namespace {

[[noreturn]] void fail(const SourcePos& p, const std::string& key, const std::string& msg) {
  throw ScenarioError(p.file, p.line, key, msg);
}

std::string show(const Node& n) {
  if (n.is_scalar()) return "'" + n.text + "'";
  return std::string(kind_name(n));
}

std::string fmt_num(double v) { return core::message_number(v); }

// Numbers: decimal/exponent notation, .inf / -.inf (YAML); NaN is never a valid input.
bool parse_double(std::string_view text, double& out) {
  std::string t = trim(text);
  if (t.empty()) return false;
  bool neg = false;
  std::string_view s = t;
  if (s[0] == '+' || s[0] == '-') { neg = s[0] == '-'; s.remove_prefix(1); }
  if (s == ".inf" || s == ".Inf" || s == ".INF") {
    out = neg ? -unbounded : unbounded;
    return true;
  }
  if (s.empty() || !(std::isdigit(static_cast<unsigned char>(s[0])) || s[0] == '.')) return false;
  if (s.find_first_not_of("0123456789.eE+-") != std::string_view::npos) return false;
  double v = 0;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v, std::chars_format::general);
  if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v)) return false;
  out = neg ? -v : v;
  return true;
}

double to_double(const Node& n, const std::string& key) {
  double v = 0;
  if (!n.is_scalar() || n.quoted || !parse_double(n.text, v))
    fail(n.pos, key, "expected a number, found " + show(n));
  return v;
}

double to_finite(const Node& n, const std::string& key) {
  const double v = to_double(n, key);
  if (!std::isfinite(v)) fail(n.pos, key, "must be finite, found " + show(n));
  return v;
}

long long to_int(const Node& n, const std::string& key) {
  long long v = 0;
  const std::string t = n.is_scalar() ? trim(n.text) : std::string{};
  std::string_view s = t;
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (!n.is_scalar() || n.quoted || s.empty() || ec != std::errc() || ptr != s.data() + s.size())
    fail(n.pos, key, "expected an integer, found " + show(n));
  return v;
}

bool to_bool(const Node& n, const std::string& key) {
  if (n.is_scalar() && !n.quoted) {
    const std::string t = trim(n.text);
    if (t == "true" || t == "True" || t == "TRUE") return true;
    if (t == "false" || t == "False" || t == "FALSE") return false;
  }
  fail(n.pos, key, "expected true or false, found " + show(n));
}

std::string to_string_value(const Node& n, const std::string& key) {
  if (!n.is_scalar() || trim(n.text).empty())
    fail(n.pos, key, "expected a text value, found " + show(n));
  return trim(n.text);
}

// The index of n's text in `names` ("unknown <what> 'x'; did you mean ...?" otherwise).
std::size_t to_choice(const Node& n, const std::string& key, std::span<const std::string_view> names, std::string_view what) {
  std::string valid;
  std::vector<std::string> candidates;
  for (std::string_view e : names) {
    valid += (valid.empty() ? "" : ", ") + std::string(e);
    candidates.emplace_back(e);
  }
  if (n.is_scalar() && !trim(n.text).empty()) {
    const std::string t = trim(n.text);
    for (std::size_t i = 0; i < names.size(); ++i)
      if (t == names[i]) return i;
    const std::string guess = closest(t, candidates);
    fail(n.pos, key,
         "unknown " + std::string(what) + " '" + t + "'" +
             (guess.empty() ? "" : "; did you mean '" + guess + "'?") + " (valid: " + valid + ")");
  }
  fail(n.pos, key, "expected one of " + valid + ", found " + show(n));
}

template <class E, std::size_t N>
E to_enum(const Node& n, const std::string& key, const EnumName<E> (&table)[N], const char* what) {
  std::array<std::string_view, N> names;
  for (std::size_t i = 0; i < N; ++i) names[i] = table[i].name;
  return table[to_choice(n, key, names, what)].value;
}

// Lists: a YAML sequence, or an INI value "a, b, c".
std::vector<Node> to_list(const Node& n, const std::string& key) {
  if (n.is_seq()) return n.items;
  if (n.is_scalar() && n.ini_value) {
    std::vector<Node> out;
    std::size_t start = 0;
    while (true) {
      const auto p = n.text.find(',', start);
      Node s = n;
      s.text = trim(n.text.substr(start, p == std::string::npos ? std::string::npos : p - start));
      out.push_back(s);
      if (p == std::string::npos) break;
      start = p + 1;
    }
    return out;
  }
  fail(n.pos, key, "expected a list, found " + show(n));
}

std::vector<double> to_doubles(const Node& n, const std::string& key) {
  std::vector<double> out;
  const auto items = to_list(n, key);
  for (std::size_t i = 0; i < items.size(); ++i) out.push_back(to_finite(items[i], key));
  return out;
}

// --------------------------------------------------------------------- map/section reader ---

class Section {
 public:
  // node == nullptr: the section is absent (behaves as empty; `where` locates errors).
  Section(const Node* node, std::string path, SourcePos where)
      : node_(node), path_(std::move(path)), where_(std::move(where)) {
    if (node_ && !node_->is_map())
      fail(node_->pos, path_, "expected a mapping of keys, found " + show(*node_));
  }

  bool present() const { return node_ != nullptr; }
  const std::string& path() const { return path_; }
  const SourcePos& where() const { return where_; }
  std::string key(std::string_view k) const {
    return path_.empty() ? std::string(k) : path_ + "." + std::string(k);
  }

  // Unknown-key check with did-you-mean.
  void allow(const std::vector<std::string>& keys) const {
    if (!node_) return;
    for (const auto& e : node_->entries) {
      if (std::find(keys.begin(), keys.end(), e.key) != keys.end()) continue;
      const std::string guess = closest(e.key, keys);
      std::string valid;
      for (const auto& k : keys) valid += (valid.empty() ? "" : ", ") + k;
      fail(e.key_pos, key(e.key),
           "unknown key '" + e.key + "'" +
               (guess.empty() ? " (valid keys here: " + valid + ")"
                              : "; did you mean '" + guess + "'?"));
    }
  }

  const MapEntry* entry(std::string_view k) const { return node_ ? node_->find(k) : nullptr; }
  const Node* get(std::string_view k) const {
    const MapEntry* e = entry(k);
    return e ? &e->value : nullptr;
  }
  bool has(std::string_view k) const { return get(k) != nullptr; }
  [[noreturn]] void missing(std::string_view k) const {
    fail(where_, key(k), "missing required key");
  }
  const Node& require(std::string_view k) const {
    const Node* n = get(k);
    if (!n) missing(k);
    return *n;
  }
  void forbid(std::string_view k, const std::string& why) const {
    if (const MapEntry* e = entry(k)) fail(e->key_pos, key(k), why);
  }

  double num(std::string_view k) const { return to_finite(require(k), key(k)); }
  double num(std::string_view k, double def) const {
    const Node* n = get(k);
    return n ? to_finite(*n, key(k)) : def;
  }
  std::optional<double> opt_num(std::string_view k) const {
    const Node* n = get(k);
    if (!n) return std::nullopt;
    return to_finite(*n, key(k));
  }
  std::string str(std::string_view k) const { return to_string_value(require(k), key(k)); }
  std::string str(std::string_view k, const std::string& def) const {
    const Node* n = get(k);
    return n ? to_string_value(*n, key(k)) : def;
  }
  Section sub(std::string_view k) const {
    const MapEntry* e = entry(k);
    SourcePos w = e ? e->key_pos : where_;
    return Section(e ? &e->value : nullptr, key(k), w);
  }
  Section require_sub(std::string_view k) const {
    if (!has(k)) fail(where_, key(k), "missing required section");
    return sub(k);
  }
  const SourcePos& pos_of(std::string_view k) const {
    const Node* n = get(k);
    return n ? n->pos : where_;
  }

 private:
  const Node* node_;
  std::string path_;
  SourcePos where_;
};

// Value checks: the error points at the value's own line.
void check(bool ok, const Section& s, std::string_view k, const std::string& msg) {
  if (!ok) fail(s.pos_of(k), s.key(k), msg);
}
double positive(const Section& s, std::string_view k, double v) {
  check(v > 0, s, k, "must be > 0, found " + fmt_num(v));
  return v;
}
double non_negative(const Section& s, std::string_view k, double v, const char* what = "") {
  check(v >= 0, s, k, std::string("must be >= 0") + what + ", found " + fmt_num(v));
  return v;
}
double in_range(const Section& s, std::string_view k, double v, double lo, double hi) {
  check(v >= lo && v <= hi, s, k,
        "must be in [" + fmt_num(lo) + ", " + fmt_num(hi) + "], found " + fmt_num(v));
  return v;
}

// ------------------------------------------------------------ declarative options sections --

// The keys of `rows` that the section gives, read into o by their types (absent keys keep the
// struct's defaults); then the struct's own check(), its error named by key, file and line.
// `extra`: further keys this section allows, read by the caller.
template <class O>
void read_options(const Section& s, O& o, std::span<const core::Option<O>> rows, std::vector<std::string> extra = {}) {
  for (const auto& row : rows) extra.emplace_back(row.key);
  s.allow(extra);
  for (const auto& row : rows) {
    const Node* n = s.get(row.key);
    if (!n) continue;
    const std::string key = s.key(row.key);
    std::visit(
        [&](const auto& m) {
          using M = std::remove_cvref_t<decltype(m)>;
          if constexpr (std::is_same_v<M, core::Choice<O>>) {
            m.set(o, static_cast<int>(to_choice(*n, key, m.names, row.subject)));
          } else {
            auto& v = o.*m;
            using T = std::remove_cvref_t<decltype(v)>;
            if constexpr (std::is_same_v<T, double>) {
              v = to_finite(*n, key);
            } else if constexpr (std::is_same_v<T, bool>) {
              v = to_bool(*n, key);
            } else if constexpr (std::is_same_v<T, std::vector<double>>) {
              const bool list = n->is_seq() || (n->is_scalar() && n->ini_value && n->text.find(',') != std::string::npos);
              v = (row.flags & core::scalar_or_list) && !list ? std::vector<double>{to_finite(*n, key)} : to_doubles(*n, key);
              check(!v.empty() || !(row.flags & core::scalar_or_list), s, row.key, "needs at least one value");
            } else if (row.flags & core::zero_is_auto) {
              // "auto" is the word for 0, so a written 0 is out of range
              if (n->is_scalar() && !n->quoted && trim(n->text) == "auto") {
                v = 0;
                return;
              }
              long long x = 0;
              const std::string t = n->is_scalar() && !n->quoted ? trim(n->text) : std::string{};
              auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
              if (t.empty() || ec != std::errc() || ptr != t.data() + t.size())
                fail(n->pos, key, "expected an integer >= 1 or 'auto', found " + show(*n));
              if (!row.range.contains(static_cast<double>(x))) fail(n->pos, key, core::out_of_range(row, true, t));
              v = static_cast<T>(x);
            } else {
              const long long x = to_int(*n, key);
              if (!row.range.contains(static_cast<double>(x))) fail(n->pos, key, core::out_of_range(row, true, std::to_string(x)));
              v = static_cast<T>(x);
            }
          }
        },
        row.member);
  }
  if (const auto e = o.check()) {
    const std::string_view k = !s.has(e->key) && !e->other_key.empty() && s.has(e->other_key) ? e->other_key : e->key;
    check(false, s, k, e->message);
  }
}

// ---------------------------------------------------------------------------------- tables --

struct Row {
  std::vector<double> v;
  SourcePos pos;
};

std::vector<Row> read_csv(const Node& n, const std::string& key, std::size_t min_cols,
                          std::size_t max_cols) {
  fs::path p(trim(n.text));
  if (p.is_relative()) p = fs::path(n.pos.dir.empty() ? "." : n.pos.dir) / p;
  const std::string file = p.lexically_normal().string();
  std::string text;
  try {
    text = read_text_file(file);
  } catch (const FileReadError& e) {
    fail(n.pos, key, e.unopenable() ? "cannot open table file '" + file + "'" : "table file '" + file + "' " + e.what());
  }
  std::vector<Row> rows;
  bool header_allowed = true;
  for (const output::CsvLine& record : output::csv_lines(text)) {
    const std::vector<std::string>& cells = record.cells;
    SourcePos rp{file, record.line, n.pos.dir};
    double first = 0;
    if (header_allowed && !parse_double(cells[0], first)) {  // a header row names the columns
      header_allowed = false;
      continue;
    }
    header_allowed = false;
    if (cells.size() < min_cols || cells.size() > max_cols)
      fail(rp, key,
           "expected " + std::to_string(min_cols) +
               (max_cols > min_cols ? " or " + std::to_string(max_cols) : std::string{}) +
               " columns, found " + std::to_string(cells.size()));
    Row r;
    r.pos = rp;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      double v = 0;
      if (!parse_double(cells[i], v) || !std::isfinite(v))
        fail(rp, key, "column " + std::to_string(i + 1) + ": '" + cells[i] + "' is not a number");
      r.v.push_back(v);
    }
    if (!rows.empty() && rows.front().v.size() != r.v.size())
      fail(rp, key, "row has " + std::to_string(r.v.size()) + " columns, the first row has " +
                        std::to_string(rows.front().v.size()));
    rows.push_back(std::move(r));
  }
  if (rows.empty()) fail(SourcePos{file, 0, ""}, key, "table file has no data rows");
  return rows;
}

// A table: inline list of rows [[x, y], ...] or a CSV path relative to the file it is written in.
std::vector<Row> read_table(const Node& n, const std::string& key, std::size_t min_cols,
                            std::size_t max_cols) {
  if (n.is_scalar()) {
    double dummy = 0;
    if (!n.quoted && parse_double(n.text, dummy))
      fail(n.pos, key, "expected a table (list of rows) or a CSV file path, found " + show(n));
    return read_csv(n, key, min_cols, max_cols);
  }
  if (!n.is_seq() || n.items.empty())
    fail(n.pos, key, "expected a table (list of rows) or a CSV file path, found " + show(n));
  std::vector<Row> rows;
  for (std::size_t i = 0; i < n.items.size(); ++i) {
    const Node& item = n.items[i];
    const std::string rk = key + " row " + std::to_string(i + 1);
    if (!item.is_seq()) fail(item.pos, key, "row " + std::to_string(i + 1) + ": expected a list of numbers, found " + show(item));
    if (item.items.size() < min_cols || item.items.size() > max_cols)
      fail(item.pos, key,
           "row " + std::to_string(i + 1) + ": expected " + std::to_string(min_cols) +
               (max_cols > min_cols ? " or " + std::to_string(max_cols) : std::string{}) +
               " columns, found " + std::to_string(item.items.size()));
    Row r;
    r.pos = item.pos;
    for (const auto& c : item.items) r.v.push_back(to_finite(c, key));
    if (!rows.empty() && rows.front().v.size() != r.v.size())
      fail(item.pos, key, "row " + std::to_string(i + 1) + " has " + std::to_string(r.v.size()) +
                              " columns, the first row has " + std::to_string(rows.front().v.size()));
    rows.push_back(std::move(r));
  }
  return rows;
}

void strictly_increasing(const std::vector<Row>& rows, std::size_t col, const std::string& key,
                         const char* colname) {
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (!(rows[i].v[col] > rows[i - 1].v[col]))
      fail(rows[i].pos, key,
           "row " + std::to_string(i + 1) + ": " + colname + " " + fmt_num(rows[i].v[col]) +
               " does not increase (previous " + fmt_num(rows[i - 1].v[col]) +
               "); the table must be strictly increasing in " + colname);
}

void column_check(const std::vector<Row>& rows, std::size_t col, const std::string& key,
                  const char* colname, bool strict_positive) {
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double v = rows[i].v[col];
    if (strict_positive ? !(v > 0) : !(v >= 0))
      fail(rows[i].pos, key,
           "row " + std::to_string(i + 1) + ": " + colname + " must be " +
               (strict_positive ? "> 0" : ">= 0") + ", found " + fmt_num(v));
  }
}

// ------------------------------------------------------------------------------- sections ---

Body read_body(const Section& s) {
  s.allow({"name", "mu_m3ps2", "radius_m", "rotation_rate_radps", "j2"});
  Body b;
  b.name = s.str("name");
  b.mu_m3ps2 = positive(s, "mu_m3ps2", s.num("mu_m3ps2"));
  b.radius_m = positive(s, "radius_m", s.num("radius_m"));
  b.rotation_rate_radps = s.num("rotation_rate_radps");
  b.j2 = s.num("j2", 0.0);
  return b;
}

Atmosphere read_atmosphere(const Section& s) {
  s.allow({"model", "mars_gram_2005_fit", "exponential", "table", "gas"});
  Atmosphere a;
  a.model = to_enum(s.require("model"), s.key("model"), atmosphere_names, "atmosphere model");
  // Blocks of models that are not selected may stay (presets); only the selected one is read.
  switch (a.model) {
    case AtmosphereModel::none: break;
    case AtmosphereModel::mars_gram_2005_fit: {
      const Section f = s.require_sub("mars_gram_2005_fit");
      f.allow({"temperature_sections", "log_density_coefficients", "upper_density_scale_height_m",
               "upper_temperature_k"});
      auto& m = a.mars_gram_2005_fit;
      const Node& secs = f.require("temperature_sections");
      const auto items = to_list(secs, f.key("temperature_sections"));
      if (items.empty()) fail(secs.pos, f.key("temperature_sections"), "needs at least one section");
      for (std::size_t i = 0; i < items.size(); ++i) {
        const Section t(&items[i], f.key("temperature_sections") + "." + std::to_string(i + 1),
                        items[i].pos);
        t.allow({"lower_altitude_km", "upper_altitude_km", "coefficients_k"});
        TemperatureSection ts;
        ts.lower_altitude_km = t.num("lower_altitude_km");
        ts.upper_altitude_km = t.num("upper_altitude_km");
        check(ts.lower_altitude_km < ts.upper_altitude_km, t, "upper_altitude_km",
              "upper_altitude_km " + fmt_num(ts.upper_altitude_km) +
                  " must be greater than lower_altitude_km " + fmt_num(ts.lower_altitude_km));
        if (!m.temperature_sections.empty())
          check(ts.lower_altitude_km == m.temperature_sections.back().upper_altitude_km, t,
                "lower_altitude_km",
                "sections must be contiguous: lower_altitude_km " + fmt_num(ts.lower_altitude_km) +
                    " differs from the previous upper_altitude_km " +
                    fmt_num(m.temperature_sections.back().upper_altitude_km));
        ts.coefficients_k = to_doubles(t.require("coefficients_k"), t.key("coefficients_k"));
        check(!ts.coefficients_k.empty(), t, "coefficients_k", "needs at least one coefficient");
        m.temperature_sections.push_back(std::move(ts));
      }
      m.log_density_coefficients =
          to_doubles(f.require("log_density_coefficients"), f.key("log_density_coefficients"));
      check(!m.log_density_coefficients.empty(), f, "log_density_coefficients",
            "needs at least one coefficient");
      m.upper_density_scale_height_m =
          positive(f, "upper_density_scale_height_m", f.num("upper_density_scale_height_m", 25.0e3));
      m.upper_temperature_k = positive(f, "upper_temperature_k", f.num("upper_temperature_k", 136.5));
      break;
    }
    case AtmosphereModel::exponential: {
      const Section e = s.require_sub("exponential");
      e.allow({"surface_density_kgpm3", "scale_height_m", "reference_altitude_m", "temperature_k", "reference_pressure_pa"});
      auto& x = a.exponential;
      x.surface_density_kgpm3 = positive(e, "surface_density_kgpm3", e.num("surface_density_kgpm3"));
      x.scale_height_m = positive(e, "scale_height_m", e.num("scale_height_m"));
      x.reference_altitude_m = e.num("reference_altitude_m", 0.0);
      if (auto t = e.opt_num("temperature_k")) x.temperature_k = positive(e, "temperature_k", *t);
      if (auto p = e.opt_num("reference_pressure_pa")) x.reference_pressure_pa = positive(e, "reference_pressure_pa", *p);
      break;
    }
    case AtmosphereModel::table: {
      const std::string k = s.key("table");
      if (!s.has("table")) s.missing("table");
      const auto rows = read_table(s.require("table"), k, 3, 4);
      if (rows.size() < 2) fail(s.pos_of("table"), k, "needs at least 2 rows");
      strictly_increasing(rows, 0, k, "altitude_m");
      column_check(rows, 1, k, "temperature_k", true);
      column_check(rows, 2, k, "density_kgpm3", true);
      // The optional pressure column: positive and falling with altitude (hydrostatic), so the
      // pad is where a nozzle's back-pressure loss is largest.
      const bool with_p = rows.front().v.size() == 4;
      if (with_p) column_check(rows, 3, k, "pressure_pa", true);
      for (std::size_t i = 1; with_p && i < rows.size(); ++i)
        if (!(rows[i].v[3] < rows[i - 1].v[3]))
          fail(rows[i].pos, k, "row " + std::to_string(i + 1) + ": pressure_pa " + fmt_num(rows[i].v[3]) +
                                   " does not fall with altitude (previous " + fmt_num(rows[i - 1].v[3]) + ")");
      for (const auto& r : rows)
        a.table.push_back({r.v[0], r.v[1], r.v[2], with_p ? std::optional<double>(r.v[3]) : std::nullopt});
      break;
    }
  }
  const Section g = s.sub("gas");
  g.allow({"adiabatic_index", "molar_mass_kgpmol", "universal_gas_constant_jpmolk"});
  a.gas.adiabatic_index = g.num("adiabatic_index", 1.35);
  check(a.gas.adiabatic_index > 1, g, "adiabatic_index",
        "must be > 1, found " + fmt_num(a.gas.adiabatic_index));
  a.gas.molar_mass_kgpmol = positive(g, "molar_mass_kgpmol", g.num("molar_mass_kgpmol", 0.04334));
  a.gas.universal_gas_constant_jpmolk =
      positive(g, "universal_gas_constant_jpmolk", g.num("universal_gas_constant_jpmolk", 8.3144598));
  return a;
}

// model: given, else mach_table with cd_mach, constant with cd (both given: model required).
// A C_D(Mach) table needs a speed of sound, which an exponential atmosphere without a
// temperature (and no atmosphere) does not have.
Aerodynamics read_aerodynamics(const Section& s, const Atmosphere& atm) {
  s.allow({"model", "reference_area_m2", "cd", "cd_mach"});
  Aerodynamics a;
  if (const Node* n = s.get("model")) {
    a.model = to_enum(*n, s.key("model"), aerodynamics_names, "aerodynamics model");
  } else if (s.has("cd_mach") && s.has("cd")) {
    fail(s.entry("cd_mach")->key_pos, s.key("cd_mach"), "both cd and cd_mach are given: choose with model: constant or mach_table");
  } else if (s.has("cd_mach")) {
    a.model = AerodynamicsModel::mach_table;
  } else if (s.has("cd")) {
    a.model = AerodynamicsModel::constant;
  } else {
    fail(s.where(), s.key("model"), "missing required key (or give cd or cd_mach)");
  }
  // Blocks of models that are not selected may stay (presets); only the selected one is read.
  if (a.model == AerodynamicsModel::none) {
    a.reference_area_m2 = non_negative(s, "reference_area_m2", s.num("reference_area_m2", 0.0));
    return a;
  }
  a.reference_area_m2 = non_negative(s, "reference_area_m2", s.num("reference_area_m2"));
  if (a.model == AerodynamicsModel::constant) {
    a.cd = non_negative(s, "cd", s.num("cd"));
    return a;
  }
  const std::string k = s.key("cd_mach");
  const auto rows = read_table(s.require("cd_mach"), k, 2, 2);
  column_check(rows, 0, k, "mach", false);
  strictly_increasing(rows, 0, k, "mach");
  column_check(rows, 1, k, "cd", false);
  for (const auto& r : rows) a.cd_mach.push_back({r.v[0], r.v[1]});
  if (atm.model == AtmosphereModel::exponential && !atm.exponential.temperature_k)
    fail(s.pos_of("cd_mach"), k,
         "a C_D(Mach) table needs a speed of sound: give atmosphere.exponential.temperature_k (or use model: constant)");
  return a;
}

Launch read_launch(const Section& s) {
  s.allow({"latitude_deg", "longitude_deg", "altitude_m", "azimuth_deg"});  // azimuth_deg: read_guidance
  Launch l;
  l.latitude_deg = in_range(s, "latitude_deg", s.num("latitude_deg"), -90, 90);
  l.longitude_deg = in_range(s, "longitude_deg", s.num("longitude_deg"), -360, 360);
  l.altitude_m = s.num("altitude_m");
  return l;
}

// thrust_table of a stage or an element (rows [time_s, thrust_n] or [..., isp_s]; a missing Isp
// column is filled with `isp_s`).
std::vector<ThrustPoint> read_thrust_table(const Section& st, double isp_s) {
  std::vector<ThrustPoint> out;
  const Node* t = st.get("thrust_table");
  if (!t) return out;
  const std::string k = st.key("thrust_table");
  const auto rows = read_table(*t, k, 2, 3);
  if (rows.size() < 2) fail(t->pos, k, "needs at least 2 rows [time_s, thrust_n(, isp_s)] (linear between rows)");
  column_check(rows, 0, k, "time_s", false);
  strictly_increasing(rows, 0, k, "time_s");
  column_check(rows, 1, k, "thrust_n", false);
  if (rows.front().v.size() == 3) column_check(rows, 2, k, "isp_s", true);
  for (const auto& r : rows) out.push_back({r.v[0], r.v[1], r.v.size() == 3 ? r.v[2] : isp_s});
  return out;
}

// The engine of a stage or element: thrust_n and isp_s (fixed thrust, or with a thrust_table),
// or the vacuum form vacuum_thrust_n, vacuum_isp_s and nozzle_exit_area_m2, which delivers
// T_vac − p(h)·A_e at the mass flow T_vac/(g0 Isp_vac) (docs/model.md §6).
void read_engine(const Section& e, bool parameter_mode, double& thrust, double& isp, std::optional<double>& exit_area) {
  const char* vacuum_keys[] = {"nozzle_exit_area_m2", "vacuum_thrust_n", "vacuum_isp_s"};
  const char* given = nullptr;
  for (const char* k : vacuum_keys)
    if (!given && e.has(k)) given = k;
  if (!given) {
    thrust = non_negative(e, "thrust_n", e.num("thrust_n"));
    isp = positive(e, "isp_s", e.num("isp_s"));
    return;
  }
  if (parameter_mode)
    e.forbid(given, "not used in parameter mode (its stages fly a fixed thrust, which T_T1 and T_T2 replace): use "
                    "explicit or program mode (burns, guidance)");
  for (const char* k : {"thrust_n", "isp_s"})
    e.forbid(k, "give either thrust_n and isp_s (a fixed thrust) or vacuum_thrust_n, vacuum_isp_s and nozzle_exit_area_m2, not both");
  e.forbid("thrust_table",
           "a thrust table cannot be combined with nozzle_exit_area_m2: a table's thrust is the delivered one "
           "(docs/model.md §6)");
  thrust = positive(e, "vacuum_thrust_n", e.num("vacuum_thrust_n"));
  isp = positive(e, "vacuum_isp_s", e.num("vacuum_isp_s"));
  exit_area = non_negative(e, "nozzle_exit_area_m2", e.num("nozzle_exit_area_m2"), " (an area)");
}

// vehicle.stages.N.element_groups: parallel elements (strap-on boosters) of one stage.
std::vector<ElementGroup> read_element_groups(const Section& st, bool parameter_mode) {
  std::vector<ElementGroup> out;
  const Node* list = st.get("element_groups");
  if (!list) return out;
  const auto items = to_list(*list, st.key("element_groups"));
  for (std::size_t i = 0; i < items.size(); ++i) {
    const Section e(&items[i], st.key("element_groups") + "." + std::to_string(i + 1), items[i].pos);
    e.allow({"name", "count", "thrust_n", "isp_s", "thrust_table", "vacuum_thrust_n", "vacuum_isp_s", "nozzle_exit_area_m2",
             "propellant_kg", "inert_kg", "burn_time_s", "ignition_s", "after_group"});
    ElementGroup g;
    g.name = e.str("name", "group" + std::to_string(i + 1));
    const long long n = e.has("count") ? to_int(e.require("count"), e.key("count")) : 1;
    check(n >= 1 && n <= 1000, e, "count", "must be in 1..1000, found " + std::to_string(n));
    g.count = static_cast<int>(n);
    read_engine(e, parameter_mode, g.thrust_n, g.isp_s, g.nozzle_exit_area_m2);
    g.thrust_table = read_thrust_table(e, g.isp_s);
    g.propellant_kg = non_negative(e, "propellant_kg", e.num("propellant_kg"), " (a mass)");
    g.inert_kg = non_negative(e, "inert_kg", e.num("inert_kg"), " (a mass)");
    if (e.has("ignition_s") && e.has("after_group"))
      fail(e.entry("after_group")->key_pos, e.key("after_group"), "give either ignition_s or after_group, not both");
    g.ignition_s = non_negative(e, "ignition_s", e.num("ignition_s", 0.0));
    if (const Node* a = e.get("after_group")) {
      const long long k = to_int(*a, e.key("after_group"));
      check(k >= 1 && k <= static_cast<long long>(i), e, "after_group",
            "must name an earlier group of this stage (1.." + std::to_string(i) + "), found " + std::to_string(k));
      g.after_group = static_cast<int>(k);
    }
    // The element burns only what it carries: until dry, or for burn_time_s if it is dry no sooner.
    const models::Stage el = element_model(g);
    const double dry = models::time_to_dry_s(el, g.propellant_kg);
    if (auto b = e.opt_num("burn_time_s")) {
      g.burn_time_s = positive(e, "burn_time_s", *b);
      const double used = models::propellant_used_kg(el, *b);
      check(used <= g.propellant_kg * (1 + 1e-9), e, "burn_time_s",
            "burning " + fmt_num(*b) + " s uses " + fmt_num(used) + " kg per element, more than propellant_kg " +
                fmt_num(g.propellant_kg) + " (it runs dry after " + fmt_num(dry) + " s)");
    } else {
      check(std::isfinite(dry) && dry > 0, e, "propellant_kg",
            "the element never runs dry (no thrust, or its thrust table ends first): give burn_time_s");
    }
    out.push_back(std::move(g));
  }
  return out;
}

// parameter_mode: the lift-off mass and loaded propellant follow from the ascent parameters
// (burn times × mass flow + the insertion reserve), so the keys that would set them are errors.
// payload_from_glom (design.objective max_payload): the lift-off mass is required and the payload
// is what it leaves (docs/formulation.md §8), so payload_kg is an error and 0 here.
Vehicle read_vehicle(const Section& s, bool parameter_mode, bool payload_from_glom) {
  s.allow({"payload_kg", "initial_mass_kg", "stages"});
  const std::string derived =
      "not used in parameter mode: the lift-off mass and the loaded propellant follow from the ascent parameters "
      "(burn times x mass flow, plus the insertion reserve)";
  if (parameter_mode) s.forbid("initial_mass_kg", derived);
  Vehicle v;
  if (payload_from_glom) {
    s.forbid("payload_kg", "not used with design.objective max_payload: the payload is what initial_mass_kg leaves");
    if (!s.has("initial_mass_kg")) fail(s.where(), s.key("initial_mass_kg"), "missing required key (design.objective max_payload fixes the lift-off mass)");
  } else {
    v.payload_kg = non_negative(s, "payload_kg", s.num("payload_kg"), " (a mass)");
  }
  if (auto m = s.opt_num("initial_mass_kg")) v.initial_mass_kg = positive(s, "initial_mass_kg", *m);
  const Node& list = s.require("stages");
  const auto items = to_list(list, s.key("stages"));
  if (items.empty()) fail(list.pos, s.key("stages"), "needs at least one stage");
  double dry = v.payload_kg, loaded = 0;
  bool has_groups = false;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const Section st(&items[i], s.key("stages") + "." + std::to_string(i + 1), items[i].pos);
    st.allow({"name", "inert_kg", "inert_per_propellant", "propellant_kg", "thrust_n", "isp_s", "thrust_table",
              "vacuum_thrust_n", "vacuum_isp_s", "nozzle_exit_area_m2", "separation_s", "reference_area_m2", "element_groups"});
    if (parameter_mode) st.forbid("propellant_kg", derived);
    Stage g;
    g.name = st.str("name", "stage" + std::to_string(i + 1));
    g.inert_kg = non_negative(st, "inert_kg", st.num("inert_kg"), " (a mass)");
    if (auto p = st.opt_num("propellant_kg"))
      g.propellant_kg = non_negative(st, "propellant_kg", *p, " (a mass)");
    read_engine(st, parameter_mode, g.thrust_n, g.isp_s, g.nozzle_exit_area_m2);
    g.thrust_table = read_thrust_table(st, g.isp_s);
    g.inert_per_propellant = non_negative(st, "inert_per_propellant", st.num("inert_per_propellant", 0.0));
    g.element_groups = read_element_groups(st, parameter_mode);
    if (auto sep = st.opt_num("separation_s")) {
      if (i + 1 == items.size())
        fail(st.pos_of("separation_s"), st.key("separation_s"),
             "the last stage is never separated (it carries the payload into orbit)");
      g.separation_s = non_negative(st, "separation_s", *sep);
    }
    if (auto a = st.opt_num("reference_area_m2")) g.reference_area_m2 = non_negative(st, "reference_area_m2", *a);
    dry += g.inert_kg;
    for (const auto& e : g.element_groups) dry += e.count * e.inert_kg;
    // Loaded for certain (mission/ascent_from_scenario.cpp explicit_initial_mass_kg): the given
    // propellant_kg with its inert share, the element groups' propellant.
    loaded += g.propellant_kg.value_or(0.0) * (1.0 + g.inert_per_propellant);
    for (const auto& e : g.element_groups) loaded += e.count * e.propellant_kg;
    has_groups = has_groups || !g.element_groups.empty();
    v.stages.push_back(std::move(g));
  }
  if (v.initial_mass_kg) {
    check(*v.initial_mass_kg >= dry, s, "initial_mass_kg",
          "initial_mass_kg " + fmt_num(*v.initial_mass_kg) + " is less than payload + inert masses " +
              fmt_num(dry) + (has_groups ? " (element groups included)" : ""));
    check(*v.initial_mass_kg >= (dry + loaded) * (1 - 1e-9), s, "initial_mass_kg",
          "initial_mass_kg " + fmt_num(*v.initial_mass_kg) + " is less than payload + inert masses + loaded propellant " +
              fmt_num(dry + loaded) + " (propellant_kg and its inert_per_propellant share, element groups)");
    // Separations drop at most the inert masses of all stages but the last: something must remain.
    double dropped = 0;
    for (std::size_t i = 0; i + 1 < v.stages.size(); ++i) dropped += v.stages[i].inert_kg;
    check(*v.initial_mass_kg > dropped, s, "initial_mass_kg",
          "initial_mass_kg " + fmt_num(*v.initial_mass_kg) + " leaves no mass after the separations (inert masses of stages 1.." +
              std::to_string(v.stages.size() - 1) + ": " + fmt_num(dropped) + " kg); it must be greater");
  }
  return v;
}

// Explicit mode without initial_mass_kg: the lift-off mass is payload + Σ(inert + propellant_kg),
// and the separations (all stages but the last at most) must leave some of it.
void check_explicit_liftoff_mass(const Section& s, const Vehicle& v) {
  if (v.initial_mass_kg) return;
  double m = v.payload_kg, dropped = 0;
  for (std::size_t i = 0; i < v.stages.size(); ++i) {
    m += v.stages[i].inert_kg + v.stages[i].propellant_kg.value_or(0.0);
    if (i + 1 < v.stages.size()) dropped += v.stages[i].inert_kg;
  }
  if (!(m > dropped))
    fail(s.where(), s.key("initial_mass_kg"),
         "missing: the lift-off mass payload + inert + propellant_kg = " + fmt_num(m) +
             " kg leaves no mass after the separations (" + fmt_num(dropped) +
             " kg dropped); give initial_mass_kg or propellant_kg");
}

// Explicit mode with vehicle.initial_mass_kg: the stages without propellant_kg load what their
// burns use (at the design variables' values, as `propagate` flies them), and it must fit in what
// the lift-off mass leaves above the payload, the element groups and the inert masses with their
// inert_per_propellant share (scenario/mass_budget.hpp; the model would otherwise stop without
// a line).
void check_liftoff_budget(const Section& vehicle, const Scenario& sc) {
  if (!sc.vehicle.initial_mass_kg) return;
  std::vector<double> burned(sc.vehicle.stages.size(), 0.0);
  for (const auto& b : sc.burns) {
    const auto i = static_cast<std::size_t>(b.stage - 1);
    burned[i] += b.throttle * models::propellant_used_kg(stage_model(sc.vehicle.stages[i]), b.duration_s);
  }
  const MassBudget mb = mass_budget(sc.vehicle, burned);
  const double m0 = *sc.vehicle.initial_mass_kg, free = m0 - mb.fixed_kg - mb.loaded_kg;
  const std::string what = sc.design && sc.design->objective == Objective::max_payload ? "" : "payload + ";
  check(free >= -1e-9 * m0, vehicle, "initial_mass_kg",
        "initial_mass_kg " + fmt_num(m0) + " is less than " + what + "inert masses + propellant_kg " + fmt_num(mb.fixed_kg + mb.loaded_kg) +
            " (element groups, and the inert_per_propellant share of the " + fmt_num(mb.burns_need_kg) +
            " kg the burns of stages without propellant_kg use)");
  check(mb.burns_need_kg <= free + 1e-9 * m0, vehicle, "initial_mass_kg",
        "initial_mass_kg " + fmt_num(m0) + " leaves " + fmt_num(free) + " kg of propellant, but the burns of the stages without "
        "propellant_kg use " + fmt_num(mb.burns_need_kg) + " kg: the mass would fall below the dry mass (give "
        "vehicle.stages.N.propellant_kg to end a burn when its stage runs dry)");
}

// Element groups ignite relative to their stage's first burn (mission/ascent_from_scenario.cpp):
// a stage with element groups needs a burn.
void check_element_groups_ignite(const Section& vehicle, const Vehicle& v, const std::vector<Burn>& burns) {
  for (std::size_t i = 0; i < v.stages.size(); ++i) {
    const int stage = static_cast<int>(i) + 1;
    if (v.stages[i].element_groups.empty() ||
        std::any_of(burns.begin(), burns.end(), [&](const Burn& b) { return b.stage == stage; }))
      continue;
    const auto items = to_list(vehicle.require("stages"), vehicle.key("stages"));
    const Section st(&items[i], vehicle.key("stages") + "." + std::to_string(stage), items[i].pos);
    fail(st.pos_of("element_groups"), st.key("element_groups"),
         "stage " + std::to_string(stage) + " has element groups but no burn in burns ignites it");
  }
}

// Vacuum-form engines (nozzle_exit_area_m2 > 0) need the ambient pressure p(h), and must
// deliver thrust on the pad, where p is largest: throttle × T_vac − p_pad·A_e > 0 (docs/model.md §6).
void check_back_pressure(const Section& vehicle, const Scenario& sc) {
  auto area = [](const std::optional<double>& a) { return a.value_or(0.0); };
  bool any = false;
  for (const auto& st : sc.vehicle.stages) {
    any = any || area(st.nozzle_exit_area_m2) > 0;
    for (const auto& g : st.element_groups) any = any || area(g.nozzle_exit_area_m2) > 0;
  }
  if (!any) return;
  const models::Atmosphere atm(atmosphere_model(sc.atmosphere, sc.body));
  const double h = sc.launch.altitude_m;
  const double p = atm.has_density() && atm.has_pressure() ? atm.pressure(h, atm.section_at(h)) : 0.0;
  auto check_engine = [&](const Section& e, const models::Stage& engine, double throttle, const std::string& what) {
    if (!(engine.nozzle_exit_area_m2 > 0)) return;
    check(atm.has_pressure(), e, "nozzle_exit_area_m2",
          "needs the ambient pressure, which atmosphere.table gives only with a fourth column pressure_pa");
    const double t = models::delivered_thrust_n(engine, throttle, p);
    check(t > 0, e, "nozzle_exit_area_m2",
          what + " delivers " + fmt_num(t) + " N on the pad: " + fmt_num(throttle * engine.thrust_n) + " N vacuum thrust − " +
              fmt_num(p) + " Pa × " + fmt_num(engine.nozzle_exit_area_m2) + " m² (it must stay > 0)");
  };
  const auto stages = to_list(vehicle.require("stages"), vehicle.key("stages"));  // Sections point into these lists
  for (std::size_t i = 0; i < sc.vehicle.stages.size() && i < stages.size(); ++i) {
    const Stage& st = sc.vehicle.stages[i];
    const Section ss(&stages[i], vehicle.key("stages") + "." + std::to_string(i + 1), stages[i].pos);
    double throttle = 1.0;
    for (const auto& b : sc.burns)
      if (b.stage == static_cast<int>(i) + 1) throttle = std::min(throttle, b.throttle);
    check_engine(ss, stage_model(st), throttle, "the stage" + std::string(throttle < 1 ? " at its lowest throttle" : ""));
    if (st.element_groups.empty()) continue;
    const auto groups = to_list(ss.require("element_groups"), ss.key("element_groups"));
    for (std::size_t k = 0; k < st.element_groups.size() && k < groups.size(); ++k)
      check_engine(Section(&groups[k], ss.key("element_groups") + "." + std::to_string(k + 1), groups[k].pos),
                   element_model(st.element_groups[k]), 1.0, "each element");
  }
}

std::vector<Burn> read_burns(const Node& list, const std::string& key, Vehicle& vehicle) {
  std::vector<Burn> burns;
  const auto items = to_list(list, key);
  if (items.empty()) fail(list.pos, key, "needs at least one burn");
  const int n_stages = static_cast<int>(vehicle.stages.size());
  for (std::size_t i = 0; i < items.size(); ++i) {
    const Section b(&items[i], key + "." + std::to_string(i + 1), items[i].pos);
    b.allow({"stage", "start_s", "duration_s", "throttle"});
    Burn burn;
    const long long st = to_int(b.require("stage"), b.key("stage"));
    check(st >= 1 && st <= n_stages, b, "stage",
          "stage " + std::to_string(st) + " does not exist (stages are numbered 1.." +
              std::to_string(n_stages) + ")");
    burn.stage = static_cast<int>(st);
    burn.start_s = non_negative(b, "start_s", b.num("start_s"));
    burn.duration_s = positive(b, "duration_s", b.num("duration_s"));
    burn.throttle = b.num("throttle", 1.0);
    check(burn.throttle > 0 && burn.throttle <= 1, b, "throttle",
          "must be in (0, 1], found " + fmt_num(burn.throttle));
    // A thrust table gives no thrust after its last row: a burn outlasting it would coast.
    const auto& table = vehicle.stages[static_cast<std::size_t>(st - 1)].thrust_table;
    if (!table.empty())
      check(burn.duration_s <= table.back().time_s, b, "duration_s",
            "the burn lasts " + fmt_num(burn.duration_s) + " s but the thrust_table of stage " + std::to_string(st) +
                " ends " + fmt_num(table.back().time_s) +
                " s after ignition (no thrust after its last row): shorten the burn or extend the table");
    if (!burns.empty()) {
      const Burn& prev = burns.back();
      check(burn.start_s >= prev.start_s + prev.duration_s, b, "start_s",
            "burn starts at " + fmt_num(burn.start_s) + " s, before burn " + std::to_string(i) +
                " ends at " + fmt_num(prev.start_s + prev.duration_s) +
                " s (burns are listed in time order and never overlap)");
      check(burn.stage >= prev.stage, b, "stage",
            "stage " + std::to_string(burn.stage) + " fires after stage " +
                std::to_string(prev.stage) + " has been used (stages fire in order)");
    }
    burns.push_back(burn);
  }
  // Separation defaults to the end of the stage's last burn.
  for (int k = 0; k + 1 < n_stages; ++k) {
    double last_end = -1;
    for (const auto& b : burns)
      if (b.stage == k + 1) last_end = b.start_s + b.duration_s;
    Stage& st = vehicle.stages[static_cast<std::size_t>(k)];
    if (st.separation_s) {
      if (last_end >= 0 && *st.separation_s < last_end)
        throw ScenarioError(list.pos.file, list.pos.line,
                            "vehicle.stages." + std::to_string(k + 1) + ".separation_s",
                            "separation at " + fmt_num(*st.separation_s) +
                                " s is before the end of the stage's last burn at " +
                                fmt_num(last_end) + " s");
    } else if (last_end >= 0) {
      st.separation_s = last_end;
    }
  }
  return burns;
}

AngleProgram read_angle(const Node& n, const std::string& key) {
  AngleProgram a;
  if (n.is_scalar()) {
    a.deg.push_back(to_finite(n, key));
    return a;
  }
  const Section s(&n, key, n.pos);  // rejects lists etc. with "expected a mapping"
  s.allow({"t_s", "deg"});
  a.t_s = to_doubles(s.require("t_s"), s.key("t_s"));
  a.deg = to_doubles(s.require("deg"), s.key("deg"));
  check(!a.t_s.empty(), s, "t_s", "needs at least one node");
  check(a.t_s.size() == a.deg.size(), s, "deg",
        "has " + std::to_string(a.deg.size()) + " values but t_s has " +
            std::to_string(a.t_s.size()));
  for (std::size_t i = 1; i < a.t_s.size(); ++i)
    check(a.t_s[i] > a.t_s[i - 1], s, "t_s",
          "node times must be strictly increasing (" + fmt_num(a.t_s[i]) + " after " +
              fmt_num(a.t_s[i - 1]) + ")");
  return a;
}

// launch_azimuth: launch.azimuth_deg, the azimuth of every angles / linear_tangent phase that
// gives none (*used set when one does).
Guidance read_guidance(const Section& s, std::optional<double> launch_azimuth, bool* used) {
  s.allow({"phases"});
  Guidance g;
  const Node& list = s.require("phases");
  const auto items = to_list(list, s.key("phases"));
  if (items.empty()) fail(list.pos, s.key("phases"), "needs at least one phase");
  for (std::size_t i = 0; i < items.size(); ++i) {
    const Section p(&items[i], s.key("phases") + "." + std::to_string(i + 1), items[i].pos);
    p.allow({"name", "until_s", "steering", "elevation_deg", "azimuth_deg", "epsilon_deg",
             "psi_deg", "tan_a", "tan_b_per_s"});
    Phase ph;
    ph.name = p.str("name", "phase" + std::to_string(i + 1));
    const bool last = i + 1 == items.size();
    if (last) {
      ph.until_s = p.has("until_s") ? to_double(p.require("until_s"), p.key("until_s")) : unbounded;
    } else {
      ph.until_s = p.num("until_s");  // only the last phase may be unbounded
    }
    check(ph.until_s > 0, p, "until_s", "must be > 0, found " + fmt_num(ph.until_s));
    if (!g.phases.empty())
      check(ph.until_s > g.phases.back().until_s, p, "until_s",
            "phases must end in increasing time order (" + fmt_num(ph.until_s) +
                " s is not after " + fmt_num(g.phases.back().until_s) + " s)");
    ph.steering = to_enum(p.require("steering"), p.key("steering"), steering_names, "steering");
    const std::string sname(to_string(ph.steering));
    auto angle = [&](const char* k, bool wanted, bool required, double def) {
      AngleProgram a;
      if (!wanted) {
        p.forbid(k, "not used by steering '" + sname + "'");
        return a;
      }
      if (const Node* n = p.get(k)) return read_angle(*n, p.key(k));
      if (required) p.missing(k);
      a.deg.push_back(def);
      return a;
    };
    const bool ang = ph.steering == Steering::angles;
    const bool gim = ph.steering == Steering::gimbal;
    const bool lin = ph.steering == Steering::linear_tangent;
    ph.elevation_deg = angle("elevation_deg", ang, true, 0);
    if ((ang || lin) && launch_azimuth && !p.has("azimuth_deg")) {
      ph.azimuth_deg.deg.push_back(*launch_azimuth);
      *used = true;
    } else {
      ph.azimuth_deg = angle("azimuth_deg", ang || lin, true, 0);
    }
    if (lin) {
      ph.tan_a = p.num("tan_a");
      ph.tan_b_per_s = p.num("tan_b_per_s", 0.0);
    } else {
      p.forbid("tan_a", "not used by steering '" + sname + "'");
      p.forbid("tan_b_per_s", "not used by steering '" + sname + "'");
    }
    ph.epsilon_deg = angle("epsilon_deg", gim, false, 0);
    ph.psi_deg = angle("psi_deg", gim, false, 0);
    g.phases.push_back(std::move(ph));
  }
  return g;
}

// target.elements: any subset of the Kepler elements, each {value, tolerance}.
ElementsTarget read_elements_target(const Section& s) {
  s.allow({"semi_major_axis_m", "eccentricity", "inclination_deg", "raan_deg", "arg_periapsis_deg"});
  ElementsTarget t;
  auto one = [&](const char* k, std::optional<ElementTarget>& out, double lo, double hi, const char* what) {
    if (!s.has(k)) return;
    const Section e = s.sub(k);
    e.allow({"value", "tolerance"});
    ElementTarget x;
    x.value = e.num("value");
    check(x.value >= lo && x.value <= hi, e, "value", std::string("must be ") + what + ", found " + fmt_num(x.value));
    x.tolerance = positive(e, "tolerance", e.num("tolerance"));
    out = x;
  };
  constexpr double inf = std::numeric_limits<double>::infinity();
  one("semi_major_axis_m", t.semi_major_axis_m, 0, inf, ">= 0");  // > R checked with the body
  one("eccentricity", t.eccentricity, 0, 0.999999, "in [0, 1) (an ellipse)");
  one("inclination_deg", t.inclination_deg, 0, 180, "in [0, 180]");
  one("raan_deg", t.raan_deg, -360, 360, "in [-360, 360]");
  one("arg_periapsis_deg", t.arg_periapsis_deg, -360, 360, "in [-360, 360]");
  if (!t.semi_major_axis_m && !t.eccentricity && !t.inclination_deg && !t.raan_deg && !t.arg_periapsis_deg)
    fail(s.where(), s.path(), "needs at least one element (semi_major_axis_m, eccentricity, inclination_deg, raan_deg, "
                              "arg_periapsis_deg)");
  return t;
}

// The path limits, allowed beside either kind of target.
void read_path_limits(const Section& s, Target& t) {
  if (auto q = s.opt_num("max_dynamic_pressure_pa")) t.max_dynamic_pressure_pa = positive(s, "max_dynamic_pressure_pa", *q);
  if (auto a = s.opt_num("max_acceleration_mps2")) t.max_acceleration_mps2 = positive(s, "max_acceleration_mps2", *a);
  if (auto h = s.opt_num("min_altitude_m")) {
    check(std::isfinite(*h), s, "min_altitude_m", "must be finite, found " + fmt_num(*h));
    t.min_altitude_m = *h;
  }
}

Target read_target(const Section& s, const Body& body) {
  if (s.has("elements")) {
    s.allow({"elements", "max_dynamic_pressure_pa", "max_acceleration_mps2", "min_altitude_m"});
    Target t;
    read_path_limits(s, t);
    t.elements = read_elements_target(s.sub("elements"));
    if (const auto& a = t.elements->semi_major_axis_m) {
      const Section e = s.sub("elements").sub("semi_major_axis_m");
      check(a->value > body.radius_m, e, "value",
            "must be > body.radius_m " + fmt_num(body.radius_m) + ", found " + fmt_num(a->value));
    }
    return t;
  }
  s.allow({"elements", "periapsis_altitude_m", "apoapsis_altitude_m", "inclination_deg",
           "inclination_tolerance_deg", "max_launch_angle_from_vertical_deg",
           "max_dynamic_pressure_pa", "max_acceleration_mps2", "min_altitude_m"});
  Target t;
  t.periapsis_altitude_m = positive(s, "periapsis_altitude_m", s.num("periapsis_altitude_m"));
  t.apoapsis_altitude_m = positive(s, "apoapsis_altitude_m", s.num("apoapsis_altitude_m"));
  check(t.apoapsis_altitude_m >= t.periapsis_altitude_m, s, "apoapsis_altitude_m",
        "apoapsis_altitude_m " + fmt_num(t.apoapsis_altitude_m) +
            " is below periapsis_altitude_m " + fmt_num(t.periapsis_altitude_m));
  t.inclination_deg = in_range(s, "inclination_deg", s.num("inclination_deg"), 0, 180);
  t.inclination_tolerance_deg =
      positive(s, "inclination_tolerance_deg", s.num("inclination_tolerance_deg", 0.2));
  t.max_launch_angle_from_vertical_deg = s.num("max_launch_angle_from_vertical_deg", 90.0);
  check(t.max_launch_angle_from_vertical_deg > 0 && t.max_launch_angle_from_vertical_deg <= 90, s,
        "max_launch_angle_from_vertical_deg",
        "must be in (0, 90], found " + fmt_num(t.max_launch_angle_from_vertical_deg));
  read_path_limits(s, t);
  return t;
}

// The physical domain of an ascent parameter (ascent_parameters.hpp), checked on value, lower and
// upper (in that order, so a negative value with a still lower bound names the value). The model
// would otherwise fail later without a key (negative times or thrusts: "ascent config: burns/phases
// ..."; e < 0: target apoapsis below periapsis) or fly towards a meaningless target (e >= 1 is not
// an orbit, a <= R lies inside the body). `at(field)` locates "value"/"lower"/"upper".
template <class At>
void check_parameter_domain(const Parameter& p, const Body& body, At at) {
  const std::pair<const char*, double> fields[] = {{"value", p.value}, {"lower", p.lower}, {"upper", p.upper}};
  const ParameterDomain domain = info(p.id).domain;
  for (const auto& fx : fields) {
    if (in_domain(domain, fx.second, body.radius_m)) continue;
    const auto [pos, key] = at(fx.first);
    fail(pos, key, domain_rule(domain, "body.radius_m " + fmt_num(body.radius_m)) + ", found " + fmt_num(fx.second));
  }
}

// The value of a parameter the scenario does not give.
double default_value(ParameterDefault d, const Vehicle& v, const Body& body, const Target& target) {
  const double rp = body.radius_m + target.periapsis_altitude_m, ra = body.radius_m + target.apoapsis_altitude_m;
  switch (d) {
    case ParameterDefault::required:
    case ParameterDefault::zero: return 0;
    case ParameterDefault::stage1_thrust: return v.stages[0].thrust_n;
    case ParameterDefault::stage2_thrust: return v.stages[1].thrust_n;
    case ParameterDefault::target_semi_major_axis: return 0.5 * (rp + ra);
    case ParameterDefault::target_eccentricity: return (ra - rp) / (ra + rp);
    case ParameterDefault::target_inclination: return target.inclination_deg;
  }
  return 0;
}

std::vector<Parameter> read_parameters(const Section& s, const Vehicle& v, const Body& body,
                                       const std::optional<Target>& target) {
  std::vector<std::string> names;
  for (const auto& d : ascent_parameter_table) names.emplace_back(d.name);
  s.allow(names);
  if (v.stages.size() != 2)
    fail(s.where(), s.path(),
         "the ascent parameters are the two-stage parametrisation of docs/formulation.md §1; vehicle.stages has " +
             std::to_string(v.stages.size()) +
             ": for any other vehicle use program mode (burns, guidance and a design section, docs/formulation.md §7)");
  if (!target) fail(s.where(), "target", "missing required section (needed by ascent_parameters)");
  if (target->elements)
    fail(s.where(), "target.elements",
         "parameter mode targets periapsis/apoapsis altitude and inclination; target.elements needs explicit mode "
         "(burns, guidance and a design section)");
  std::vector<Parameter> out;
  for (const auto& d : ascent_parameter_table) {
    Parameter p;
    p.id = d.id;
    const std::string name(d.name);
    const Node* n = s.get(name);
    const std::string key = s.key(name);
    if (!n) {
      if (d.fallback == ParameterDefault::required) s.missing(name);
      p.value = p.lower = p.upper = default_value(d.fallback, v, body, *target);
      p.active = false;
    } else if (n->is_scalar()) {  // shorthand: a fixed value
      p.value = p.lower = p.upper = to_finite(*n, key);
      check_parameter_domain(p, body, [&](const char*) { return std::pair<SourcePos, std::string>(n->pos, key); });
    } else {
      const Section q(n, key, n->pos);
      q.allow({"value", "lower", "upper", "active", "unit", "scale"});
      p.value = q.num("value");
      p.lower = q.num("lower", p.value);
      p.upper = q.num("upper", p.value);
      check_parameter_domain(p, body, [&](const char* field) {
        return std::pair<SourcePos, std::string>(q.pos_of(field), q.key(field));
      });
      p.active = q.has("active") ? to_bool(q.require("active"), q.key("active")) : false;
      if (q.has("unit")) {
        const std::string u = q.str("unit");
        check(u == d.unit, q, "unit",
              "the unit of " + name + " is '" + std::string(d.unit) + "', found '" + u + "'");
      }
      check(p.lower <= p.upper, q, "upper",
            "lower bound " + fmt_num(p.lower) + " is greater than upper bound " + fmt_num(p.upper));
      check(p.value >= p.lower && p.value <= p.upper, q, "value",
            "value " + fmt_num(p.value) + " is outside the bounds [" + fmt_num(p.lower) + ", " +
                fmt_num(p.upper) + "]");
      if (p.active)
        check(p.lower < p.upper, q, "upper", "an active parameter needs lower < upper");
      const double width = p.upper - p.lower;
      p.scale = q.num("scale", width > 0 ? width : std::max(std::abs(p.value), 1.0));
      check(p.scale > 0, q, "scale", "must be > 0, found " + fmt_num(p.scale));
      out.push_back(p);
      continue;
    }
    p.scale = std::max(std::abs(p.value), 1.0);
    out.push_back(p);
  }
  // t_1 / t_2 are the burn times of stages 1 / 2: none may outlast its stage's thrust table,
  // which gives no thrust after its last row.
  const AscentParameter burn_times[] = {AscentParameter::t_1, AscentParameter::t_2};
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& table = v.stages[k].thrust_table;
    const Parameter& t = out[index(burn_times[k])];
    const std::string name(t.name());
    if (table.empty()) continue;
    const double longest = t.active ? t.upper : t.value;
    if (longest > table.back().time_s) {
      const Node* n = s.get(name);
      const Node* field = n && !n->is_scalar() ? Section(n, s.key(name), n->pos).get(t.active ? "upper" : "value") : nullptr;
      fail(field ? field->pos : n->pos, s.key(name) + (field ? (t.active ? ".upper" : ".value") : ""),
           "a stage-" + std::to_string(k + 1) + " burn of " + fmt_num(longest) + " s outlasts its thrust_table, which ends " +
               fmt_num(table.back().time_s) + " s after ignition (no thrust after its last row)");
    }
  }
  // eps_T1 tilts the first control phase from the vertical: the launch constraint bounds an
  // active eps_T1 above by target.max_launch_angle_from_vertical_deg (docs/formulation.md §2).
  const Parameter& tilt = out[index(AscentParameter::eps_T1)];
  const double max_tilt = target->max_launch_angle_from_vertical_deg;
  if (tilt.active && tilt.lower > max_tilt) {
    const Node* n = s.get("eps_T1");
    const Section q(n, s.key("eps_T1"), n->pos);
    const char* field = q.has("lower") ? "lower" : "value";
    fail(q.pos_of(field), q.key(field),
         "lower bound " + fmt_num(tilt.lower) + " exceeds target.max_launch_angle_from_vertical_deg " +
             fmt_num(max_tilt) + " (eps_T1 is the launch angle from the vertical)");
  }
  return out;
}

constexpr EnumName<Objective> objective_names[] = {{"max_final_mass", Objective::max_final_mass},
                                                   {"min_propellant", Objective::min_propellant},
                                                   {"min_glom", Objective::min_glom},
                                                   {"max_payload", Objective::max_payload}};

// design: {objective, variables: [{name, bind, value, lower, upper, scale}]} over the explicit
// scenario sc (burns and guidance already read). Each binding is resolved here, once; the
// variable's value (default: the bound quantity's) is written into sc, so that `propagate`
// flies the start of the search.
Design read_design(const Section& s, const Section& vehicle, Scenario& sc) {
  s.allow({"objective", "variables"});
  Design d;
  if (const Node* n = s.get("objective")) d.objective = to_enum(*n, s.key("objective"), objective_names, "objective");
  if (!sc.target || !sc.target->elements)
    fail(s.where(), "target.elements", "missing required section (program mode constrains the final orbit by its elements)");
  const Node& list = s.require("variables");
  const auto items = to_list(list, s.key("variables"));
  if (items.empty()) fail(list.pos, s.key("variables"), "needs at least one variable");
  for (std::size_t i = 0; i < items.size(); ++i) {
    const Section v(&items[i], s.key("variables") + "." + std::to_string(i + 1), items[i].pos);
    v.allow({"name", "bind", "value", "lower", "upper", "scale"});
    DesignVariable x;
    x.name = v.str("name");
    check(!x.name.empty(), v, "name", "must not be empty");
    for (const auto& other : d.variables)
      check(other.name != x.name, v, "name", "'" + x.name + "' names two design variables");
    const std::string key = v.str("bind");
    std::string why;
    const std::optional<Binding> b = resolve_binding(key, sc, why);
    check(b.has_value(), v, "bind", why);
    x.target = *b;
    for (const auto& other : d.variables)
      check(!(other.target == x.target), v, "bind", "'" + key + "' is already bound by design variable '" + other.name + "'");
    x.value = v.num("value", bound_value(sc, x.target));
    x.lower = v.num("lower");
    x.upper = v.num("upper");
    const Domain dom = binding_domain(x.target);
    for (const char* f : {"value", "lower", "upper"}) {
      const double y = std::string(f) == "value" ? x.value : std::string(f) == "lower" ? x.lower : x.upper;
      check(dom.strict ? y > dom.lower : y >= dom.lower, v, v.has(f) ? f : "bind",
            std::string("must be ") + (dom.strict ? "> " : ">= ") + fmt_num(dom.lower) + " (" + dom.what + "), found " +
                fmt_num(y));
    }
    check(x.lower < x.upper, v, "upper",
          "lower bound " + fmt_num(x.lower) + " must be less than upper bound " + fmt_num(x.upper));
    check(x.value >= x.lower && x.value <= x.upper, v, v.has("value") ? "value" : "bind",
          "value " + fmt_num(x.value) + " is outside the bounds [" + fmt_num(x.lower) + ", " + fmt_num(x.upper) + "]");
    x.scale = positive(v, "scale", v.num("scale", x.upper - x.lower));
    bound_value(sc, x.target) = x.value;
    const std::string order = order_problem(sc, x.target);
    check(order.empty(), v, v.has("value") ? "value" : "bind", order);
    d.variables.push_back(std::move(x));
  }
  // A stage whose separation follows its burns (no separation_s given) keeps following them.
  const auto stages = to_list(vehicle.require("stages"), vehicle.key("stages"));
  for (std::size_t k = 0; k + 1 < stages.size(); ++k)
    if (!(stages[k].is_map() && stages[k].find("separation_s"))) d.separation_follows_burns.push_back(k);
  std::vector<double> values;
  for (const auto& x : d.variables) values.push_back(x.value);
  apply_design(sc, d, values.data());
  return d;
}

std::array<double, 3> read_vec3(const Section& s, std::string_view k) {
  const Node& n = s.require(k);
  const auto v = to_doubles(n, s.key(k));
  if (v.size() != 3)
    fail(n.pos, s.key(k), "expected 3 numbers [x, y, z], found " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

// propagation.lowthrust (kind lowthrust, docs/model.md §10.3).
LowThrust read_lowthrust(const Section& s) {
  s.allow({"state", "gravity", "initial_orbit", "initial_state", "spacecraft", "thrust"});
  LowThrust lt;
  if (const Node* n = s.get("state")) lt.state = to_enum(*n, s.key("state"), state_names, "state representation");
  if (const Node* n = s.get("gravity")) lt.gravity = to_bool(*n, s.key("gravity"));
  if (!lt.gravity)
    check(lt.state == StateRepresentation::cartesian, s, "gravity",
          "gravity false needs state cartesian (USM7 is defined through the central body: C = mu/h)");
  const bool orbit = s.has("initial_orbit"), state = s.has("initial_state");
  if (orbit && state)
    fail(s.entry("initial_state")->key_pos, s.key("initial_state"),
         "give either initial_orbit or initial_state, not both");
  if (!orbit && !state) fail(s.where(), s.key("initial_orbit"), "missing required section (or give initial_state)");
  lt.from_orbit = orbit;
  if (orbit) {
    check(lt.gravity, s, "initial_orbit", "Kepler elements need gravity (use initial_state with gravity false)");
    const Section o = s.sub("initial_orbit");
    o.allow({"semi_major_axis_m", "eccentricity", "inclination_deg", "raan_deg", "arg_periapsis_deg",
             "true_anomaly_deg"});
    lt.semi_major_axis_m = positive(o, "semi_major_axis_m", o.num("semi_major_axis_m"));
    lt.eccentricity = o.num("eccentricity");
    check(lt.eccentricity >= 0 && lt.eccentricity < 1, o, "eccentricity",
          "must be in [0, 1) (elliptic orbits), found " + fmt_num(lt.eccentricity));
    lt.inclination_deg = in_range(o, "inclination_deg", o.num("inclination_deg"), 0, 180);
    lt.raan_deg = o.num("raan_deg", 0.0);
    lt.arg_periapsis_deg = o.num("arg_periapsis_deg", 0.0);
    lt.true_anomaly_deg = o.num("true_anomaly_deg", 0.0);
  } else {
    const Section c = s.sub("initial_state");
    c.allow({"position_m", "velocity_mps"});
    lt.position_m = read_vec3(c, "position_m");
    lt.velocity_mps = read_vec3(c, "velocity_mps");
    const double r2 = lt.position_m[0] * lt.position_m[0] + lt.position_m[1] * lt.position_m[1] +
                      lt.position_m[2] * lt.position_m[2];
    if (lt.gravity) check(r2 > 0, c, "position_m", "must not be the centre of the body (gravity is on)");
    // |r|³ (the gravity's divisor) must exist in double, and no trajectory moves at light speed
    check(std::isfinite(r2 * std::sqrt(r2)), c, "position_m", "is too far out: |r|^3 overflows a double");
    const double v2 = lt.velocity_mps[0] * lt.velocity_mps[0] + lt.velocity_mps[1] * lt.velocity_mps[1] +
                      lt.velocity_mps[2] * lt.velocity_mps[2];
    check(v2 < constants::speed_of_light * constants::speed_of_light, c, "velocity_mps", "must be below the speed of light");
  }
  const Section sc = s.require_sub("spacecraft");
  sc.allow({"initial_mass_kg", "isp_s", "constant_mass"});
  lt.initial_mass_kg = positive(sc, "initial_mass_kg", sc.num("initial_mass_kg"));
  lt.isp_s = positive(sc, "isp_s", sc.num("isp_s"));
  if (const Node* n = sc.get("constant_mass")) lt.constant_mass = to_bool(*n, sc.key("constant_mass"));
  const Section th = s.sub("thrust");
  th.allow({"law", "tangential_n", "normal_n", "binormal_n", "table"});
  if (const Node* n = th.get("law")) lt.thrust_law = to_enum(*n, th.key("law"), thrust_law_names, "thrust law");
  const std::string law(to_string(lt.thrust_law));
  if (lt.thrust_law != ThrustLaw::constant)
    for (const char* k : {"tangential_n", "normal_n", "binormal_n"})
      th.forbid(k, "only for thrust law constant (law is '" + law + "')");
  if (lt.thrust_law != ThrustLaw::table) th.forbid("table", "only for thrust law table (law is '" + law + "')");
  if (lt.thrust_law == ThrustLaw::constant) {
    if (!th.has("tangential_n") && !th.has("normal_n") && !th.has("binormal_n"))
      fail(th.where(), th.key("tangential_n"), "thrust law constant needs tangential_n, normal_n and/or binormal_n");
    lt.tangential_n = th.num("tangential_n", 0.0);
    lt.normal_n = th.num("normal_n", 0.0);
    lt.binormal_n = th.num("binormal_n", 0.0);
  }
  if (lt.thrust_law == ThrustLaw::table) {
    const std::string k = th.key("table");
    if (!th.has("table")) th.missing("table");
    const auto rows = read_table(th.require("table"), k, 4, 4);
    if (rows.size() < 2) fail(th.pos_of("table"), k, "needs at least 2 rows [time_s, tangential_n, normal_n, binormal_n]");
    strictly_increasing(rows, 0, k, "time_s");
    for (const auto& r : rows) lt.thrust_table.push_back({r.v[0], r.v[1], r.v[2], r.v[3]});
  }
  return lt;
}

Integrator read_integrator(const Section& s) {
  Integrator x;
  read_options<IntegratorOptions>(s, x, integrators::integrator_options);
  return x;
}

// n_active: the number of optimised parameters (parameter or program mode), else nullopt.
Optimiser read_optimiser(const Section& s, std::optional<std::size_t> n_active) {
  // `gradient` is the older spelling of `gradients`.
  check(!(s.get("gradients") && s.get("gradient")), s, "gradient", "give either gradients or gradient, not both");
  Optimiser o;
  if (const Node* n = s.get("gradient"))
    o.gradient = static_cast<Gradient>(to_choice(*n, s.key("gradient"), gradient_names, "gradients"));
  read_options<Optimiser>(s, o, optimiser_options, {"gradient"});
  if (o.perturb.size() > 1 && n_active)
    check(o.perturb.size() == *n_active, s, "perturb",
          "has " + std::to_string(o.perturb.size()) + " values but there are " + std::to_string(*n_active) +
              " active parameters");
  return o;
}

Output read_output(const Section& s) {
  Output o;
  read_options<Output>(s, o, output_options);
  return o;
}

// Upper bound of the rows a propagation may record (trajectory.csv grid, steps.csv): beyond it
// the tables would not fit in memory (std::bad_alloc mid-run) nor sensibly on disk.
constexpr double max_output_rows = 10'000'000;

std::string fmt_rows(double n) {
  if (!std::isfinite(n)) return "more than 1e308";
  char buf[48];
  if (n < 1e15) std::snprintf(buf, sizeof buf, "%.0f", n);
  else std::snprintf(buf, sizeof buf, "%.3g", n);
  return buf;
}

// The output grid t0 + k·sample_step_s over the longest the propagation can run: the end time
// (stop_at time; kind kepler: periods × period), or max_time_s for stop_at apoapsis/insertion.
// The error names sample_step_s when the duration alone would be fine at the default 1 s
// sampling, else the key that sets the duration (SCHEMA.md "output").
void check_output_rows(const Section& root, const Scenario& sc) {
  const Section p = root.sub("propagation");
  const Section o = root.sub("output");
  const double duration = sc.kind == Kind::ascent && sc.propagation.stop_at != StopAt::time
                              ? sc.propagation.max_time_s
                              : sc.propagation.end_time_s;
  const double h = sc.output.sample_step_s;
  const double rows = std::floor(duration / h) + 1;
  if (rows <= max_output_rows) {
    if (sc.output.steps && static_cast<double>(sc.integrator.max_steps) > max_output_rows) {
      const Section ig = root.sub("integrator");
      check(false, ig, "max_steps",
            "must be <= " + fmt_rows(max_output_rows) + " with output.steps true (steps.csv has one row per step), found " +
                std::to_string(sc.integrator.max_steps));
    }
    return;
  }
  Section end = p;
  std::string end_key = "max_time_s";
  if (sc.kind == Kind::kepler) {
    end = p.sub("kepler");
    end_key = "periods";
  } else if (sc.propagation.stop_at == StopAt::time) {
    end_key = "end_time_s";
  }
  const bool step_given = o.has("sample_step_s");
  const bool blame_step = step_given && (duration <= max_output_rows || !end.has(end_key));
  const Section& s = blame_step ? o : end;
  const std::string k = blame_step ? "sample_step_s" : end_key;
  fail(s.pos_of(k), s.key(k),
       "trajectory.csv would have " + fmt_rows(rows) + " rows (" + fmt_num(duration) + " s of propagation" +
           (sc.kind == Kind::kepler ? " = periods x orbital period" : "") + ", sampled every " + fmt_num(h) +
           " s), more than the limit of " + fmt_rows(max_output_rows) +
           " rows; use a larger output.sample_step_s or a shorter propagation");
}

const std::vector<std::string> all_sections{
    "name",   "kind",     "body",   "atmosphere",        "aerodynamics", "launch",
    "vehicle", "burns",   "guidance", "ascent_parameters", "target",      "propagation", "design",
    "integrator", "optimiser", "output"};

}  // namespace

Scenario scenario_from_tree(const Node& root) {
  const Section r(&root, "", root.pos);
  r.allow(all_sections);
  Scenario sc;
  sc.name = r.str("name");
  for (char c : sc.name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      fail(r.pos_of("name"), "name",
           "'" + sc.name + "' may contain only letters, digits, '_', '-' and '.' (it names the output folder)");
  // "." and ".." pass the character check but are not a folder of their own: results/.. is the
  // current directory (one plain path component).
  if (sc.name == "." || sc.name == "..")
    fail(r.pos_of("name"), "name",
         "'" + sc.name + "' is not a plain folder name (it names the output folder results/<name>/)");
  if (const Node* k = r.get("kind")) sc.kind = to_enum(*k, "kind", kind_names, "kind");
  const std::string kind(to_string(sc.kind));

  if (sc.kind != Kind::ascent)
    for (const char* k : {"atmosphere", "aerodynamics", "launch", "vehicle", "burns", "guidance",
                          "ascent_parameters", "target", "design"})
      r.forbid(k, "section not used by kind '" + kind + "'");

  if (sc.kind == Kind::falling_body) {
    if (r.has("body")) sc.body = read_body(r.sub("body"));
  } else {
    sc.body = read_body(r.require_sub("body"));
  }

  std::optional<std::size_t> n_active;
  if (sc.kind == Kind::ascent) {
    sc.atmosphere = read_atmosphere(r.require_sub("atmosphere"));
    if (sc.atmosphere.model != AtmosphereModel::none || r.has("aerodynamics"))
      sc.aerodynamics = read_aerodynamics(r.require_sub("aerodynamics"), sc.atmosphere);
    const Section launch = r.require_sub("launch");
    sc.launch = read_launch(launch);
    // design.objective is read with the design; whether it fixes the lift-off mass decides how
    // the vehicle is read.
    const Section design = r.sub("design");
    const bool payload_from_glom = !r.has("ascent_parameters") && design.has("objective") &&
                                   to_enum(design.require("objective"), design.key("objective"), objective_names, "objective") ==
                                       Objective::max_payload;
    sc.vehicle = read_vehicle(r.require_sub("vehicle"), r.has("ascent_parameters"), payload_from_glom);
    if (r.has("target")) sc.target = read_target(r.sub("target"), sc.body);
    if (r.has("ascent_parameters")) {
      for (const char* k : {"burns", "guidance", "design"})
        r.forbid(k, "not allowed together with ascent_parameters (the parameters define the "
                    "burns and guidance phases, docs/formulation.md)");
      launch.forbid("azimuth_deg", "used by the guidance phases of explicit mode (parameter mode steers by psi_T1, psi_T2)");
      sc.ascent_parameters =
          read_parameters(r.sub("ascent_parameters"), sc.vehicle, sc.body, sc.target);
      n_active = static_cast<std::size_t>(std::count_if(sc.ascent_parameters.begin(), sc.ascent_parameters.end(),
                                                        [](const Parameter& p) { return p.active; }));
    } else {
      if (!r.has("burns")) fail(r.where(), "burns", "missing required section (or give ascent_parameters)");
      sc.burns = read_burns(r.require("burns"), "burns", sc.vehicle);
      check_element_groups_ignite(r.sub("vehicle"), sc.vehicle, sc.burns);
      check_back_pressure(r.sub("vehicle"), sc);
      std::optional<double> azimuth = launch.opt_num("azimuth_deg");
      if (azimuth) in_range(launch, "azimuth_deg", *azimuth, -360, 360);
      bool azimuth_used = false;
      sc.guidance = read_guidance(r.require_sub("guidance"), azimuth, &azimuth_used);
      check(!azimuth || azimuth_used, launch, "azimuth_deg",
            "no guidance phase uses it (only angles and linear_tangent phases without their own azimuth_deg do)");
      check_explicit_liftoff_mass(r.sub("vehicle"), sc.vehicle);
      if (r.has("design")) {
        sc.design = read_design(r.sub("design"), r.sub("vehicle"), sc);
        n_active = sc.design->variables.size();
      }
      check_liftoff_budget(r.sub("vehicle"), sc);
    }
  }

  // propagation
  {
    const Section p = r.sub("propagation");
    p.allow({"end_time_s", "stop_at", "max_time_s", "falling_body", "kepler", "lowthrust"});
    Propagation& pr = sc.propagation;
    pr.stop_at = sc.parameter_mode() ? StopAt::insertion : StopAt::time;
    if (const Node* n = p.get("stop_at")) pr.stop_at = to_enum(*n, p.key("stop_at"), stop_names, "stop condition");
    if (pr.stop_at == StopAt::cutoff)
      check(sc.kind == Kind::ascent && !sc.parameter_mode(), p, "stop_at",
            "cutoff (the end of the last burn) needs an explicit-mode ascent (burns)");
    if (sc.kind != Kind::ascent)
      check(pr.stop_at == StopAt::time, p, "stop_at", "kind '" + kind + "' stops at a time only");
    pr.max_time_s = positive(p, "max_time_s", p.num("max_time_s", pr.max_time_s));
    if (sc.kind != Kind::falling_body) p.forbid("falling_body", "only for kind falling_body");
    if (sc.kind != Kind::kepler) p.forbid("kepler", "only for kind kepler");
    if (sc.kind != Kind::lowthrust) p.forbid("lowthrust", "only for kind lowthrust");
    if (sc.kind == Kind::kepler) {
      p.forbid("end_time_s", "kind kepler ends after propagation.kepler.periods orbits");
      const Section k = p.require_sub("kepler");
      k.allow({"periapsis_altitude_m", "apoapsis_altitude_m", "inclination_deg", "raan_deg",
               "arg_periapsis_deg", "true_anomaly_deg", "periods"});
      KeplerOrbit& o = pr.kepler;
      o.periapsis_altitude_m = k.num("periapsis_altitude_m");
      check(o.periapsis_altitude_m > -sc.body.radius_m, k, "periapsis_altitude_m",
            "periapsis is inside the body centre");
      o.apoapsis_altitude_m = k.num("apoapsis_altitude_m");
      check(o.apoapsis_altitude_m >= o.periapsis_altitude_m, k, "apoapsis_altitude_m",
            "apoapsis_altitude_m " + fmt_num(o.apoapsis_altitude_m) + " is below periapsis_altitude_m " +
                fmt_num(o.periapsis_altitude_m));
      o.inclination_deg = in_range(k, "inclination_deg", k.num("inclination_deg"), 0, 180);
      o.raan_deg = k.num("raan_deg", 0.0);
      o.arg_periapsis_deg = k.num("arg_periapsis_deg", 0.0);
      o.true_anomaly_deg = k.num("true_anomaly_deg", 0.0);
      o.periods = positive(k, "periods", k.num("periods", 1.0));
      const double a = sc.body.radius_m + 0.5 * (o.periapsis_altitude_m + o.apoapsis_altitude_m);
      pr.end_time_s = o.periods * 2.0 * 3.14159265358979323846 * std::sqrt(a * a * a / sc.body.mu_m3ps2);
    } else if (pr.stop_at == StopAt::time) {
      pr.end_time_s = positive(p, "end_time_s", p.num("end_time_s"));
    } else if (pr.stop_at == StopAt::cutoff) {
      p.forbid("end_time_s", "not used with stop_at 'cutoff' (the end of the last burn)");
      pr.end_time_s = sc.burns.back().start_s + sc.burns.back().duration_s;  // nominal; follows the burns
    } else {
      p.forbid("end_time_s", "not used with stop_at '" + std::string(to_string(pr.stop_at)) +
                                 "' (use max_time_s for the time limit)");
    }
    if (sc.design)
      check(pr.stop_at == StopAt::time || pr.stop_at == StopAt::cutoff, p, "stop_at",
            "program mode (design) evaluates the final state at the end: stop_at time or cutoff, found '" +
                std::string(to_string(pr.stop_at)) + "'");
    if (sc.kind == Kind::lowthrust) pr.lowthrust = read_lowthrust(p.require_sub("lowthrust"));
    if (sc.kind == Kind::falling_body) {
      const Section f = p.require_sub("falling_body");
      f.allow({"g_mps2", "initial_height_m", "initial_velocity_mps"});
      pr.falling_body.g_mps2 = positive(f, "g_mps2", f.num("g_mps2"));
      pr.falling_body.initial_height_m = f.num("initial_height_m", 0.0);
      pr.falling_body.initial_velocity_mps = f.num("initial_velocity_mps", 0.0);
    }
  }
  sc.integrator = read_integrator(r.sub("integrator"));
  sc.optimiser = read_optimiser(r.sub("optimiser"), n_active);
  check(sc.optimiser.refine == Refine::none || sc.program_mode(), r.sub("optimiser"), "refine",
        "collocation refines a program-mode ascent only (a scenario with a design section)");
  sc.output = read_output(r.sub("output"));
  check_output_rows(r, sc);
  return sc;
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& set_overrides) {
  try {
    Node root = load_tree(path);
    std::string dir = fs::path(path).parent_path().string();
    if (dir.empty()) dir = ".";
    for (const auto& s : set_overrides) apply_set(root, s, dir);
    return scenario_from_tree(root);
  } catch (const ScenarioError&) {
    throw;
  } catch (const std::exception& e) {
    // Safety net: a scenario never crashes the program; report instead of aborting.
    throw ScenarioError(path == "-" ? stdin_name : path, 0, "", std::string("cannot load scenario: ") + e.what());
  }
}

}  // namespace trajopt::scenario
