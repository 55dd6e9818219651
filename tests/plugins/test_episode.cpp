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

// A shirt held a quarter of the way in from a corner trails most of its length over the lip when
// it is carried in and lowered to the drum's floor, and that part's weight drags it out. Rising
// inside the drum before letting go (the task's `feed`) lifts the part inside off the floor and
// draws some of the trailing part in after it. Same machine, hold and seed: only the motion at
// depth differs. In the sound machine (session 20) the gain is 8 points inside and 13 fewer
// hanging (0.12 -> 0.20 inside, 0.75 -> 0.62 hanging); in the leaking one, where the shirt caught in
// the panel, it looked like 30 and more. Over eight holds of the shirt: 0 to 35 points more inside,
// never less (docs/09, "The machine leaked").
TEST(Episode, RisingInsideTheDrumBeforeLettingGoDrawsTheTrailingPartIn) {
  const Truth empty = empty_machine(5);
  const int quarter = 15 * 61 + 15;  // the shirt's nodes: 61 x 61, 1 cm apart
  const LoadUpdate lowered = load_into_machine(empty, "shirt", 0.36, 11, "lowered", quarter);
  const LoadUpdate fed = load_into_machine(empty, "shirt", 0.36, 11, "fed", quarter, 0.24);
  EXPECT_GT(lowered.hanging, 0.5) << "lowered: inside " << lowered.inside;
  EXPECT_GT(fed.inside, lowered.inside + 0.05) << "lowered " << lowered.inside << ", fed " << fed.inside;
  EXPECT_LT(fed.hanging, lowered.hanging - 0.08) << "lowered " << lowered.hanging << ", fed " << fed.hanging;
  EXPECT_GT(fed.hanging, 0.3) << "a shirt held this far off its middle still hangs out: the door step's job";
  EXPECT_GT(fed.simulated_s, lowered.simulated_s) << "the rise takes time";
}
