// libFuzzer target: bytes → parse_yaml_text / parse_ini_text → scenario_from_tree. The contract
// under test: any input loads or throws ScenarioError — no crash, hang, leak, other exception or
// sanitizer report. Built as fuzz_scenario_yaml and fuzz_scenario_ini (README "Fuzzing").
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "scenario/load.hpp"
#include "scenario/tree.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
#if defined(TRAJOPT_FUZZ_FORMAT_ini)
    const auto root = trajopt::scenario::parse_ini_text(text, "fuzz.ini");
#else
    const auto root = trajopt::scenario::parse_yaml_text(text, "fuzz.yaml");
#endif
    (void)trajopt::scenario::scenario_from_tree(root);
  } catch (const trajopt::scenario::ScenarioError&) {
  }
  return 0;
}
