#include "scenario/schema_tables.hpp"

#include "scenario/scenario.hpp"

namespace trajopt::scenario {

std::vector<SchemaTable> option_schema_tables() {
  return {
      {"lib/integrators/stepper.hpp", core::schema_table<IntegratorOptions>({}, integrators::integrator_options)},
      {"lib/scenario/optimiser_options.hpp", core::schema_table<Optimiser>({}, optimiser_options)},
      {"lib/scenario/output_options.hpp", core::schema_table<Output>({}, output_options)},
  };
}

}  // namespace trajopt::scenario
