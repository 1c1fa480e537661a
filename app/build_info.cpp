// The build's git commit, in its own file: only this file is recompiled when it changes.
#include "commit_id.hpp"
#include "summary.hpp"

namespace trajopt::app {

const char* build_commit() { return TRAJOPT_COMMIT; }

}  // namespace trajopt::app
