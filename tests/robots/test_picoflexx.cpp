// The PicoFlexx sensor model: lens round trip, exact depth of known geometry, the noise level of
// the recordings, invalid pixels, determinism.
#include <crease/error.hpp>
#include <crease/picoflexx/sensor.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

using namespace crease;
using namespace crease::picoflexx;

namespace {
// A square plane facing the camera at distance z (optical frame), tilted by `tilt` about x.
struct Quad {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> t;
};
Quad plane_at(double z, double tilt = 0, double half = 2.0, int n = 80) {
  Quad p;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      p.v.push_back(Eigen::Vector3d(0, 0, z) + R * Eigen::Vector3d(-half + 2 * half * i / n, -half + 2 * half * j / n, 0));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j;
      p.t.push_back({a, a + n + 1, a + 1});
      p.t.push_back({a + 1, a + n + 1, a + n + 2});
    }
  return p;
}
Sensor default_sensor(const std::string& mode = "MODE_9_5FPS_2000") { return Sensor({}, {}, use_case(mode)); }
}  // namespace

TEST(PicoFlexx, UseCasesAreTheDocumentedOnesAndUnknownListsThem) {
  EXPECT_EQ(use_cases().size(), 7u);
  EXPECT_EQ(use_case("MODE_5_45FPS_500").fps, 45);
  try {
    use_case("MODE_FAST");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("MODE_9_5FPS_2000"), std::string::npos) << e.what();
  }
}

TEST(PicoFlexx, RaysAndProjectionRoundTripThroughTheDistortion) {
  const Sensor s = default_sensor();
  const Intrinsics k;
  double worst = 0;
  for (int v = 0; v < k.height; v += 10)
    for (int u = 0; u < k.width; u += 10) {
      const Eigen::Vector2d px = s.project(s.rays()[static_cast<std::size_t>(v * k.width + u)]);
      worst = std::max(worst, (px - Eigen::Vector2d(u, v)).norm());
    }
  EXPECT_LT(worst, 1e-3) << "pixels";
  // The principal point looks straight ahead.
  const Eigen::Vector2d c = s.project({0, 0, 1});
  EXPECT_NEAR(c.x(), k.cx, 1e-9);
  EXPECT_NEAR(c.y(), k.cy, 1e-9);
}

TEST(PicoFlexx, IdealDepthOfAPlaneIsExact) {
  const Sensor s = default_sensor();
  const Quad p = plane_at(0.55);
  const auto z = s.ideal_depth({{&p.v, &p.t, 0.5}});
  std::size_t hit = 0;
  for (float d : z)
    if (std::isfinite(d)) {
      ++hit;
      ASSERT_NEAR(d, 0.55, 1e-6);
    }
  EXPECT_EQ(hit, z.size()) << "a plane filling the view covers every pixel";
}

TEST(PicoFlexx, NoiseMatchesTheRecordingsAndGrowsWithDistance) {
  const Sensor s = default_sensor();
  auto measured_sigma = [&](double z) {
    const Quad p = plane_at(z);
    const Cloud c = s.render({{&p.v, &p.t, 0.5}}, 3);
    double sum2 = 0, reported = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!c.valid(i)) continue;
      const double range_error = c.points[i].norm() - z * s.rays()[i].norm();
      sum2 += range_error * range_error;
      reported += c.noise[i];
      ++n;
    }
    EXPECT_GT(n, c.size() * 9 / 10);
    return std::make_pair(std::sqrt(sum2 / n), reported / n);
  };
  const auto [near_sigma, near_reported] = measured_sigma(0.5);
  const auto [far_sigma, far_reported] = measured_sigma(1.0);
  // ~1.6 mm at 0.5 m on axis (the recordings' median); off-axis pixels are a little noisier.
  EXPECT_GT(near_sigma, 0.0015);
  EXPECT_LT(near_sigma, 0.0022);
  EXPECT_NEAR(near_reported, near_sigma, 0.15 * near_sigma) << "the noise field states the actual spread";
  EXPECT_GT(far_sigma, 1.7 * near_sigma);
  EXPECT_GT(far_reported, near_reported);
  // A shorter exposure is noisier.
  const Sensor fast = default_sensor("MODE_5_45FPS_500");
  const Quad p = plane_at(0.5);
  const Cloud c = fast.render({{&p.v, &p.t, 0.5}}, 3);
  double reported = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.valid(i)) reported += c.noise[i], ++n;
  EXPECT_GT(reported / n, 2.5 * near_reported);
}

TEST(PicoFlexx, GrazingSurfacesAndDepthEdgesGiveInvalidAndFlyingPixels) {
  const Sensor s = default_sensor();
  const Quad grazing = plane_at(1.0, 1.50);  // 86 deg from the view direction
  const Cloud g = s.render({{&grazing.v, &grazing.t, 0.5}}, 1);
  // Near the centre row the rays meet the plane at ~86 deg: beyond the 80 deg limit.
  std::size_t centre_valid = 0, centre = 0;
  for (int v = 80; v < 95; ++v)
    for (int u = 90; u < 130; ++u, ++centre) centre_valid += g.valid(static_cast<std::size_t>(v * 224 + u));
  EXPECT_LT(centre_valid, centre / 10);
  // A small near square in front of a far wall: its outline has invalid and mixed pixels.
  const Quad wall = plane_at(1.0);
  const Quad box = plane_at(0.5, 0, 0.06, 6);
  const Cloud c = s.render({{&wall.v, &wall.t, 0.5}, {&box.v, &box.t, 0.5}}, 1);
  std::size_t flying = 0, invalid = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!c.valid(i)) { ++invalid; continue; }
    const double r = c.points[i].norm() / s.rays()[i].norm();  // depth along z
    if (r > 0.55 && r < 0.95) ++flying;
  }
  EXPECT_GT(flying, 5u);
  EXPECT_GT(invalid, 5u);
  EXPECT_EQ(c.width, 224u);
  EXPECT_EQ(c.height, 171u);
  EXPECT_EQ(c.frame_id, "pico_flexx_optical_frame");
  EXPECT_EQ(c.intensity.size(), c.size());
  EXPECT_EQ(c.gray.size(), c.size());
}

TEST(PicoFlexx, SameSeedSameCloudOtherSeedOtherNoise) {
  const Sensor s = default_sensor();
  const Quad p = plane_at(0.6, 0.3);
  const Cloud a = s.render({{&p.v, &p.t, 0.5}}, 11), b = s.render({{&p.v, &p.t, 0.5}}, 11), c = s.render({{&p.v, &p.t, 0.5}}, 12);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.points.data(), b.points.data(), a.size() * sizeof(Eigen::Vector3f)), 0);
  EXPECT_NE(std::memcmp(a.points.data(), c.points.data(), a.size() * sizeof(Eigen::Vector3f)), 0);
}
