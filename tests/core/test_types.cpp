#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include <real/core/types.hpp>

using real::Vec3;

TEST_CASE("wrapAngle maps every angle into the half-open interval from -pi to pi", "[core]") {
  constexpr double kPi = 3.14159265358979323846;
  for (double a = -20.0; a <= 20.0; a += 0.37) {
    const double w = real::wrapAngle(a);
    CHECK(w > -kPi);
    CHECK(w <= kPi);
    // Same direction: the difference is a multiple of 2 pi (to rounding of fmod).
    CHECK(std::remainder(a - w, 2.0 * kPi) == Approx(0.0).margin(1e-12));
  }
  CHECK(real::wrapAngle(kPi) == Approx(kPi));
  CHECK(real::wrapAngle(-kPi) == Approx(kPi));
}

TEST_CASE("Aabb.validate names the bad corner", "[core]") {
  real::Aabb ok{Vec3(0, 0, 0), Vec3(1, 2, 3)};
  CHECK_NOTHROW(ok.validate());
  CHECK(ok.volume() == Approx(6.0));
  CHECK(ok.contains(Vec3(1, 2, 3)));
  CHECK_FALSE(ok.contains(Vec3(1, 2, 3.0001)));

  real::Aabb flat{Vec3(0, 0, 0), Vec3(1, 0, 3)};
  REQUIRE_THROWS_WITH(flat.validate("bounds"), Catch::Contains("bounds.max must exceed .min"));
  real::Aabb nan{Vec3(0, std::nan(""), 0), Vec3(1, 1, 1)};
  REQUIRE_THROWS_WITH(nan.validate("bounds"), Catch::Contains("bounds.min must be finite"));
}

TEST_CASE("FlatState.validate names the first non-finite field", "[core]") {
  real::FlatState s;
  CHECK_NOTHROW(s.validate());
  s.v_W.y() = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS_WITH(s.validate("state"), Catch::Contains("state.v_W must be finite"));
  s.v_W.y() = 0.0;
  s.yaw = std::nan("");
  REQUIRE_THROWS_WITH(s.validate("state"), Catch::Contains("state.yaw must be finite, got nan"));
}

#include <real/map/depth_image.hpp>

TEST_CASE("PinholeCamera.fromFov spans the requested field of view", "[core]") {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const auto cam = real::PinholeCamera::fromFov(90 * kDeg, 67.5 * kDeg, 640, 480, 6.0);
  CHECK(cam.horizontalFov() == Approx(90 * kDeg));
  CHECK(cam.verticalFov() == Approx(67.5 * kDeg));
  CHECK(cam.fx == Approx(320.0));
  // The edge pixels look out at just under half the field of view.
  const Vec3 r = cam.ray(639, 240);
  CHECK(std::atan2(r.x(), r.z()) == Approx(45 * kDeg).margin(0.2 * kDeg));
  REQUIRE_THROWS_WITH(real::PinholeCamera::fromFov(0, 1, 640, 480, 6.0), Catch::Contains("h_fov"));
  REQUIRE_THROWS_WITH(real::PinholeCamera::fromFov(1, 1, 0, 480, 6.0), Catch::Contains("width and height"));
}

TEST_CASE("cameraPoseFromBody points the optical axis along the body heading", "[core]") {
  const auto T_WC = real::cameraPoseFromBody(Vec3(1, 2, 3), 3.14159265358979323846 / 2);
  const Vec3 axis_W = T_WC.linear() * Vec3::UnitZ();
  CHECK(axis_W.isApprox(Vec3::UnitY(), 1e-12));
  const Vec3 right_W = T_WC.linear() * Vec3::UnitX();  // image right = body -y = world +x here
  CHECK(right_W.isApprox(Vec3::UnitX(), 1e-12));
  CHECK((T_WC * Vec3::Zero()).isApprox(Vec3(1, 2, 3)));
}
