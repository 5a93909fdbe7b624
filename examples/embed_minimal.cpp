// The whole embedding API in one host loop: a toy depth sensor (a box room with a pillar,
// ray-cast by hand), a vehicle that flies the Explorer's trajectory exactly, and the loop a
// flight stack would run: integrate every frame, plan at the replanning points, sample the
// trajectory for the controller. Exits 0 when the room is explored without leaving free space.
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <real/explorer.hpp>

namespace {

using real::Vec3;

struct Box {
  Vec3 lo, hi;
};

// Distance along a unit ray to the first box face it hits from outside or inside (slabs).
double castRay(const std::vector<Box>& boxes, const Vec3& o, const Vec3& d, bool inside_first) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    const Box& b = boxes[k];
    double t0 = -std::numeric_limits<double>::infinity(), t1 = -t0;
    for (int a = 0; a < 3; ++a) {
      const double inv = 1.0 / d(a);
      double ta = (b.lo(a) - o(a)) * inv, tb = (b.hi(a) - o(a)) * inv;
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    if (t0 > t1) continue;
    // The first box is the room seen from inside: the ray leaves it at t1.
    const double t = (k == 0 && inside_first) ? t1 : t0;
    if (t > 1e-6) best = std::min(best, t);
  }
  return best;
}

real::DepthImage render(const std::vector<Box>& boxes, const real::PinholeCamera& cam,
                        const Eigen::Isometry3d& T_WC) {
  real::DepthImage img(cam.width, cam.height);
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const Vec3 ray_C = cam.ray(u, v);  // z = 1: depth = distance / |ray|
      const Vec3 d_W = T_WC.linear() * ray_C.normalized();
      const double dist = castRay(boxes, T_WC.translation(), d_W, true);
      const double depth = dist / ray_C.norm();
      if (dist < cam.max_range) img.at(u, v) = static_cast<float>(depth);
    }
  }
  return img;
}

}  // namespace

int main() {
  // The world: a 10 x 8 x 3 m room (walls are the room box seen from inside) and a pillar.
  const std::vector<Box> world = {{Vec3(0, 0, 0), Vec3(10, 8, 3)}, {Vec3(4.5, 3.5, 0), Vec3(5.5, 4.5, 3)}};

  real::ExplorerOptions options;
  options.bounds = real::Aabb{Vec3(0, 0, 0), Vec3(10, 8, 3)};
  options.v_max = 1.0;
  options.camera = real::PinholeCamera::fromFov(M_PI / 2, 67.5 * M_PI / 180, 64, 48, 6.0);
  options.map.clear_no_return = true;  // this toy sensor misses only when nothing is in range
  real::Explorer explorer(options);  // throws real::Error on invalid options

  real::FlatState state;  // the vehicle: at rest at take-off
  state.p_W = Vec3(1.5, 1.5, 1.5);
  double next_plan = 0.0, path_length = 0.0;
  int frames = 0;
  const double dt = 0.05;  // controller step [s]; the camera runs at 10 Hz
  for (double t = 0.0; t < 300.0; t += dt) {
    if (frames <= static_cast<int>(t * 10.0)) {
      const Eigen::Isometry3d T_WC = real::cameraPoseFromBody(state.p_W, state.yaw);
      explorer.integrate(render(world, options.camera, T_WC), T_WC, t);
      ++frames;
    }
    if (t >= next_plan) {
      state.time = t;
      const real::PlanResult r = explorer.plan(state);
      next_plan = r.next_plan_time;
      if (r.status == real::PlanStatus::Finished) break;
    }
    const real::FlatState next = explorer.trajectory().sample(t + dt);  // what the controller tracks
    path_length += (next.p_W - state.p_W).norm();
    state = next;
    // A real host would check its own sensors here; the toy room lets us check the truth.
    const Vec3& p = state.p_W;
    if (p.minCoeff() < 0.4 || p.x() > 9.6 || p.y() > 7.6 || p.z() > 2.6 ||
        (p.x() > 4.1 && p.x() < 5.9 && p.y() > 3.1 && p.y() < 4.9)) {
      std::printf("collision at (%.2f, %.2f, %.2f)\n", p.x(), p.y(), p.z());
      return 1;
    }
  }
  const real::ExplorerDiagnostics& d = explorer.diagnostics();
  const double known = static_cast<double>(explorer.map().knownCount()) *
                       std::pow(options.resolution, 3);
  std::printf("mode %s after %d frames: %.1f m flown, %.1f m3 known of %.0f m3, %zu graph nodes\n",
              real::toString(explorer.mode()), frames, path_length, known,
              options.bounds.volume(), d.nodes);
  return explorer.mode() == real::ExplorerMode::Finished && known > 0.9 * 10 * 8 * 3 - 3 ? 0 : 1;
}
