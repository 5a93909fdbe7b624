// libFuzzer target: a short Explorer session. The input chooses a room with a few solid boxes,
// Explorer options within sensible ranges, a start, and then a sequence of host calls: fly the
// trajectory and integrate the frame rendered there (as a host does), plan from the flown or a
// perturbed state, integrate garbage frames and clouds at arbitrary poses, go back in time,
// correct node poses (with and without a map correction), sample the trajectory anywhere.
// Properties: only real::Error escapes (and leaves the Explorer usable); every sample of every
// trajectory handed out is finite; a NewTrajectory starts at the state given to plan().
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "fuzz_bytes.hpp"
#include "fuzz_common.hpp"
#include "fuzz_explorer_input.hpp"
#include "real/explorer.hpp"
#include "toy_host.hpp"

namespace {

using real::FlatState;
using real::Vec3;
using real::fuzz::ByteReader;
using real::fuzz::check;
using real::fuzz::ExplorerSession;

bool finite(const FlatState& s) {
  return s.p_W.allFinite() && s.v_W.allFinite() && s.a_W.allFinite() && s.j_W.allFinite() && std::isfinite(s.yaw) &&
         std::isfinite(s.yaw_rate);
}

void checkTrajectory(const real::Trajectory& t, const std::string& when) {
  if (t.empty()) return;
  const double t0 = t.startTime(), t1 = t.endTime();
  check(std::isfinite(t0) && std::isfinite(t1) && t1 >= t0, when + ": trajectory times not finite or reversed");
  for (int k = 0; k <= 16; ++k) {
    const FlatState s = t.sample(t0 + (t1 - t0) * k / 16.0);
    check(finite(s), when + ": trajectory sample not finite at " + std::to_string(t0 + (t1 - t0) * k / 16.0));
  }
}

/// The host: the Explorer, the world it flies in, its clock and state.
struct Host {
  real::test::ToyWorld world;
  real::Explorer explorer;
  FlatState state;
  double t = 0.0;

  Host(const ExplorerSession& session)
      : world{session.options.bounds, session.boxes}, explorer(session.options), state(session.start) {}

  void integrateHere() {
    const Eigen::Isometry3d T_WC = real::cameraPoseFromBody(state.p_W, state.yaw);
    explorer.integrate(world.render(explorer.options().camera, T_WC), T_WC, t);
  }

  void plan(const FlatState& s) {
    const real::PlanResult r = explorer.plan(s);
    if (r.status == real::PlanStatus::NewTrajectory) {
      const real::Trajectory& traj = explorer.trajectory();
      checkTrajectory(traj, "after plan()");
      const FlatState start = traj.sample(s.time);
      check((start.p_W - s.p_W).norm() <= 1e-6 * (1.0 + s.p_W.norm()),
            "a NewTrajectory does not start at the state given to plan()");
    }
    // Finished is the one outcome with no next plan (PlanResult::next_plan_time is infinite).
    check(r.status == real::PlanStatus::Finished ? r.next_plan_time == std::numeric_limits<double>::infinity()
                                                 : std::isfinite(r.next_plan_time),
          "next_plan_time not finite, or not infinite once Finished");
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 8192) return -1;
  ByteReader in(data, size);
  const ExplorerSession session = real::fuzz::readExplorerSession(in);
  std::optional<Host> host;
  try {
    host.emplace(session);
  } catch (const real::Error&) {
    return 0;  // options the Explorer refuses (e.g. a fan its yaw-rate limit cannot fly)
  }
  host->state.time = host->t;
  bool wild_left = true;  // one wild state per input (perturbedState)
  for (int op = 0; op < 40 && !in.empty(); ++op) {  // 40 calls: a few plans' worth, ~0.1 s
    Host& h = *host;
    try {
      switch (in.pick(8)) {
        case 0: {  // fly on and look, as a host between plans
          h.t += in.range(0.02, 1.0);
          if (!h.explorer.trajectory().empty()) h.state = h.explorer.trajectory().sample(h.t);
          h.state.time = h.t;
          h.integrateHere();
          break;
        }
        case 1:  // plan from the flown state
          h.state.time = h.t;
          h.plan(h.state);
          break;
        case 2: {  // plan from a perturbed state (an estimator correction, a tracking error)
          FlatState s = real::fuzz::perturbedState(in, h.state, h.explorer.options(), wild_left);
          s.time = h.t;
          // A refused state leaves the trajectory the host flies as it was.
          const real::Trajectory before = h.explorer.trajectory();
          try {
            h.plan(s);
          } catch (const real::Error&) {
            const real::Trajectory& after = h.explorer.trajectory();
            check(before.empty() == after.empty() && (before.empty() || (before.duration() == after.duration() &&
                                                                         before.sample(s.time).p_W == after.sample(s.time).p_W)),
                  "a refused plan() changed the trajectory");
            throw;
          }
          break;
        }
        case 3: {  // a frame of arbitrary depths at an arbitrary (maybe non-rigid) pose
          const real::DepthImage image = real::fuzz::garbageImage(in, h.explorer.options().camera);
          h.explorer.integrate(image, real::fuzz::arbitraryPose(in), h.t);
          break;
        }
        case 4: {  // a point cloud
          const Vec3 o = real::fuzz::arbitraryPoint(in);
          h.explorer.integrate(real::fuzz::arbitraryCloud(in), o, h.t);
          break;
        }
        case 5: {  // time running backwards: an error, nothing changed
          const double back = h.t - in.range(0.001, 1.0);
          if (in.pick(2) == 0) {
            FlatState s = h.state;
            s.time = back;
            h.explorer.plan(s);
          } else {
            h.explorer.integrate(std::vector<Vec3>{h.state.p_W}, h.state.p_W, back);
          }
          break;
        }
        case 6: {  // the host's estimator corrects past poses
          const std::vector<real::NodePoseCorrection> corrections =
              real::fuzz::corrections(in, h.explorer.graph().nodes().size());
          const real::PastPoseCorrection past = real::fuzz::pastCorrection(in);
          h.explorer.correctPoses(corrections, past);
          break;
        }
        default: {  // a controller samples the trajectory at any time
          const double at = h.t + in.range(-5.0, 60.0);
          if (!h.explorer.trajectory().empty()) {
            check(finite(h.explorer.trajectory().sample(at)), "trajectory sample not finite at " + std::to_string(at));
          }
          break;
        }
      }
    } catch (const real::Error&) {
      // Bad input is refused; the Explorer must stay usable, which the next operations test.
    }
  }
  return 0;
}
