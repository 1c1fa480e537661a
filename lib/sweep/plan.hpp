#pragma once
// A sweep's cases: the axes expanded (product: the first axis varies slowest; zip), each case's
// `--set` overrides, its folder name and the hash of its resolved scenario (what `trajopt check`
// prints, with the command and its arguments), which decides whether an earlier result is reusable.
#include <cstddef>
#include <string>
#include <vector>

#include "sweep/sweep_file.hpp"

namespace trajopt::sweep {

struct Case {
  std::size_t index = 0;
  std::vector<std::string> values;   // one per axis, as given to --set
  std::vector<std::string> sets;     // the sweep's fixed sets, then KEY=VALUE of every axis
  std::string dir;                   // folder name under DIR/cases/: <index>-<short key=value+…>
  std::string hash;                  // 16 hex digits
};

struct Plan {
  SweepSpec spec;
  std::vector<Case> cases;
};

// Expands and resolves every case. Throws scenario::ScenarioError: a case whose scenario is
// invalid names the sweep file's line of the axis (or fixed set) and the case's values.
Plan make_plan(const SweepSpec& spec);

// The values of case `index` (0-based), one per axis.
std::vector<std::string> case_values(const SweepSpec& spec, std::size_t index);

// <index zero-padded>-<short key>=<value>+… (no commas: a plain CSV field) with characters unsafe in file names replaced by '_':
// the short key is the last component of the axis key, or the whole key where two axes share it.
std::string case_dir_name(const SweepSpec& spec, std::size_t index, const std::vector<std::string>& values);

// FNV-1a 64 of the text, as 16 hex digits.
std::string hash_text(const std::string& text);

}  // namespace trajopt::sweep
