#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "real/core/types.hpp"
#include "real/map/map_view.hpp"
#include "real/sim/replay.hpp"

namespace real::sim {

/// A pose at one instant of a run (TUM-style: time, position, yaw about +z).
struct TimedPose {
  double t = 0.0;            ///< [s] simulated time
  Vec3 p_W = Vec3::Zero();   ///< [m]
  double yaw = 0.0;          ///< [rad]
};

/// Something that happened during a run, for events.csv and the pictures.
struct RunEvent {
  double t = 0.0;        ///< [s] simulated time
  std::string kind;      ///< "mode", "trigger", "loop_closure", "global_path", "collision", "finished", ...
  std::string detail;    ///< free text, e.g. the new mode or the trigger's reason
  Vec3 p_W = Vec3::Zero();  ///< [m] where the vehicle (true pose) was
};

/// Coverage and absolute pose error at one instant.
struct TimelineSample {
  double t = 0.0;         ///< [s]
  double coverage = 0.0;  ///< [0, 1] fraction of the explorable volume classified correctly
  double ape_m = 0.0;     ///< [m] |p_est - p_true|
  /// [0, 1] fraction of the explorable volume the map labels at all, right or wrong
  /// (Coverage::known_fraction): with drift, what was explored but mapped in the wrong voxel
  /// is the gap between this and `coverage`.
  double known = 0.0;
};

/// The scalar results of one run: what metrics.json reports, less the outcome and the
/// planning-time percentiles (real-explore's RunMetrics adds those two).
struct RunSummary {
  // What was run.
  std::string planner;
  std::string world;
  std::uint64_t seed = 0;
  double v_max = 0.0;  ///< [m/s]

  // How it went.
  std::optional<double> exploration_time_s;  ///< set when the planner reported finished
  std::optional<double> t90_s, t95_s, t99_s;  ///< first time coverage reached 90/95/99 %
  double coverage = 0.0;
  /// [0, 1] the end map against the ground truth (GroundTruth::coverage): the fraction of the
  /// explorable volume labelled at all, and the wrongly labelled fractions by kind, so that
  /// coverage + (1 - known_fraction) + free_as_occupied + occupied_as_free == 1.
  double known_fraction = 0.0;
  double free_as_occupied = 0.0;
  double occupied_as_free = 0.0;
  double explorable_volume_m3 = 0.0;
  double explored_volume_m3 = 0.0;
  double path_length_m = 0.0;
  double mean_speed_mps = 0.0;
  int collisions = 0;
  std::optional<double> pose_rmse_m;
  int loop_closures = 0;
  /// Of loop_closures: recognised during active loop closing (the planner's "loop-closing"
  /// mode, or within SimulationOptions::active_closure_window of flight after it), and not.
  int loop_closures_active = 0;
  int loop_closures_passive = 0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
};

/// Everything one exploration run produces: filled by the simulation loop, written out by
/// real-explore (metrics.json, TUM trajectories, events.csv, pictures).
struct RunRecord : RunSummary {
  /// Interrupted: SimulationOptions::stop asked the run to end before any other outcome.
  enum class Outcome { Complete, Stuck, Collision, Timeout, Interrupted };

  Aabb bounds;  ///< exploration volume V
  Outcome outcome = Outcome::Timeout;
  std::vector<double> local_planning_ms;   ///< every local planning call's compute time
  std::vector<double> global_planning_ms;  ///< every global / loop-closing planning call

  // Traces for files and pictures.
  std::vector<TimedPose> trajectory_gt;
  std::vector<TimedPose> trajectory_est;
  std::vector<TimelineSample> timeline;
  std::vector<RunEvent> events;
  std::vector<std::vector<Vec3>> global_paths;  ///< graph paths flown in global / loop-closing mode
  std::vector<Vec3> graph_nodes;                ///< final pose-graph node positions (planner frame)
  std::vector<std::pair<int, int>> graph_edges;  ///< indices into graph_nodes
  std::vector<Vec3> loop_closure_points;        ///< true positions where loop closures happened

  /// The frames of replay.html (SimulationOptions::replay); none when the run was not recorded.
  std::optional<ReplayRecording> replay;
  /// The camera's view for the replay's frustum: the four image corners' rays in the body
  /// frame (x forward, z up), each scaled to r_max [m].
  std::vector<Vec3> camera_corners_B;

  /// The planner's map at the end of the run, for topdown.png and map.bt; null writes neither.
  std::shared_ptr<const MapView> map;
};

inline const char* toString(RunRecord::Outcome o) {
  switch (o) {
    case RunRecord::Outcome::Complete: return "complete";
    case RunRecord::Outcome::Stuck: return "stuck";
    case RunRecord::Outcome::Collision: return "collision";
    case RunRecord::Outcome::Timeout: return "timeout";
    case RunRecord::Outcome::Interrupted: return "interrupted";
  }
  return "timeout";
}

}  // namespace real::sim
