// Selector `sheet_interior_oracle`: a measuring instrument, not a grasp rule. It re-ranks another
// selector's candidates with the simulator's truth: the first candidate (in that selector's order,
// at most `max_drop` lower than its choice) whose target lies on a sheet at least `min_from_edge`
// from the sheet's edge. No camera can do this (docs/09, "Where on the sheet the picks pinch": no
// cue in the PicoFlexx view separates candidates near a sheet's edge); a loop run with it tells
// what a perfect edge cue would be worth, before anyone builds one. Frames without a simulated
// scene are refused.
#include <crease/param_struct.hpp>

#include "../common/truth_rerank.hpp"

#include <cmath>
#include <limits>

using namespace crease;

namespace {
struct Params : selectors::TruthRerankParams {
  double min_from_edge = 0.06, node_radius = 0.012;
  template <class A>
  void describe(A& a) {
    a.real("min_from_edge", min_from_edge, "m", 0.0, 0.3,
           "a candidate whose target's sheet node lies nearer its sheet's edge than this is passed over");
    TruthRerankParams::describe(a);
    a.real("node_radius", node_radius, "m", 0.002, 0.05,
           "the target's node: the highest cloth node within this distance of it across the floor plane (world z)");
  }
};
}  // namespace

class SheetInteriorOracle final : public Stage {
 public:
  static PluginInfo info() {
    return {"sheet_interior_oracle",
            PluginKind::selector,
            "Measurement only (reads the simulator's truth): another selector's ranked candidates re-ranked so that the first one "
            "whose target lies at least min_from_edge from its sheet's edge comes first; what a perfect edge cue would be worth",
            selectors::truth_rerank_inputs(),
            selectors::truth_rerank_outputs("rank_chosen, from_edge_m of the chosen target and of the selector's, candidates_on_cloth"),
            param_specs<Params>()};
  }
  void configure(const ParamValues& p) override { p_ = read_params<Params>(p); }
  void process(StageContext& ctx) override {
    const sim::Truth t = selectors::frame_truth(ctx, "sheet_interior_oracle");
    const sim::Truth* truth = &t;
    const auto* candidates = selectors::ranked_or_pass_through(ctx);
    if (!candidates) return;
    const auto& ranked = *candidates;
    std::vector<sim::ClothKind> kinds;
    for (const auto& name : truth->cloth_names) kinds.push_back(sim::cloth_kind(name));
    // The target's sheet place: the highest node within node_radius across the floor (world z up).
    auto from_edge = [&](const GraspPose& g) {
      const Eigen::Vector3d p = truth->X_WC * g.position;
      double best_z = -std::numeric_limits<double>::infinity(), e = std::numeric_limits<double>::quiet_NaN();
      for (std::size_t c = 0; c < truth->cloth_nodes.size(); ++c)
        for (std::size_t n = 0; n < truth->cloth_nodes[c].size(); ++n) {
          const Eigen::Vector3d& x = truth->cloth_nodes[c][n];
          if ((x - p).head<2>().norm() > p_.node_radius || x.z() <= best_z) continue;
          best_z = x.z();
          e = sim::sheet_point(kinds[c], static_cast<int>(n)).from_edge_m;
        }
      return e;
    };
    std::size_t chosen = 0;
    int on_cloth = 0;
    const double first_edge = from_edge(ranked.front());
    double chosen_edge = first_edge;
    bool found = false;
    for (std::size_t k = 0; k < ranked.size(); ++k) {
      if (ranked[k].height_above_floor_m < ranked.front().height_above_floor_m - p_.max_drop) continue;
      const double e = k == 0 ? first_edge : from_edge(ranked[k]);
      if (!std::isfinite(e)) continue;
      ++on_cloth;
      if (!found && e >= p_.min_from_edge) {
        chosen = k;
        chosen_edge = e;
        found = true;
      }
    }
    Report r;
    r.set("from_edge_m", std::isfinite(chosen_edge) ? chosen_edge : -1.0);
    r.set("selector_from_edge_m", std::isfinite(first_edge) ? first_edge : -1.0);
    r.set("candidates_on_cloth", on_cloth);
    r.set("found_interior", found ? 1.0 : 0.0);
    selectors::output_reranked(ctx, ranked, chosen, std::move(r));
  }

 private:
  Params p_;
};
CREASE_PLUGIN(SheetInteriorOracle)
