#pragma once
// Shared by the truth-reading selectors (sheet_interior_oracle, cloth_outline_oracle): measuring
// instruments that re-rank another selector's candidates with the simulator's truth, to tell what
// a perfect cue would be worth before anyone builds one. They refuse frames with no saved
// simulated scene, pass a fallback's grasp through, and put their choice first in `ranked`.
#include <crease/error.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>
#include <crease/sim/scene.hpp>

#include <string>
#include <vector>

namespace crease::selectors {

/// The oracles' shared parameter (crease/param_struct.hpp): the selector's rule stays in charge of
/// height, and an oracle only chooses among candidates nearly as high as the selector's choice.
struct TruthRerankParams {
  double max_drop = 0.02;
  template <class A>
  void describe(A& a) {
    a.real("max_drop", max_drop, "m", 0.0, 0.2,
           "candidates more than this lower above the floor than the selector's choice are not considered (its rule stays "
           "in charge of height)");
  }
};

inline std::vector<PortSpec> truth_rerank_inputs() {
  return {port<SceneRef>("scene", "the simulated scene the frame was rendered from (the truth this oracle reads)"),
          port<GraspPose>("grasp", "the selector's choice (passed through when it ranked nothing: a fallback's grasp)"),
          port<PoseList>("ranked", "the selector's candidates, best first", true)};
}
inline std::vector<PortSpec> truth_rerank_outputs(const std::string& choice_report) {
  return {port<GraspPose>("grasp", "the chosen grasp frame"),
          port<PoseList>("ranked", "the candidates best first, the chosen one first, the others in the selector's order"),
          port<Report>("choice", choice_report)};
}

/// The frame's simulated truth; a frame without one (a recording) is refused, saying why.
inline sim::Truth frame_truth(StageContext& ctx, const std::string& stage) {
  const SceneRef* scene = ctx.optional_input<SceneRef>("scene");
  if (!scene || scene->directory.empty())
    throw StageError(stage + " reads the simulator's truth, but frame '" + ctx.frame().name +
                     "' has no saved simulated scene (a recording?): it is a measuring instrument for simulated runs only");
  return sim::load_truth(scene->directory);
}

/// The selector's ranked candidates, or null after writing the outputs for a fallback's grasp
/// (nothing ranked: nothing to re-rank).
inline const std::vector<GraspPose>* ranked_or_pass_through(StageContext& ctx) {
  const PoseList* list = ctx.optional_input<PoseList>("ranked");
  if (list && !list->poses.empty()) return &list->poses;
  ctx.output("grasp", ctx.input<GraspPose>("grasp"));
  ctx.output("ranked", PoseList{{ctx.input<GraspPose>("grasp")}});
  Report r;
  r.set("rank_chosen", -1.0);
  ctx.output("choice", std::move(r));
  return nullptr;
}

/// Writes the choice first, then the others in the selector's order.
inline void output_reranked(StageContext& ctx, const std::vector<GraspPose>& ranked, std::size_t chosen, Report report) {
  PoseList out;
  out.poses.push_back(ranked[chosen]);
  for (std::size_t k = 0; k < ranked.size(); ++k)
    if (k != chosen) out.poses.push_back(ranked[k]);
  report.set("rank_chosen", static_cast<double>(chosen));
  ctx.output("grasp", out.poses.front());
  ctx.output("ranked", std::move(out));
  ctx.output("choice", std::move(report));
}

}  // namespace crease::selectors
