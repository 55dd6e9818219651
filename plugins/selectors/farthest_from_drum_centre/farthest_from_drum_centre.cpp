// Selector `farthest_from_drum_centre` (the paper's recovery rule, section III-B): of the
// candidate frames on the misplaced cloth, the one farthest from the drum centre, i.e. the part
// of the cloth that hangs out the most; pushing it toward the centre takes the rest along.
// Beyond the paper, the ring check (common/ring_check.hpp): candidates whose open jaws would land
// on the door ring's face rank after the rest, and when every candidate would, the frame ends
// with nothing to grasp so that the descriptor's fallback (over_the_lip) stands in.
#include "common/region_pose.hpp"
#include "common/ring_check.hpp"

#include <crease/param_struct.hpp>

#include <algorithm>
#include <optional>

using namespace crease;

namespace {
struct Params : selectors::RingParams {
  double min_height = 0.0;
  template <class A>
  void describe(A& a) {
    a.real("min_height", min_height, "m", 0.0, 1.0, "candidates closer than this to the machine front are not grasps");
    RingParams::describe(a);
  }
};
}  // namespace

class FarthestFromDrumCentre final : public Stage {
 public:
  static PluginInfo info() {
    return {"farthest_from_drum_centre",
            PluginKind::selector,
            "The paper's recovery rule: the candidate pose farthest from the drum centre (beyond it: candidates whose open "
            "jaws land on the door ring rank last; all of them: nothing to grasp, for the fallback)",
            {port<Cloud>("cloud", "organised cloud (for the debug picture)"), port<PoseList>("poses", "candidate poses"),
             port<Transform>("drum", "drum frame in the camera (origin = drum centre)"),
             port<Polygon>("opening", "the door opening's edge on the machine front (for the ring check)", true)},
            selectors::ranked_grasp_outputs(),
            param_specs<Params>()};
  }
  void configure(const ParamValues& p) override { p_ = read_params<Params>(p); }
  void process(StageContext& ctx) override {
    const auto& poses = ctx.input<PoseList>("poses").poses;
    const Transform& drum = ctx.input<Transform>("drum");
    const Eigen::Vector3d centre = drum.origin();
    const Polygon* opening = ctx.optional_input<Polygon>("opening");
    std::optional<selectors::DoorRing> ring;
    if (p_.avoid_ring && opening) ring = selectors::door_ring(*opening, -drum.z_axis());  // drum z: into the drum
    PoseList clear, on_ring;
    for (const auto& g : poses) {
      if (g.height_above_floor_m < p_.min_height) continue;
      GraspPose r = g;
      r.score = (g.position - centre).norm();
      (ring && selectors::lands_on_ring(*ring, g, p_) ? on_ring : clear).poses.push_back(r);
    }
    if (clear.poses.empty() && on_ring.poses.empty())
      return ctx.end_frame("nothing_to_grasp", "no candidate lies at least min_height in front of the machine");
    if (clear.poses.empty())
      return ctx.end_frame("nothing_to_grasp", "every candidate's open jaws (" + std::to_string(on_ring.poses.size()) +
                                                   ") would land on the door ring's face");
    auto farther = [](const GraspPose& a, const GraspPose& b) { return a.score > b.score; };
    std::stable_sort(clear.poses.begin(), clear.poses.end(), farther);
    std::stable_sort(on_ring.poses.begin(), on_ring.poses.end(), farther);
    PoseList ranked = clear;
    ranked.poses.insert(ranked.poses.end(), on_ring.poses.begin(), on_ring.poses.end());
    const GraspPose g = ranked.poses.front();
    selectors::draw_choice(ctx, ctx.input<Cloud>("cloud"), g);
    ctx.output("grasp", g);
    ctx.output("ranked", std::move(ranked));
  }

 private:
  Params p_;
};
CREASE_PLUGIN(FarthestFromDrumCentre)
