// Ray casting with Embree 3 and the depth camera built on it.
#include "real/sim/depth_camera.hpp"

#include <cmath>
#include <limits>
#include <string>

#include <embree3/rtcore.h>

#include "real/core/error.hpp"

namespace real::sim {

/// Owns the Embree device and the committed scene; immutable after construction.
struct RayCaster::Scene {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::size_t triangles = 0;
  std::string error;  // set by Embree's error callback while building

  Scene() = default;
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;
  ~Scene() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

void onEmbreeError(void* user, RTCError code, const char* message) {
  auto* error = static_cast<std::string*>(user);
  if (error->empty()) error->assign("Embree error " + std::to_string(static_cast<int>(code)) + ": " + (message ? message : ""));
}

void setRay(RTCRay& ray, const Vec3& origin, const Vec3& unit_dir, float tfar) {
  ray.org_x = static_cast<float>(origin.x());
  ray.org_y = static_cast<float>(origin.y());
  ray.org_z = static_cast<float>(origin.z());
  ray.dir_x = static_cast<float>(unit_dir.x());
  ray.dir_y = static_cast<float>(unit_dir.y());
  ray.dir_z = static_cast<float>(unit_dir.z());
  ray.tnear = 0.0f;
  ray.tfar = tfar;
  ray.time = 0.0f;
  ray.mask = 0xFFFFFFFFu;
  ray.id = 0;
  ray.flags = 0;
}

}  // namespace

RayCaster::RayCaster(const World& world) {
  real::detail::require(!world.triangles.empty(), "RayCaster: world '" + world.name + "' has no triangles");
  auto s = std::make_shared<Scene>();
  // One build thread: the machine is shared and small scenes build in milliseconds.
  s->device = rtcNewDevice("threads=1");
  real::detail::require(s->device != nullptr, "RayCaster: Embree could not create a device (" +
                                            std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
  rtcSetDeviceErrorFunction(s->device, onEmbreeError, &s->error);
  s->scene = rtcNewScene(s->device);
  rtcSetSceneFlags(s->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(s->scene, RTC_BUILD_QUALITY_HIGH);

  RTCGeometry geometry = rtcNewGeometry(s->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), world.vertices.size()));
  auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                           3 * sizeof(unsigned), world.triangles.size()));
  if (v == nullptr || t == nullptr) {
    rtcReleaseGeometry(geometry);
    throw Error("RayCaster: " + s->error);
  }
  for (std::size_t i = 0; i < world.vertices.size(); ++i) {
    real::detail::requireFinite(world.vertices[i], "RayCaster: world vertex " + std::to_string(i));
    for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(world.vertices[i](k));
  }
  const auto n_vertices = static_cast<int>(world.vertices.size());
  for (std::size_t i = 0; i < world.triangles.size(); ++i) {
    const Eigen::Vector3i& tri = world.triangles[i];
    real::detail::require((tri.array() >= 0).all() && (tri.array() < n_vertices).all(),
                    "RayCaster: triangle " + std::to_string(i) + " indexes " + real::detail::toString(tri) +
                        " outside the world's " + std::to_string(n_vertices) + " vertices");
    for (int k = 0; k < 3; ++k) t[3 * i + k] = static_cast<unsigned>(tri(k));
  }
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(s->scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(s->scene);
  real::detail::require(s->error.empty(), "RayCaster: building the scene failed: " + s->error);
  s->triangles = world.triangles.size();
  scene_ = std::move(s);
}

std::size_t RayCaster::triangleCount() const { return scene_->triangles; }

RayHit RayCaster::raycast(const Vec3& origin_W, const Vec3& direction_W, double max_distance) const {
  real::detail::requireFinite(origin_W, "RayCaster::raycast origin_W");
  real::detail::requireFinite(direction_W, "RayCaster::raycast direction_W");
  real::detail::require(direction_W.norm() > 0.0, "RayCaster::raycast direction_W must be non-zero");
  real::detail::requireNonNegative(max_distance, "RayCaster::raycast max_distance");
  const Vec3 d = direction_W.normalized();
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  setRay(rh.ray, origin_W, d, static_cast<float>(max_distance));
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_->scene, &context, &rh);
  RayHit hit;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.hit = true;
  hit.distance = rh.ray.tfar;
  hit.p_W = origin_W + hit.distance * d;
  hit.triangle = rh.hit.primID;
  return hit;
}

bool RayCaster::lineOfSight(const Vec3& a_W, const Vec3& b_W) const {
  real::detail::requireFinite(a_W, "RayCaster::lineOfSight a_W");
  real::detail::requireFinite(b_W, "RayCaster::lineOfSight b_W");
  const double length = (b_W - a_W).norm();
  if (length == 0.0) return true;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  setRay(ray, a_W, (b_W - a_W) / length, static_cast<float>(length));
  rtcOccluded1(scene_->scene, &context, &ray);
  return ray.tfar >= 0.0f;  // Embree sets tfar to -inf when the ray is occluded
}

void DepthCameraOptions::validate() const {
  camera.validate();
  real::detail::requireNonNegative(noise_sigma, "DepthCameraOptions.noise_sigma");
  real::detail::requireNonNegative(noise_sigma_quadratic, "DepthCameraOptions.noise_sigma_quadratic");
}

DepthCamera::DepthCamera(const World& world, DepthCameraOptions options)
    : DepthCamera(RayCaster(world), std::move(options)) {}

DepthCamera::DepthCamera(RayCaster caster, DepthCameraOptions options)
    : caster_(std::move(caster)), options_(std::move(options)), rng_(options_.seed) {
  options_.validate();
}

DepthImage DepthCamera::render(const Eigen::Isometry3d& T_WC) {
  real::detail::requireFinite(T_WC.matrix(), "DepthCamera::render T_WC");
  const Eigen::Matrix3d R_WC = T_WC.linear();
  real::detail::require((R_WC.transpose() * R_WC - Eigen::Matrix3d::Identity()).norm() < 1e-6,
                  "DepthCamera::render T_WC must be a rigid transform (orthonormal rotation)");
  const PinholeCamera& cam = options_.camera;
  const Vec3 o_W = T_WC.translation();
  const bool noisy = options_.noise_sigma > 0.0 || options_.noise_sigma_quadratic > 0.0;
  std::normal_distribution<double> gauss(0.0, 1.0);
  DepthImage image(cam.width, cam.height);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  const auto max_range = static_cast<float>(cam.max_range);
  const RTCScene scene = caster_.scene_->scene;
  const auto store = [&](int u, int v, float ray_length, double norm) {
    double depth = ray_length / norm;  // ray length -> depth along the optical axis
    if (noisy) {
      depth += (options_.noise_sigma + options_.noise_sigma_quadratic * depth * depth) * gauss(rng_);
      if (!(depth > 0.0)) return;
    }
    image.at(u, v) = static_cast<float>(depth);
  };
  // Coherent 4 x 2 pixel tiles traced as one 8-ray packet (hits are identical to single rays;
  // the pixels and the noise draws are visited in row-major order within each tile).
  constexpr int kTileW = 4, kTileH = 2;
  for (int v0 = 0; v0 < cam.height; v0 += kTileH) {
    for (int u0 = 0; u0 < cam.width; u0 += kTileW) {
      RTCRayHit8 packet;
      alignas(32) int valid[8];  // Embree requires the packet and its mask 32-byte aligned
      double norms[8];
      for (int k = 0; k < 8; ++k) {
        const int u = u0 + k % kTileW, v = v0 + k / kTileW;
        valid[k] = (u < cam.width && v < cam.height) ? -1 : 0;
        const Vec3 ray_C = cam.ray(u, v);  // z = 1
        norms[k] = ray_C.norm();
        const Vec3 d_W = R_WC * (ray_C / norms[k]);
        packet.ray.org_x[k] = static_cast<float>(o_W.x());
        packet.ray.org_y[k] = static_cast<float>(o_W.y());
        packet.ray.org_z[k] = static_cast<float>(o_W.z());
        packet.ray.dir_x[k] = static_cast<float>(d_W.x());
        packet.ray.dir_y[k] = static_cast<float>(d_W.y());
        packet.ray.dir_z[k] = static_cast<float>(d_W.z());
        packet.ray.tnear[k] = 0.0f;
        packet.ray.tfar[k] = max_range;
        packet.ray.time[k] = 0.0f;
        packet.ray.mask[k] = 0xFFFFFFFFu;
        packet.ray.id[k] = static_cast<unsigned>(k);
        packet.ray.flags[k] = 0;
        packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        packet.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect8(valid, scene, &context, &packet);
      for (int k = 0; k < 8; ++k) {
        if (valid[k] == 0 || packet.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) continue;
        store(u0 + k % kTileW, v0 + k / kTileW, packet.ray.tfar[k], norms[k]);
      }
    }
  }
  return image;
}

}  // namespace real::sim
