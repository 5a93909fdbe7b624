# REAL as the paper states it, where the library's defaults go beyond it.
#
#   real-explore run --config docs/paper-literal.yaml --scenario ../shared/worlds/small_maze/scenario.yaml
#
# heading: the yaw follows the velocity heading (III.D: "psi(t) is computed as forward
# direction from the velocities"); the first-step fan is then the widest that keeps
# yaw_rate_max (docs/architecture.md, "Heading"). The default, lead, turns the camera on its
# own profile within yaw_rate_max and yaw_acceleration_max and widens the fan to the FoV.
heading: follow-velocity
#
# new_frontier_unknown_only: F_new is every cell that entered F_map with the frame (III.B), also
# wall voxels a drifted frame re-labelled free; the default counts only space seen for the
# first time (docs/architecture.md, "New frontier under drift").
new_frontier_unknown_only: false
#
# resume_after_correction: a global flight cut by a pose correction ends, and local
# exploration plans from the corrected state; the default flies on to the same goal node.
resume_after_correction: false
#
# small_cluster_min_unknown: every cluster of min_cluster_size cells is a global target (eq. 6
# weighs clusters by size alone); the default skips small clusters with little unknown space
# next to them, the slivers over the floor and under the top of V (docs/architecture.md,
# "Small clusters").
small_cluster_min_unknown: 0
#
# Still beyond the paper with this file, because without them runs fail rather than differ
# (docs/architecture.md explains each): the Blocked trigger (F_new in view, no clear step),
# the recovery moves (escape, turns towards open space, graph bridges, the round for clusters
# given up before "finished"), the dormant frontier,
# map re-anchoring after a pose correction, the minimum cluster size of global targets, the
# pose graph's extra node where a chord between two flown nodes would cut a wall end, and the
# graph flights' acceleration bounds (flight.max_acceleration, flight.leg_acceleration_max:
# eq. 10 times segments by length alone, which gave stops within 60 ms).
