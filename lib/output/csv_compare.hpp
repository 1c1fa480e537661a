#pragma once
// Golden-output comparison (`trajopt diff`): same columns, same number of rows, numeric cells
// equal within |a − b| ≤ atol + rtol·|a| (a = expected), other cells equal as strings.
#include <string>
#include <vector>

#include "output/csv.hpp"

namespace trajopt::output {

struct CompareOptions {
  double rtol = 1e-9;
  double atol = 0.0;
  std::size_t max_reported = 10;  // differences listed in the report
};

struct CsvDifference {
  std::size_t row = 0;         // 1-based data row (0: header / shape problem)
  std::string row_label;       // "<first column>=<its value>" in the expected row
  std::string column;
  std::string expected, actual;
  double abs_error = 0.0;      // numeric cells only
};

struct CompareResult {
  bool equal = true;
  std::size_t cells_compared = 0;
  std::size_t differences = 0;  // total count (report holds at most max_reported)
  double max_abs_error = 0.0;
  double max_rel_error = 0.0;
  std::vector<CsvDifference> report;
  std::string shape_error;  // non-empty when columns or row counts differ
  std::string summary() const;  // human-readable, one difference per line
};

CompareResult compare_csv(const CsvDocument& expected, const CsvDocument& actual,
                          const CompareOptions& options);

}  // namespace trajopt::output
