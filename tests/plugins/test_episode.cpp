// Multi-grasp episodes (plugins/sim/src/episode.cpp): the scene a grasp or a load leaves behind.
#include <crease/error.hpp>
#include <crease/sim/episode.hpp>
#include <crease/sim/scripted.hpp>
#include <gtest/gtest.h>

#include <algorithm>

using namespace crease;
using namespace crease::sim;

namespace {
Truth two_cloth_bin(std::uint64_t seed) {
  SceneSpec s;
  s.kind = SceneKind::bin;
  s.cloths = {"small_towel", "towel"};
  s.seed = seed;
  return World::generate(s)->truth();
}
// The 90th percentile of the node displacements (a loose edge may droop a little further).
double moved(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  std::vector<double> d;
  for (std::size_t i = 0; i < a.size(); ++i) d.push_back((a[i] - b[i]).norm());
  std::sort(d.begin(), d.end());
  return d[d.size() * 9 / 10];
}
}  // namespace

// A grasp that holds a cloth takes it out of the bin; the rest stay, settled. An empty grasp
// changes nothing but the scene's name.
TEST(Episode, ALiftedClothLeavesTheBinAndAnEmptyGraspLeavesItAsItWas) {
  const Truth bin = two_cloth_bin(21);
  ASSERT_EQ(bin.cloth_names.size(), 2u);
  JudgeParams P;
  P.lift_height_m = 0.6;
  int lifted_scenes = 0;
  for (int which = 0; which < 3 && lifted_scenes == 0; ++which) {
    const auto g = scripted_grasp(bin, ScriptedClass::ridge_across, which);
    if (!g) break;
    const JudgeOutcome o = judge_grasp(bin, g->pose_W, P);
    ASSERT_EQ(o.cloth_nodes_after.size(), 2u);
    const BinUpdate u = bin_after_grasp(bin, o, "pick1");
    EXPECT_EQ(u.lifted.size() + u.dropped.size() + u.scene.cloth_names.size(), 2u);
    EXPECT_EQ(u.scene.spec.state, "pick1");
    EXPECT_NE(u.scene.spec.id(), bin.spec.id());
    if (o.success) {
      ++lifted_scenes;
      ASSERT_GE(u.lifted.size(), 1u);
      EXPECT_NE(std::find(u.lifted.begin(), u.lifted.end(), bin.cloth_names[static_cast<std::size_t>(o.grasped_cloth)]), u.lifted.end());
      // What is left lies in the bin, below the rim.
      for (const auto& c : u.scene.cloth_nodes) EXPECT_LT(fraction_above(c, bin.bin->rim_z), 0.05);
    }
  }
  EXPECT_EQ(lifted_scenes, 1) << "none of three ridge grasps lifted a cloth out of this bin";
  const auto empty = scripted_grasp(bin, ScriptedClass::empty, 0);
  ASSERT_TRUE(empty);
  const JudgeOutcome o = judge_grasp(bin, empty->pose_W, P);
  EXPECT_EQ(o.anchored_nodes, 0);
  const BinUpdate u = bin_after_grasp(bin, o, "pick2");
  EXPECT_TRUE(u.lifted.empty());
  ASSERT_EQ(u.scene.cloth_names.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) EXPECT_LT(moved(u.scene.cloth_nodes[i], bin.cloth_nodes[i]), 0.01) << "cloth " << i;
}

// A cloth carried into the drum ends mostly inside; a second one joins it. Each load is a new
// scene state of the same machine.
TEST(Episode, ClothsLoadedIntoTheMachineGoIntoTheDrum) {
  const Truth empty = empty_machine(3);
  ASSERT_TRUE(empty.machine);
  EXPECT_TRUE(empty.cloth_names.empty());
  const LoadUpdate a = load_into_machine(empty, "small_towel", 0.25, 1, "load1");
  ASSERT_EQ(a.scene.cloth_names.size(), 1u);
  EXPECT_GT(a.inside, 0.3);
  EXPECT_LE(a.inside + a.hanging, 1.0 + 1e-9);
  EXPECT_EQ(hanging_fractions(a.scene).size(), 1u);
  EXPECT_DOUBLE_EQ(hanging_fractions(a.scene)[0], a.hanging);
  const LoadUpdate b = load_into_machine(a.scene, "small_towel", 0.25, 2, "load2", 31 * 15 + 15);  // held mid-sheet
  ASSERT_EQ(b.scene.cloth_names.size(), 2u);
  EXPECT_EQ(b.scene.cloth_names[1], "small_towel");
  EXPECT_GT(b.inside, 0.9) << "a towel held mid-sheet goes in whole";
  EXPECT_GT(fraction_inside_drum(*b.scene.machine, b.scene.cloth_nodes[0]), 0.3) << "the first cloth stays in";
  EXPECT_GT(b.simulated_s, 1.0);
  // A changed scene cannot be regenerated from its id: it must be read from where it was saved.
  EXPECT_THROW(cached_scene(b.scene.spec), Error);
}

// A robot's load follows the path it is given: a small towel held mid-sheet and carried 30 cm
// into the drum ends inside; the same towel carried only to 20 cm in front of the door ends with
// nothing inside. A path of one point is refused.
TEST(Episode, AClothCarriedAlongAPathGoesWhereThePathGoes) {
  const Truth empty = empty_machine(3);
  const auto& m = *empty.machine;
  const Eigen::Vector3d O = m.opening_centre_W, out = m.front_normal_W, up = Eigen::Vector3d::UnitZ();
  const double dt = 0.01;
  auto line = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double seconds, std::vector<Eigen::Vector3d>& path) {
    const int n = static_cast<int>(seconds / dt);
    for (int i = path.empty() ? 0 : 1; i <= n; ++i) path.push_back(a + (b - a) * (static_cast<double>(i) / n));
  };
  const Eigen::Vector3d above = O + out * 0.15 + up * 0.15, front = O + out * 0.10;
  std::vector<Eigen::Vector3d> in, stays_out;
  line(above, front, 0.5, in);
  line(front, O - out * (m.panel_thickness_m + 0.30) - up * 0.06, 1.5, in);
  line(above, O + out * 0.20, 0.8, stays_out);
  const int mid = 31 * 15 + 15;
  const LoadUpdate a = load_along_path(empty, "small_towel", in, dt, "in", mid);
  EXPECT_GT(a.inside, 0.9) << "carried 30 cm in by the middle";
  const LoadUpdate b = load_along_path(empty, "small_towel", stays_out, dt, "out", mid);
  EXPECT_EQ(b.inside, 0.0) << "never carried through the door";
  EXPECT_GT(a.simulated_s, 2.0 + 1.9);
  EXPECT_THROW(load_along_path(empty, "small_towel", {above}, dt, "one"), Error);
}

// A shirt held by a corner trails most of its length over the lip when it is carried in and
// lowered to the drum's floor, and that part's weight drags it back out. Rising inside the drum
// before letting go (the task's `feed`) lifts the part inside off the floor and draws some of the
// trailing part in after it. Same machine, hold and seed: only the motion at depth differs. With
// friction on the lip (session 21): 0.36 -> 0.78 inside, 0.39 -> 0.03 hanging. On the icy lip of
// session 20 a shirt held a quarter in from a corner gained 8 points; it now goes in whole either
// way (docs/09, "The lip was ice").
TEST(Episode, RisingInsideTheDrumBeforeLettingGoDrawsTheTrailingPartIn) {
  const Truth empty = empty_machine(5);
  const int corner = 0;  // the shirt's nodes: 61 x 61, 1 cm apart; 0.85 m to the far corner
  const LoadUpdate lowered = load_into_machine(empty, "shirt", 0.36, 12, "lowered", corner);
  const LoadUpdate fed = load_into_machine(empty, "shirt", 0.36, 12, "fed", corner, 0.24);
  EXPECT_GT(lowered.hanging, 0.25) << "lowered: inside " << lowered.inside;
  EXPECT_GT(fed.inside, lowered.inside + 0.2) << "lowered " << lowered.inside << ", fed " << fed.inside;
  EXPECT_LT(fed.hanging, lowered.hanging - 0.2) << "lowered " << lowered.hanging << ", fed " << fed.hanging;
  EXPECT_GT(fed.simulated_s, lowered.simulated_s) << "the rise takes time";
}

// The door ring's lip holds cloth by friction. A shirt released 36 cm in by a hold 0.64 m from its
// farthest corner has most of its length behind the lip; it stays there, and 3 s later it is where
// it was. When the machine pass lifted every resting node on the ring out of Bullet's contact
// (session 20), the same load was 20% inside when the hand let go and slid out to 0% within 6 s,
// as over ice; Bullet alone keeps 89% in (docs/simulation.md, "The lip was ice").
TEST(Episode, AShirtLeftMostlyBehindTheLipStaysInTheDrum) {
  const Truth empty = empty_machine(5);
  const int quarter = 15 * 61 + 15;
  const LoadUpdate u = load_into_machine(empty, "shirt", 0.36, 11, "fed", quarter, 0.24);
  EXPECT_GT(u.inside, 0.8) << "hanging " << u.hanging;
  auto w = World::restore(u.scene);
  w->step(static_cast<int>(3.0 / World::kStep));
  const auto later = w->cloth_nodes().back();
  EXPECT_NEAR(fraction_inside_drum(*u.scene.machine, later), u.inside, 0.05) << "it slides";
  EXPECT_EQ(fraction_in_machine_solid(*u.scene.machine, later), 0.0) << "and none of it is in the ring or the panel";
}
