#pragma once
// Declarative options (docs/architecture.md): an options struct owns its defaults in-class and
// lists one Option row per key — name, member, allowed range, unit, meaning. The rows drive the
// scenario loader, `check`'s output, the generated tables of SCHEMA.md and the range part of
// the struct's IsValid, so a key is described once.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

namespace trajopt::core {

inline constexpr double no_bound = std::numeric_limits<double>::infinity();

// Allowed values [lo, hi] (either end open or infinite).
struct Range {
  double lo = -no_bound, hi = no_bound;
  bool lo_open = false, hi_open = false;
  constexpr bool contains(double v) const { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); }
  constexpr bool unbounded() const { return lo == -no_bound && hi == no_bound; }
};
constexpr Range positive() { return {0, no_bound, true, false}; }
constexpr Range at_least(double lo) { return {lo, no_bound, false, false}; }
constexpr Range between(double lo, double hi, bool lo_open = false, bool hi_open = false) { return {lo, hi, lo_open, hi_open}; }

// An enumeration member: its names (index = enumerator value, enumerators 0, 1, 2, ...).
template <class O>
struct Choice {
  std::span<const std::string_view> names;
  int (*get)(const O&);
  void (*set)(O&, int);
};
template <class O, auto M>
Choice<O> choice(std::span<const std::string_view> names) {
  using E = std::remove_cvref_t<decltype(std::declval<O&>().*M)>;
  return {names, [](const O& o) { return static_cast<int>(o.*M); }, [](O& o, int v) { o.*M = static_cast<E>(v); }};
}

template <class O>
using Member = std::variant<double O::*, int O::*, std::int64_t O::*, std::uint64_t O::*, bool O::*,
                            std::vector<double> O::*, Choice<O>>;

enum OptionFlag : unsigned {
  zero_is_auto = 1,    // integer: 0 means `auto` (written and read as the word)
  scalar_or_list = 2,  // list: one value is written (and may be given) as a plain number
  increasing = 4,      // list: strictly increasing
  omit_empty = 8,      // list: not written when empty
  omit_default_group = 16,  // the rows so marked are written only when one differs from its default
};

template <class O>
struct Option {
  std::string_view key;  // the scenario key, also the name IsValid reports
  Member<O> member;
  Range range = {};
  std::string_view unit = "";  // SI symbol; empty: dimensionless or not a quantity
  std::string_view doc = "";   // the meaning column of SCHEMA.md (Markdown)
  unsigned flags = 0;
  // The value's noun in messages: "<subject> must be ..." (ranges), "unknown <subject> 'x'" (choices).
  std::string_view subject = "";
  std::string_view note = "";     // appended to the range in messages, e.g. "(a fraction of ...)"
};

// What IsValid found wrong: the key, the message, and for a rule between two keys the other
// one (the loader names whichever of the two the file gives, `key` first).
struct OptionError {
  std::string_view key;
  std::string message;
  std::string_view other_key = "";
};

// Ceres' IsValid contract: false and "key: message" in *error.
inline bool report(const std::optional<OptionError>& e, std::string* error) {
  if (e && error) *error = std::string(e->key) + ": " + e->message;
  return !e;
}

// %.10g: numbers in messages.
inline std::string message_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// Shortest decimal that parses back to the identical double (.inf for infinity): numbers written
// into a resolved scenario.
inline std::string shortest_number(double v) {
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  (void)ec;
  return std::string(buf, p);
}

namespace detail {
template <class T>
constexpr bool is_integer = std::is_same_v<T, int> || std::is_same_v<T, std::int64_t> || std::is_same_v<T, std::uint64_t>;

inline std::string bound(double v, bool integer) {
  return integer ? std::to_string(static_cast<long long>(v)) : message_number(v);
}
}  // namespace detail

// The allowed range as a rule: "> 0", "in (0, 1)", ">= 1", "in 1..1024" (integers); "" if any.
inline std::string range_text(const Range& r, bool integer, std::string_view ge = ">=", std::string_view le = "<=") {
  using detail::bound;
  if (r.unbounded()) return "";
  if (r.hi == no_bound) return std::string(r.lo_open ? ">" : ge) + " " + bound(r.lo, integer);
  if (r.lo == -no_bound) return std::string(r.hi_open ? "<" : le) + " " + bound(r.hi, integer);
  if (integer) return "in " + bound(r.lo, true) + ".." + bound(r.hi, true);
  return std::string("in ") + (r.lo_open ? "(" : "[") + bound(r.lo, false) + ", " + bound(r.hi, false) + (r.hi_open ? ")" : "]");
}

// The message for a value outside the row's range.
template <class O>
std::string out_of_range(const Option<O>& row, bool integer, const std::string& found) {
  std::string m = row.subject.empty() ? "" : std::string(row.subject) + " ";
  m += "must be " + range_text(row.range, integer) + ((row.flags & zero_is_auto) ? " or 'auto'" : "");
  if (!row.note.empty()) m += " " + std::string(row.note);
  return m + ", found " + found;
}

// The first row whose value is outside its range (lists: each element; `increasing` lists).
template <class O>
std::optional<OptionError> check_ranges(const O& o, std::span<const Option<O>> rows) {
  for (const Option<O>& row : rows) {
    std::optional<std::string> bad;
    std::visit(
        [&](const auto& m) {
          using M = std::remove_cvref_t<decltype(m)>;
          if constexpr (std::is_same_v<M, Choice<O>>) {
            const int v = m.get(o);
            if (v < 0 || static_cast<std::size_t>(v) >= m.names.size()) bad = "unknown value " + std::to_string(v);
          } else {
            const auto& v = o.*m;
            using T = std::remove_cvref_t<decltype(v)>;
            if constexpr (std::is_same_v<T, std::vector<double>>) {
              for (std::size_t i = 0; i < v.size() && !bad; ++i) {
                if (!row.range.contains(v[i])) bad = out_of_range(row, false, message_number(v[i]));
                else if ((row.flags & increasing) && i > 0 && !(v[i] > v[i - 1]))
                  bad = "must be strictly increasing (" + message_number(v[i]) + " after " + message_number(v[i - 1]) + ")";
              }
            } else if constexpr (detail::is_integer<T>) {
              if (!((row.flags & zero_is_auto) && v == 0) && !row.range.contains(static_cast<double>(v)))
                bad = out_of_range(row, true, std::to_string(v));
            } else if constexpr (std::is_same_v<T, double>) {
              if (!row.range.contains(v)) bad = out_of_range(row, false, message_number(v));
            }
          }
        },
        row.member);
    if (bad) return OptionError{row.key, std::move(*bad)};
  }
  return std::nullopt;
}

// The value as written into a resolved scenario (`check`).
template <class O>
std::string format_value(const O& o, const Option<O>& row) {
  return std::visit(
      [&](const auto& m) -> std::string {
        using M = std::remove_cvref_t<decltype(m)>;
        if constexpr (std::is_same_v<M, Choice<O>>) {
          return std::string(m.names[static_cast<std::size_t>(m.get(o))]);
        } else {
          const auto& v = o.*m;
          using T = std::remove_cvref_t<decltype(v)>;
          if constexpr (std::is_same_v<T, std::vector<double>>) {
            if ((row.flags & scalar_or_list) && v.size() == 1) return shortest_number(v[0]);
            std::string s = "[";
            for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + shortest_number(v[i]);
            return s + "]";
          } else if constexpr (std::is_same_v<T, bool>) {
            return v ? "true" : "false";
          } else if constexpr (std::is_same_v<T, double>) {
            return shortest_number(v);
          } else {
            return (row.flags & zero_is_auto) && v == 0 ? std::string("auto") : std::to_string(v);
          }
        }
      },
      row.member);
}

// Whether the resolved scenario leaves the key out (an empty `omit_empty` list).
template <class O>
bool omitted(const O& o, const Option<O>& row) {
  if (!(row.flags & omit_empty)) return false;
  const auto* m = std::get_if<std::vector<double> O::*>(&row.member);
  return m && (o.**m).empty();
}

// The type column of SCHEMA.md: "number > 0", "integer 1..1024", "`a` \| `b`", ...
template <class O>
std::string type_text(const Option<O>& row) {
  return std::visit(
      [&](const auto& m) -> std::string {
        using M = std::remove_cvref_t<decltype(m)>;
        if constexpr (std::is_same_v<M, Choice<O>>) {
          std::string s;
          for (std::string_view n : m.names) s += (s.empty() ? "`" : " \\| `") + std::string(n) + "`";
          return s;
        } else {
          using T = std::remove_cvref_t<decltype(std::declval<const O&>().*m)>;
          const bool integer = detail::is_integer<T>;
          std::string r = range_text(row.range, integer, "≥", "≤");
          if constexpr (std::is_same_v<T, bool>) {
            return "boolean";
          } else if constexpr (std::is_same_v<T, std::vector<double>>) {
            std::string s = (row.flags & scalar_or_list) ? "number or list" : "list of numbers";
            if (!r.empty()) s += (row.flags & scalar_or_list) ? ", each " + r : " " + r;
            if (row.flags & increasing) s += ", strictly increasing";
            return s;
          } else {
            std::string s = integer ? "integer" : "number";
            if (!r.empty()) s += (integer && r.starts_with("in ") ? " " + r.substr(3) : " " + r);
            if (row.flags & zero_is_auto) s += " or `auto`";
            return s;
          }
        }
      },
      row.member);
}

// The rows as a Markdown table (key, type, unit, default of `defaults`, meaning).
template <class O>
std::string schema_table(const O& defaults, std::span<const Option<O>> rows) {
  std::string t = "| key | type | unit | default | meaning |\n|---|---|---|---|---|\n";
  for (const Option<O>& row : rows) {
    std::string def = omitted(defaults, row) ? "none" : format_value(defaults, row);
    const bool word = std::holds_alternative<Choice<O>>(row.member) || std::holds_alternative<bool O::*>(row.member) ||
                      def == "auto";
    if (word) def = "`" + def + "`";
    t += "| `" + std::string(row.key) + "` | " + type_text(row) + " | " + (row.unit.empty() ? "—" : std::string(row.unit)) +
         " | " + def + " | " + std::string(row.doc) + " |\n";
  }
  return t;
}

}  // namespace trajopt::core
