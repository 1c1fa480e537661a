#include "output/csv_compare.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>

namespace trajopt::output {
namespace {

std::optional<double> parse_number(const std::string& s) {
  if (s == "nan") return std::nan("");
  if (s == "inf") return HUGE_VAL;
  if (s == "-inf") return -HUGE_VAL;
  double v = 0;
  const char* first = s.data();
  const char* last = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last || s.empty()) return std::nullopt;
  return v;
}

}  // namespace

CompareResult compare_csv(const CsvDocument& expected, const CsvDocument& actual,
                          const CompareOptions& options) {
  CompareResult r;
  if (expected.header != actual.header) {
    r.equal = false;
    std::string e, a;
    for (const auto& h : expected.header) e += (e.empty() ? "" : ",") + h;
    for (const auto& h : actual.header) a += (a.empty() ? "" : ",") + h;
    r.shape_error = fmt::format("columns differ: expected [{}], actual [{}]", e, a);
    return r;
  }
  if (expected.rows.size() != actual.rows.size()) {
    r.equal = false;
    r.shape_error = fmt::format("row counts differ: expected {}, actual {}", expected.rows.size(),
                                actual.rows.size());
  }
  const std::size_t rows = std::min(expected.rows.size(), actual.rows.size());
  for (std::size_t i = 0; i < rows; ++i) {
    const auto& er = expected.rows[i];
    const auto& ar = actual.rows[i];
    for (std::size_t j = 0; j < expected.header.size(); ++j) {
      ++r.cells_compared;
      const auto en = parse_number(er[j]);
      const auto an = parse_number(ar[j]);
      bool same;
      double err = 0.0;
      if (en && an) {
        if (std::isnan(*en) || std::isnan(*an)) {
          same = std::isnan(*en) && std::isnan(*an);
        } else if (std::isinf(*en) || std::isinf(*an)) {
          same = *en == *an;
        } else {
          err = std::abs(*en - *an);
          same = err <= options.atol + options.rtol * std::abs(*en);
          r.max_abs_error = std::max(r.max_abs_error, err);
          if (*en != 0.0) r.max_rel_error = std::max(r.max_rel_error, err / std::abs(*en));
        }
      } else {
        same = er[j] == ar[j];
      }
      if (!same) {
        r.equal = false;
        ++r.differences;
        if (r.report.size() < options.max_reported)
          r.report.push_back({i + 1, expected.header.front() + "=" + er.front(), expected.header[j], er[j],
                              ar[j], err});
      }
    }
  }
  return r;
}

std::string CompareResult::summary() const {
  std::string s;
  if (!shape_error.empty()) s += shape_error + "\n";
  for (const auto& d : report) {
    s += fmt::format("row {} ({}), column {}: expected {}, actual {}", d.row, d.row_label, d.column,
                     d.expected, d.actual);
    if (d.abs_error > 0) s += fmt::format(" (|diff| = {:.3g})", d.abs_error);
    s += "\n";
  }
  if (differences > report.size())
    s += fmt::format("... and {} more differing cells\n", differences - report.size());
  s += fmt::format("{} cells compared, {} differ; max abs error {:.3g}, max rel error {:.3g}\n",
                   cells_compared, differences, max_abs_error, max_rel_error);
  return s;
}

}  // namespace trajopt::output
