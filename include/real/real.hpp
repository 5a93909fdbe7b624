#pragma once

/// Umbrella header of the real library: everything a host needs to embed the planner.
/// Not included here: the simulator's headers (real/sim/, target real::sim), the YAML loaders
/// (real/io/, target real::yaml) and the comparison planners (real/baselines/, target
/// real::baselines, not installed).
/// tests/core/test_umbrella.cpp checks that every other public header is listed.

#include "real/core/error.hpp"
#include "real/core/types.hpp"
#include "real/explorer.hpp"
#include "real/explorer/explorer_options.hpp"
#include "real/map/depth_image.hpp"
#include "real/map/dormant_frontier.hpp"
#include "real/map/frontier.hpp"
#include "real/map/frontier_clusters.hpp"
#include "real/map/grid_map.hpp"
#include "real/map/map_reanchoring.hpp"
#include "real/map/map_view.hpp"
#include "real/map/occupancy_map.hpp"
#include "real/planning/astar.hpp"
#include "real/planning/escape.hpp"
#include "real/planning/frontier_tour.hpp"
#include "real/planning/global_planner.hpp"
#include "real/planning/graph_flight.hpp"
#include "real/planning/graph_path.hpp"
#include "real/planning/local_planner.hpp"
#include "real/planning/loop_closing.hpp"
#include "real/planning/pose_graph.hpp"
#include "real/planning/trajectory_check.hpp"
#include "real/trajectory/braking.hpp"
#include "real/trajectory/min_snap_segment.hpp"
#include "real/trajectory/peacock_bank.hpp"
#include "real/trajectory/polynomial.hpp"
#include "real/trajectory/refinement.hpp"
#include "real/trajectory/trajectory.hpp"
#include "real/version.hpp"

namespace real {

/// The library's version as compiled into the binary (compare with REAL_VERSION_STRING to
/// detect a header / library mismatch).
const char* versionString();

}  // namespace real
