#include "real/sim/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include "real/explorer/explorer_options.hpp"
#include "real/map/depth_image.hpp"
#include "real/sim/ground_truth.hpp"
#include "real/sim/metrics.hpp"
#include "real/sim/solids.hpp"
#include "real/sim/vehicle.hpp"

namespace real::sim {

namespace {

Pose4 inverse(const Pose4& a) { return relativePose(a, Pose4{}); }

Pose4 poseOf(const FlatState& s) { return Pose4{s.p_W, s.yaw}; }

/// A flat state moved rigidly by the world-frame correction c (rotation c.yaw about z, then
/// translation c.p_W): position, its derivatives and the heading.
FlatState corrected(const Pose4& c, FlatState s) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(c.yaw, Vec3::UnitZ()).toRotationMatrix();
  s.p_W = R * s.p_W + c.p_W;
  s.v_W = R * s.v_W;
  s.a_W = R * s.a_W;
  s.j_W = R * s.j_W;
  s.yaw = wrapAngle(s.yaw + c.yaw);
  return s;
}

double seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/// What the vehicle flies while a plan is being computed under TimeMode::ChargeCompute: the
/// trajectory it was on when plan() was called (a hover at that setpoint when there was none),
/// moved rigidly by the loop corrections made since, until `until`.
struct HeldReference {
  std::optional<Trajectory> trajectory;  ///< none: hover at `hold`
  FlatState hold;
  std::optional<Pose4> correction;  ///< the planner-frame jumps since plan() was called
  double until = 0.0;               ///< [s] the agent's new trajectory is flown from here on
  /// A loop correction asked for an immediate replan: the vehicle stays on this reference
  /// through that plan() (which charges its own compute time from then on).
  bool through_replan = false;

  FlatState sample(double t) const {
    FlatState r = hold;
    if (trajectory) {
      r = trajectory->sample(t);
    } else {
      r.time = t;
    }
    return correction ? corrected(*correction, r) : r;
  }
};

/// The reference the vehicle is on now, held: `trajectory`, or a hover at `setpoint` before
/// the agent's first trajectory.
HeldReference holdCurrent(const Trajectory& trajectory, const FlatState& setpoint) {
  HeldReference held;
  if (!trajectory.empty()) held.trajectory = trajectory;
  held.hold.p_W = setpoint.p_W;
  held.hold.yaw = setpoint.yaw;
  return held;
}

/// The agent mode of active loop closing (REAL's ExplorerMode::LoopClosing).
constexpr const char* kLoopClosingMode = "loop-closing";
/// The agent mode of a global flight (REAL's ExplorerMode::Global): its graph paths and
/// arrivals are metrics.json's global_plans and global_arrivals.
constexpr const char* kGlobalMode = "global";

/// "0.81 m, -0.12 rad, overlap 0.74, p 0.41": the viewpoint change of a recognition query's
/// best candidate (true poses) and its chance.
std::string describeChance(const RecognitionQuery& q) {
  char buf[120];
  std::snprintf(buf, sizeof buf, "%.2f m, %.2f rad, overlap %.2f, p %.2f", q.distance, q.yaw_difference, q.overlap,
                q.probability);
  return buf;
}

/// "keyframe 412: best 37 at 0.81 m, -0.12 rad, overlap 0.74, p 0.41" (a missed recognition).
std::string describeMiss(const RecognitionQuery& q) {
  if (!q.candidate) return "keyframe " + std::to_string(q.current) + ": no earlier keyframe had a chance";
  return "keyframe " + std::to_string(q.current) + ": best " + std::to_string(q.best) + " at " + describeChance(q);
}

/// The rays through the four image corners of `camera`, in the body frame (x forward, z up),
/// each scaled to the camera's r_max.
std::vector<Vec3> cameraCornersBody(const PinholeCamera& camera) {
  const Eigen::Matrix3d R_BC = cameraPoseFromBody(Vec3::Zero(), 0.0).linear();
  std::vector<Vec3> corners;
  for (const auto& [u, v] : {std::pair<double, double>{0.0, 0.0}, {double(camera.width), 0.0},
                             {double(camera.width), double(camera.height)}, {0.0, double(camera.height)}}) {
    const Vec3 ray_C((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);
    corners.push_back(camera.max_range * (R_BC * ray_C.normalized()));
  }
  return corners;
}

/// The true pose at one instant of a simulation step.
struct FlownPose {
  double t = 0.0;
  Pose4 pose;
};

}  // namespace

void SimulationOptions::validate() const {
  real::detail::requirePositive(max_time, "SimulationOptions.max_time");
  real::detail::requirePositive(sensor_rate, "SimulationOptions.sensor_rate");
  real::detail::requirePositive(step, "SimulationOptions.step");
  real::detail::require(step <= 0.1, "SimulationOptions.step must be <= 0.1 s, got " + real::detail::toString(step));
  real::detail::requirePositive(timeline_period, "SimulationOptions.timeline_period");
  real::detail::requirePositive(stuck_time, "SimulationOptions.stuck_time");
  real::detail::requireNonNegative(stuck_progress, "SimulationOptions.stuck_progress");
  real::detail::requirePositive(body_radius, "SimulationOptions.body_radius");
  real::detail::requirePositive(clearance, "SimulationOptions.clearance");
  real::detail::requireNonNegative(active_closure_window, "SimulationOptions.active_closure_window");
  if (vehicle) {
    try {
      vehicle->validate();
    } catch (const Error& e) {
      throw Error(std::string("SimulationOptions.vehicle: ") + e.what());
    }
  }
  camera.validate();
  estimator.validate();
  if (replay) replay->validate();
}

SimulationTask scenarioTask(const Scenario& scenario, const World& world, double v_max) {
  SimulationTask task;
  task.world_name = scenario.name;
  task.world = &world;
  task.bounds = scenario.bounds;
  task.start_W = scenario.start_p_W;
  task.start_yaw = scenario.start_yaw;
  task.resolution = scenario.resolution;
  task.v_max = v_max;
  return task;
}

SimulationOptions plannerSimulationOptions(const ExplorerOptions& planner) {
  SimulationOptions options;
  options.camera.camera = planner.camera;
  options.clearance = planner.vehicle_radius;
  return options;
}

RunRecord simulate(const SimulationTask& task, Agent& agent, const SimulationOptions& options,
                   const ProgressCallback& progress) {
  options.validate();
  real::detail::require(task.world != nullptr, "SimulationTask.world must be set");
  task.bounds.validate("SimulationTask.bounds");
  real::detail::requireFinite(task.start_W, "SimulationTask.start_W");
  real::detail::require(task.bounds.contains(task.start_W),
                  "SimulationTask.start_W " + real::detail::toString(task.start_W) + " is outside the bounds");
  const auto wall0 = std::chrono::steady_clock::now();
  const World& world = *task.world;
  if (const Shape* solid = solidContaining(world, task.start_W)) {
    throw real::Error("SimulationTask.start_W " + real::detail::toString(task.start_W) +
                      " is inside an obstacle: inside the solid '" + solid->name + "'");
  }

  RunRecord rec;
  rec.planner = agent.name();
  rec.world = task.world_name;
  rec.seed = options.seed;
  rec.v_max = task.v_max;
  rec.bounds = task.bounds;

  GroundTruthOptions gt_options;
  gt_options.resolution = task.resolution;
  gt_options.clearance = options.clearance;
  const GroundTruth truth(world, task.bounds, task.start_W, gt_options);
  real::detail::require(truth.status() == GroundTruthStatus::Ok,
                  "SimulationTask.start_W " + real::detail::toString(task.start_W) +
                      " is inside an obstacle (less than the clearance from the world or V's faces)");
  // Every metric (coverage times, the stuck rule, path length, APE, loop closures, outcome)
  // has one definition: MetricsRecorder's. The loop only feeds it.
  MetricsOptions metrics_options;
  metrics_options.stuck_time = options.stuck_time;
  metrics_options.min_progress = options.stuck_progress;
  metrics_options.v_max = task.v_max;
  MetricsRecorder metrics(truth.explorableVolume(), 0.0, metrics_options);

  CollisionOptions collision_options;
  collision_options.radius = options.body_radius;
  const CollisionChecker collision(world, collision_options);
  real::detail::require(!collision.sphereCollides(task.start_W, options.body_radius),
                  "SimulationTask.start_W " + real::detail::toString(task.start_W) + " is inside an obstacle");

  DepthCameraOptions camera_options = options.camera;
  camera_options.seed = options.seed;
  DepthCamera camera(world, camera_options);
  const RayCaster& caster = camera.rayCaster();
  EstimatorScene scene;
  scene.line_of_sight = [&caster](const Vec3& a, const Vec3& b) { return caster.lineOfSight(a, b); };
  if (options.estimator.place_recognition.rule == PlaceRecognitionRule::Model) {
    scene.view = rayCastSceneView(caster, options.camera.camera, options.estimator.place_recognition);
  }
  PoseEstimator estimator(Pose4{task.start_W, task.start_yaw}, 0.0, options.seed, options.estimator, std::move(scene));

  // Frames: the planner flies setpoints in its frame P, planner = E o truth. The reported
  // estimate is est = C o odom (C: the loop corrections so far); P is est or odom
  // (options.planner_frame).
  const bool estimate_frame = options.planner_frame == PlannerFrame::Estimate;
  Pose4 C{};  // accumulated loop corrections: est = C o odom
  FlatState setpoint;
  setpoint.p_W = task.start_W;
  setpoint.yaw = task.start_yaw;
  Pose4 true_pose{task.start_W, task.start_yaw};
  Pose4 E{};  // planner = E o truth
  // The motion metrics follow the true body by the motion flown in each step, from where the
  // vehicle model (or, flown exactly, the reference) was at the step's start: that is the true
  // motion less the estimator's per-step correction, which an exact tracker absorbs in one
  // step (docs/simulation.md, Metrics).
  Pose4 motion_pose{task.start_W, task.start_yaw};
  metrics.recordMotion(0.0, motion_pose.p_W, motion_pose.yaw);
  bool replan_after_correction = false;

  // The reference the vehicle flies at time s, in P: the agent's trajectory, or while a plan is
  // being computed (ChargeCompute) the one it was on before.
  const bool charge_compute = options.time_mode == TimeMode::ChargeCompute;
  std::optional<HeldReference> held;
  const auto reference = [&](double s) {
    return held && s < held->until ? held->sample(s) : agent.trajectory().sample(s);
  };
  // With options.vehicle, the true vehicle is a Vehicle flying the reference. Its controller
  // sees the estimated pose, so every step starts the Vehicle at the pose in P that the
  // estimate gives the true vehicle (E o truth): the body never jumps, and the estimator's step
  // noise and loop corrections show up as a reference offset that the lag then flies out.
  std::optional<Vehicle> vehicle;
  std::vector<VehicleState> vehicle_trace;
  if (options.vehicle) {
    VehicleState start;
    start.p_W = task.start_W;
    start.yaw = task.start_yaw;
    vehicle.emplace(start, *options.vehicle);
    vehicle->follow(reference);
  }
  std::vector<FlownPose> flown;  // the true poses of one step, after its start

  const double frame_period = 1.0 / options.sensor_rate;
  double t = 0.0, next_frame = 0.0, next_plan = 0.0, next_sample = 0.0;
  std::string mode = "startup";
  double path_length = 0.0;
  bool interrupted = false;
  // Active loop closing: the agent's mode is kLoopClosingMode, or was until less than
  // active_closure_window metres of flight ago.
  std::optional<double> loop_closing_ended_at;  // [m] path length when the mode last left it
  const auto activeClosing = [&] {
    return mode == kLoopClosingMode ||
           (loop_closing_ended_at && path_length - *loop_closing_ended_at <= options.active_closure_window);
  };

  // The replay (options.replay) reads the agent's state after each plan() that falls on a
  // frame time, and once at the end; without it nothing below touches the agent.
  std::optional<ReplayRecorder> replay;
  std::vector<Vec3> graph_path;  // of the flight being flown, for the replay
  if (options.replay) {
    replay.emplace(agent.map(), *options.replay);
    rec.camera_corners_B = cameraCornersBody(options.camera.camera);
  }

  // The planner's diagnostic lines, each prefixed with the simulated time it was made at.
  if (options.log) {
    agent.setLogCallback([&t, log = options.log](const std::string& line) {
      char stamp[32];
      std::snprintf(stamp, sizeof stamp, "t %.2f ", t);
      log(stamp + line);
    });
  }
  struct DetachLog {
    Agent& agent;
    bool attached;
    ~DetachLog() {
      if (attached) agent.setLogCallback({});  // the callback refers to this call's clock
    }
  } detach{agent, static_cast<bool>(options.log)};

  const auto sampleTimeline = [&] {
    const Coverage c = truth.coverage(agent.map());
    const Pose4& est = estimator.estimate();
    const double ape = (est.p_W - true_pose.p_W).norm();
    rec.timeline.push_back(TimelineSample{t, c.coverage, ape, c.known_fraction});
    metrics.recordCoverage(t, c);
    if (progress) progress(Progress{t, c.coverage, mode, setpoint.v_W.norm()});
  };

  while (true) {
    if (t >= next_frame - 1e-9) {
      const Eigen::Isometry3d T_WC_true = cameraPoseFromBody(true_pose.p_W, true_pose.yaw);
      const Pose4 seen = composePose(E, true_pose);
      agent.integrate(camera.render(T_WC_true), cameraPoseFromBody(seen.p_W, seen.yaw), t);
      next_frame += frame_period;
      const Pose4 est = estimator.estimate();
      rec.trajectory_gt.push_back(TimedPose{t, true_pose.p_W, true_pose.yaw});
      rec.trajectory_est.push_back(TimedPose{t, est.p_W, est.yaw});
      metrics.recordPose(t, true_pose.p_W, est.p_W);
    }
    if (t >= next_sample - 1e-9) {
      sampleTimeline();
      next_sample += options.timeline_period;
    }
    if (t >= next_plan - 1e-9) {
      FlatState state = setpoint;
      state.time = t;
      if (charge_compute && !(held && (t < held->until || held->through_replan))) {
        held = holdCurrent(agent.trajectory(), setpoint);
      }
      const auto c0 = std::chrono::steady_clock::now();
      const AgentStep step = agent.plan(state);
      double compute_s = seconds(c0, std::chrono::steady_clock::now());
      if (options.compute_time) {
        compute_s = options.compute_time(step, compute_s);
        real::detail::require(std::isfinite(compute_s) && compute_s >= 0.0,
                              "SimulationOptions.compute_time must return a finite time >= 0, got " +
                                  real::detail::toString(compute_s) + " at t = " + real::detail::toString(t));
      }
      if (charge_compute) {
        held->until = t + compute_s;
        held->through_replan = false;
      }
      if (replan_after_correction) {
        // The vehicle must fly on from where it is, not jump back to the uncorrected plan.
        replan_after_correction = false;
        const Trajectory& next = agent.trajectory();
        const bool joins = !next.empty() && t >= next.startTime() - 1e-9 &&
                           (next.sample(t).p_W - setpoint.p_W).norm() <= 1e-3;
        real::detail::require(step.finished || joins,
                        "agent " + agent.name() + " did not replan from the corrected state " +
                            real::detail::toString(setpoint.p_W) + " after a loop closure at t = " + real::detail::toString(t) +
                            " s (its trajectory is at " +
                            (next.empty() ? std::string("nothing") : real::detail::toString(next.sample(t).p_W)) +
                            ", mode " + step.mode + ")");
      }
      metrics.recordPlanning(step.global_call ? step.mode : std::string("local"), compute_s * 1e3);
      if (replay) {
        // A new flight brings its graph path; any other change of mode ends the old one.
        if (!step.graph_path_W.empty()) {
          graph_path = step.graph_path_W;
        } else if (step.mode != mode) {
          graph_path.clear();
        }
      }
      if (step.goal_reached && mode == kGlobalMode) metrics.recordGlobalArrival(t);
      if (step.mode != mode) {
        rec.events.push_back(RunEvent{t, "mode", step.mode, true_pose.p_W});
        if (mode == kLoopClosingMode) loop_closing_ended_at = path_length;
        mode = step.mode;
      }
      if (!step.trigger.empty()) rec.events.push_back(RunEvent{t, "trigger", step.trigger, true_pose.p_W});
      if (!step.graph_path_W.empty()) {
        rec.global_paths.push_back(step.graph_path_W);
        rec.events.push_back(RunEvent{t, "global_path", step.mode, true_pose.p_W});
        if (step.mode == kGlobalMode) metrics.recordGlobalPlan(t);
      }
      if (step.finished) {
        metrics.recordFinished(t);
        rec.events.push_back(RunEvent{t, "finished", "", true_pose.p_W});
        break;
      }
      next_plan = std::max(step.next_plan_time, t + options.step);
      if (charge_compute) next_plan = std::max(next_plan, t + compute_s);
    }
    if (replay && t >= replay->nextTime() - 1e-9) replay->record(t, mode, agent, graph_path);
    if (t >= options.max_time) break;
    if (options.stop && options.stop()) {
      interrupted = true;
      rec.events.push_back(RunEvent{t, "interrupted", "", true_pose.p_W});
      break;
    }
    if (metrics.stuck(t)) {
      rec.events.push_back(RunEvent{t, "stuck", "no coverage progress", true_pose.p_W});
      break;
    }

    // Advance: the vehicle tracks the reference in the planner frame, exactly (true = E^-1 o
    // setpoint) or through the Vehicle model from where the estimate puts it.
    const double t_next = t + options.step;
    const Pose4 flight_start = vehicle ? composePose(E, true_pose) : poseOf(setpoint);
    setpoint = reference(t_next);
    const Pose4 E_inv = inverse(E);
    flown.clear();
    if (vehicle) {
      const Pose4 seen = composePose(E, true_pose);
      vehicle->relocate(seen.p_W, seen.yaw);
      vehicle_trace.clear();
      vehicle->advanceTo(t_next, &vehicle_trace);
      for (const VehicleState& v : vehicle_trace) flown.push_back(FlownPose{v.time, composePose(E_inv, Pose4{v.p_W, v.yaw})});
    } else {
      flown.push_back(FlownPose{t_next, composePose(E_inv, poseOf(setpoint))});
    }
    // Ground-truth collision of the flown path: the body sphere swept along each piece; the
    // run ends at the first contact.
    std::optional<FlownPose> contact;
    double t_from = t;
    for (const FlownPose& f : flown) {
      if (collision.capsuleCollides(true_pose.p_W, f.pose.p_W, options.body_radius)) {
        // Where on this piece it first touches (the capsule test and the bisection agree but
        // for rounding at exact contact, when the piece's end is taken).
        const PathCheckResult hit = collision.checkPath({true_pose.p_W, f.pose.p_W}, {t_from, f.t});
        contact = hit.status == CollisionStatus::Collision ? FlownPose{hit.time, Pose4{hit.p_W, f.pose.yaw}} : f;
        path_length += (contact->pose.p_W - true_pose.p_W).norm();
        true_pose = contact->pose;
        break;
      }
      path_length += (f.pose.p_W - true_pose.p_W).norm();
      true_pose = f.pose;
      t_from = f.t;
    }
    t = contact ? contact->t : t_next;
    metrics.recordPathLength(t, path_length);
    if (contact) {
      // The motion metrics (speed, yaw rate, acceleration) end with the last whole step: the
      // contact is a point found by bisection at the piece's end yaw, and differences over that
      // fraction of a step read as yaw rates and accelerations the vehicle never flew
      // (1.07 rad/s and 45 m/s^2 in a small_maze run that touched a wall while turning in place).
      metrics.recordCollision(t);
      rec.events.push_back(RunEvent{t, "collision", "", true_pose.p_W});
      break;
    }
    motion_pose = composePose(motion_pose, relativePose(flight_start, composePose(E, true_pose)));
    metrics.recordMotion(t, motion_pose.p_W, motion_pose.yaw);
    const PoseUpdate update = estimator.update(t, true_pose);
    if (update.loop) {
      C = composePose(update.current_correction, C);
      if (estimate_frame) {
        // The planner frame jumps with the estimate: so do the setpoint and the agent's past
        // poses, and the agent replans from there before the vehicle moves on.
        if (charge_compute) {
          // The reference being flown jumps with the frame too, and stays the reference until
          // the replan below has been computed.
          if (!(held && t < held->until)) held = holdCurrent(agent.trajectory(), setpoint);
          held->correction = composePose(update.current_correction, held->correction.value_or(Pose4{}));
          held->until = t;
          held->through_replan = true;
        }
        setpoint = corrected(update.current_correction, setpoint);
        agent.correctPoses(update);
        next_plan = t;
        replan_after_correction = true;
      }
      const bool active = activeClosing();
      metrics.recordLoopClosure(t, active);
      rec.loop_closure_points.push_back(update.loop->p_true_W);
      if (replay) {
        replay->addLoop(ReplayLoopLink{t, update.loop->p_true_W, estimator.keyframes().at(update.loop->earlier).truth.p_W});
      }
      rec.events.push_back(RunEvent{t, "loop_closure",
                                    "keyframe " + std::to_string(update.loop->current) + " -> " +
                                        std::to_string(update.loop->earlier) + (active ? " active" : " passive") +
                                        (update.query ? " at " + describeChance(*update.query) : std::string()),
                                    true_pose.p_W});
    } else if (update.query && activeClosing()) {
      // Why an active loop-closing flight did not close its loop: the best chance it had.
      rec.events.push_back(RunEvent{t, "loop_missed", describeMiss(*update.query), true_pose.p_W});
    }
    const Pose4 planner_pose = estimate_frame ? update.estimate : composePose(inverse(C), update.estimate);
    E = composePose(planner_pose, inverse(true_pose));
  }
  sampleTimeline();
  if (replay) {
    // The last frame shows the end of the run, whenever the loop stopped.
    if (replay->recording().frames.empty() || replay->recording().frames.back().t < t) {
      replay->record(t, mode, agent, graph_path);
    }
    rec.replay = replay->take();
  }

  metrics.fill(rec, t);
  if (interrupted) rec.outcome = RunRecord::Outcome::Interrupted;
  agent.graph(rec.graph_nodes, rec.graph_edges);
  rec.wall_time_s = seconds(wall0, std::chrono::steady_clock::now());
  return rec;
}

}  // namespace real::sim
