#include "wrinkle_path.hpp"

#include <crease/error.hpp>

#include <gtest/gtest.h>

#include <functional>

using namespace crease;
using namespace crease::wrinkle;

TEST(VonMises, MatchesTheClosedForm) {
  // I0(1) = 1.2660658777520082
  EXPECT_NEAR(von_mises(M_PI, M_PI, 1.0), std::exp(1.0) / (2 * M_PI * 1.2660658777520082), 1e-12);
  EXPECT_NEAR(von_mises(0.0, M_PI, 1.0), std::exp(-1.0) / (2 * M_PI * 1.2660658777520082), 1e-12);
  EXPECT_NEAR(von_mises(1.0, 0.0, 0.0), 1.0 / (2 * M_PI), 1e-12);  // kappa 0 = uniform
  EXPECT_GT(von_mises(M_PI, M_PI, 1.0), von_mises(M_PI / 2, M_PI, 1.0));  // straight on wins
}

TEST(VonMises, TurnAngle) {
  Eigen::Vector3d prev(0, 0, 0), last(1, 0, 0);
  EXPECT_NEAR(turn_angle(prev, last, {2, 0, 0}), M_PI, 1e-12);      // straight on
  EXPECT_NEAR(turn_angle(prev, last, {1, 1, 0}), M_PI / 2, 1e-12);  // right angle
  EXPECT_NEAR(turn_angle(prev, last, {0, 0, 0}), 0.0, 1e-12);       // back
}

namespace {
Graph chain_graph(const std::vector<Eigen::Vector3d>& pos, const std::vector<double>& intensity,
                  const std::vector<std::pair<int, int>>& edges) {
  Graph g;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    Graph::Node n;
    n.position = n.projected = pos[i];
    n.intensity = intensity[i];
    g.nodes.push_back(n);
  }
  g.edges = edges;
  label_components(g);
  return g;
}
}  // namespace

TEST(Paths, GrowsBothWaysFromTheMostIntenseNode) {
  // A straight chain 0-1-2-3-4, most intense in the middle.
  Graph g = chain_graph({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}}, {1, 2, 5, 2, 1}, {{0, 1}, {1, 2}, {2, 3}, {3, 4}});
  auto paths = build_paths(g, {});
  ASSERT_EQ(paths.size(), 1u);
  ASSERT_EQ(paths[0].size(), 5u);
  // Merged at the start node: one half reversed, then the other.
  EXPECT_EQ(paths[0][2], 2);
  EXPECT_TRUE((paths[0] == std::vector<int>{0, 1, 2, 3, 4}) || (paths[0] == std::vector<int>{4, 3, 2, 1, 0}));
}

TEST(Paths, PrefersGoingStraightOverAMoreIntenseTurn) {
  // From 0->1, candidates: 2 straight on (intensity 1) and 3 at a right angle (intensity 1.2).
  // Straight: 1 * f(pi) = 0.342; turn: 1.2 * f(pi/2) = 1.2 * 0.1257 = 0.151.
  Graph g = chain_graph({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {1, 1, 0}}, {10, 5, 1, 1.2}, {{0, 1}, {1, 2}, {1, 3}});
  auto p = build_paths(g, {});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], (std::vector<int>{0, 1, 2}));
}

TEST(Paths, StopsWhenAllCandidatesScoreZero) {
  Graph g = chain_graph({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}}, {3, 2, 0, 1}, {{0, 1}, {1, 2}, {2, 3}});
  auto p = build_paths(g, {});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], (std::vector<int>{0, 1}));  // node 2 scores 0: growth stops before it
  PathRules strict;
  strict.min_score = 10.0;  // nothing beats it: the path is the start and its best neighbour
  EXPECT_EQ(build_paths(g, strict)[0].size(), 2u);
}

TEST(Paths, OnePathPerComponentAndNoRevisits) {
  Graph g = chain_graph({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {10, 0, 0}, {11, 0, 0}}, {1, 2, 3, 4, 1, 2},
                        {{0, 1}, {1, 2}, {2, 3}, {0, 3}, {4, 5}});
  EXPECT_EQ(g.component_count, 2);
  auto p = build_paths(g, {});
  ASSERT_EQ(p.size(), 2u);
  for (const auto& path : p) {
    std::vector<int> s = path;
    std::sort(s.begin(), s.end());
    EXPECT_EQ(std::unique(s.begin(), s.end()), s.end());  // no node twice
  }
  EXPECT_EQ(p[0].size(), 4u);  // the square is walked around
  EXPECT_EQ(p[1].size(), 2u);
}

TEST(Splines, InterpolatesTheNodesWithDegreeTwo) {
  std::vector<Eigen::Vector3d> pts = {{0, 0, 0}, {1, 0.5, 0}, {2, 0, 0.1}, {3, -0.5, 0}};
  Spline s = fit_spline(pts, 2, 7);
  EXPECT_EQ(s.id, 7);
  EXPECT_EQ(s.degree, 2);
  for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_NEAR((s.evaluate(s.node_parameters[i]) - pts[i]).norm(), 0, 1e-9);
  // Derivative against a finite difference.
  double u = 0.4, h = 1e-6;
  EXPECT_NEAR((s.derivative(u) - (s.evaluate(u + h) - s.evaluate(u - h)) / (2 * h)).norm(), 0, 1e-5);
  Spline line = fit_spline({{0, 0, 0}, {1, 1, 0}}, 2, 0);
  EXPECT_EQ(line.degree, 1);  // too few points for degree 2
  EXPECT_THROW(fit_spline({{0, 0, 0}}, 2, 0), Error);
}

TEST(Splines, ClosestParameterOnProjection) {
  Spline s = fit_spline({{0, 0, 1}, {1, 0, 1.2}, {2, 0, 1}}, 2, 0);
  Plane pl{Eigen::Vector3d(0, 0, 1), 0.0};
  double u = closest_parameter_projected(s, pl, {1, 0.3, 5}, 1000);
  EXPECT_NEAR(s.evaluate(u).x(), 1.0, 5e-3);
}

namespace {
// A height field sampled every 3 mm on the plane z = 0 (normal up), within 5 cm of the origin.
std::vector<std::pair<Eigen::Vector3d, float>> height_field(const std::function<double(double, double)>& h) {
  std::vector<std::pair<Eigen::Vector3d, float>> pts;
  for (double x = -0.05; x <= 0.05; x += 0.003)
    for (double y = -0.05; y <= 0.05; y += 0.003) pts.emplace_back(Eigen::Vector3d(x, y, 0), static_cast<float>(h(x, y)));
  return pts;
}
double degrees_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180 / M_PI;
}
}  // namespace

// Known answers: on a ridge 2 cm high and 2 cm wide running at 30 deg, the crest direction is
// found within 3 deg whatever the hint (the spline's tangent, here 40 deg or 90 deg off), at the
// crest and 5 mm beside it; a dome, a flat patch and a valley have no crest; too few points, none.
TEST(Crest, DirectionOfARidgeWhateverTheHintAndNoneOnADomeAFlatOrAValley) {
  Plane floor;
  floor.normal = Eigen::Vector3d::UnitZ();
  floor.offset = 0;
  const double a = 30 * M_PI / 180;
  const Eigen::Vector3d along(std::cos(a), std::sin(a), 0), across(-std::sin(a), std::cos(a), 0);
  const auto ridge = height_field([&](double x, double y) {
    const double d = Eigen::Vector3d(x, y, 0).dot(across);
    return 0.02 * std::exp(-d * d / (2 * 0.01 * 0.01));
  });
  for (const double hint_deg : {70.0, 120.0})
    for (const double offset : {0.0, 0.005}) {
      const Eigen::Vector3d hint(std::cos(hint_deg * M_PI / 180), std::sin(hint_deg * M_PI / 180), 0);
      const auto d = wrinkle::crest_direction(ridge, floor, offset * across, hint, 0.025, 15.0);
      ASSERT_TRUE(d) << "hint " << hint_deg << " deg, " << offset << " m beside the crest";
      EXPECT_LT(degrees_between(*d, along), 3.0) << "hint " << hint_deg << " deg, " << offset << " m beside the crest";
      EXPECT_NEAR(d->z(), 0.0, 1e-9) << "in the plane";
      EXPECT_GT(d->dot(hint), 0.0) << "on the hint's side";
    }
  const Eigen::Vector3d hint = Eigen::Vector3d::UnitX();
  const auto dome = height_field([](double x, double y) { return 0.02 * std::exp(-(x * x + y * y) / (2 * 0.015 * 0.015)); });
  EXPECT_FALSE(wrinkle::crest_direction(dome, floor, Eigen::Vector3d::Zero(), hint, 0.025, 15.0)) << "a round dome has no crest";
  const auto flat = height_field([](double x, double y) { return 0.004 + 0.1 * x + 0.05 * y; });
  EXPECT_FALSE(wrinkle::crest_direction(flat, floor, Eigen::Vector3d::Zero(), hint, 0.025, 15.0)) << "a tilted flat patch";
  const auto valley = height_field([&](double x, double y) {
    const double d = Eigen::Vector3d(x, y, 0).dot(across);
    return 0.02 - 0.02 * std::exp(-d * d / (2 * 0.01 * 0.01));
  });
  EXPECT_FALSE(wrinkle::crest_direction(valley, floor, Eigen::Vector3d::Zero(), hint, 0.025, 15.0)) << "a valley curves up";
  const auto sparse = std::vector<std::pair<Eigen::Vector3d, float>>(ridge.begin(), ridge.begin() + 11);
  EXPECT_FALSE(wrinkle::crest_direction(sparse, floor, sparse.front().first, hint, 0.025, 15.0)) << "11 points cannot fix 6 coefficients";
}

// Known answers: on an exact quadric h = 0.01 + 0.2 u - 30 u^2 + 10 uv + 25 v^2 (1/m), the
// Hessian in the (u, v) basis is [[-60, 10], [10, 50]]; turned 90 deg (first axis = v), the
// curvature along the first axis is v's, 50; the sign of the off-diagonal follows the basis
// (v, -u). Fewer than 12 points fix no quadric.
TEST(HeightHessian, ExactOnAQuadricInTheBasisOfTheFirstAxis) {
  Plane floor;
  floor.normal = Eigen::Vector3d::UnitZ();
  floor.offset = 0;
  const auto quadric = height_field([](double x, double y) { return 0.01 + 0.2 * x - 30 * x * x + 10 * x * y + 25 * y * y; });
  const auto H = wrinkle::height_hessian(quadric, floor, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), 0.025);
  ASSERT_TRUE(H);
  EXPECT_NEAR((*H)(0, 0), -60, 0.5);
  EXPECT_NEAR((*H)(0, 1), 10, 0.5);
  EXPECT_NEAR((*H)(1, 1), 50, 0.5);
  const auto turned = wrinkle::height_hessian(quadric, floor, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 2, 0.3), 0.025);
  ASSERT_TRUE(turned) << "a first axis out of the plane is projected on it";
  EXPECT_NEAR((*turned)(0, 0), 50, 0.5);
  EXPECT_NEAR((*turned)(0, 1), -10, 0.5);
  EXPECT_NEAR((*turned)(1, 1), -60, 0.5);
  const auto sparse = std::vector<std::pair<Eigen::Vector3d, float>>(quadric.begin(), quadric.begin() + 11);
  EXPECT_FALSE(wrinkle::height_hessian(sparse, floor, sparse.front().first, Eigen::Vector3d::UnitX(), 0.025));
}
