#include <crease/error.hpp>
#include <crease/geometry.hpp>
#include <crease/types.hpp>
#include <gtest/gtest.h>

using namespace crease;

TEST(Types, CloudCheckRefusesBadClouds) {
  Cloud c;
  c.origin = "x.pcd";
  EXPECT_THROW(c.check(), InputError);
  c.width = 2;
  c.height = 2;
  c.points.assign(3, Eigen::Vector3f::Zero());
  try {
    c.check();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'x.pcd': width x height = 2 x 2 does not match its 3 points"), std::string::npos);
  }
  c.points.assign(4, Eigen::Vector3f::Constant(NAN));
  EXPECT_THROW(c.check(), InputError);
  c.points[0] = Eigen::Vector3f(0, 0, 1);
  EXPECT_NO_THROW(c.check());
}

TEST(Types, GraspFrameIsRightHandedAndOrthonormal) {
  auto g = GraspPose::from_axes({0, 0, 1}, {0, 0, 2}, {1, 1, 0.5});
  EXPECT_NEAR((g.rotation.transpose() * g.rotation - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
  EXPECT_NEAR(g.rotation.determinant(), 1.0, 1e-12);
  EXPECT_NEAR(g.sliding_axis().dot(Eigen::Vector3d(1, 1, 0).normalized()), 1.0, 1e-12);
  EXPECT_NEAR((g.closing_axis() - g.sliding_axis().cross(g.approach_axis())).norm(), 0, 1e-12);
}

TEST(Types, PlaneSignedDistanceAndBasis) {
  Plane p{Eigen::Vector3d(0, 0, 1), -1.0};
  EXPECT_DOUBLE_EQ(p.signed_distance({3, 4, 3}), 2.0);
  Eigen::Vector3d u, v;
  p.basis(u, v);
  EXPECT_NEAR(u.cross(v).dot(p.normal), 1.0, 1e-12);
}

TEST(Types, PinholeRecoveredFromOrganisedCloud) {
  Cloud c;
  c.width = 40;
  c.height = 30;
  for (int r = 0; r < 30; ++r)
    for (int k = 0; k < 40; ++k) {
      float z = 1.0f + 0.01f * (k % 5);
      c.points.emplace_back((k + 0.5f - 20.f) / 50.f * z, (r + 0.5f - 15.f) / 55.f * z, z);
    }
  auto K = estimate_pinhole(c);
  ASSERT_TRUE(K);
  EXPECT_NEAR(K->fx, 50, 1e-3);
  EXPECT_NEAR(K->fy, 55, 1e-3);
  EXPECT_NEAR(K->cx, 20, 1e-3);
  EXPECT_NEAR(K->cy, 15, 1e-3);
}

TEST(Types, NearestName) {
  EXPECT_EQ(nearest_name("bnn", {"bin", "normals"}), "bin");
  EXPECT_EQ(nearest_name("zzzzzzzz", {"bin", "normals"}), "");
}
