// The simulation loop of real-explore. PLACEHOLDER: the lead replaces this body with the loop
// over real::sim and the Explorer once they exist (contract: run_one.hpp and RunRecord in
// include/real/sim/run_record.hpp).
#include "real-explore/run_one.hpp"

namespace real::tool {

sim::RunRecord runOne(const RunRequest& request, const ProgressCallback& progress) {
  return runOnePlaceholder(request, progress);
}

}  // namespace real::tool
