// Selector `cloth_outline_oracle`: a measuring instrument, not a grasp rule. It re-ranks another
// selector's candidates with the simulator's truth: the first candidate (in that selector's order,
// at most `max_drop` lower than its choice) whose target lies within `near_outline` of another
// cloth's visible region, seen from above. That is what a colour camera that told the clothes
// apart would show. Picks there lift two clothes at once far more often (docs/09, "What a colour
// camera could show": 12 of 43 picks within 2 cm of another cloth's outline lifted two clothes,
// against 2 of 202 farther), one grasp for two; a loop run with it tells what the cue is worth
// before a colour camera is built. Frames without a simulated scene are refused.
#include <crease/param_struct.hpp>

#include "../common/truth_rerank.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <utility>

using namespace crease;

namespace {
struct Params : selectors::TruthRerankParams {
  double near_outline = 0.02, cell = 0.01;
  template <class A>
  void describe(A& a) {
    a.real("near_outline", near_outline, "m", 0.0, 0.2,
           "a candidate whose target lies within this of another cloth's visible region (across the floor plane) comes first");
    TruthRerankParams::describe(a);
    a.real("cell", cell, "m", 0.004, 0.05, "the top view's cell: each cell shows the cloth of its highest node");
  }
};

// The clothes as seen from above: per floor-plane cell, the cloth whose node is highest there,
// then a 3 x 3 majority vote (where two sheets touch, the lower one's nodes poke through in
// single cells; no camera would see those specks as an outline).
class TopView {
 public:
  TopView(const sim::Truth& t, double cell) : cell_(cell) {
    std::map<std::pair<int, int>, std::pair<double, int>> top;
    for (std::size_t c = 0; c < t.cloth_nodes.size(); ++c)
      for (const auto& x : t.cloth_nodes[c]) {
        auto& v = top.try_emplace(key(x), -std::numeric_limits<double>::infinity(), -1).first->second;
        if (x.z() > v.first) v = {x.z(), static_cast<int>(c)};
      }
    for (const auto& [k, v] : top) {
      std::map<int, int> votes;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          if (auto it = top.find({k.first + dx, k.second + dy}); it != top.end()) ++votes[it->second.second];
      int best = v.second, n = 0;
      for (const auto& [c, m] : votes)
        if (m > n) best = c, n = m;
      label_[k] = best;
    }
  }
  /// The cloth seen at p (-1: none), and the distance across the floor plane to the nearest cell
  /// showing another cloth (infinity beyond `radius`).
  std::pair<int, double> at(const Eigen::Vector3d& p, double radius) const {
    const auto k = key(p);
    const auto own = label_.find(k);
    const int c = own == label_.end() ? -1 : own->second;
    double d = std::numeric_limits<double>::infinity();
    const int r = static_cast<int>(std::ceil(radius / cell_)) + 1;
    for (int dx = -r; dx <= r; ++dx)
      for (int dy = -r; dy <= r; ++dy) {
        const auto it = label_.find({k.first + dx, k.second + dy});
        if (it == label_.end() || it->second == c || c < 0) continue;
        const Eigen::Vector2d centre((k.first + dx + 0.5) * cell_, (k.second + dy + 0.5) * cell_);
        const double e = std::max(0.0, (centre - p.head<2>()).norm() - cell_ / 2);
        if (e <= radius) d = std::min(d, e);
      }
    return {c, d};
  }

 private:
  std::pair<int, int> key(const Eigen::Vector3d& x) const {
    return {static_cast<int>(std::floor(x.x() / cell_)), static_cast<int>(std::floor(x.y() / cell_))};
  }
  double cell_;
  std::map<std::pair<int, int>, int> label_;
};
}  // namespace

class ClothOutlineOracle final : public Stage {
 public:
  static PluginInfo info() {
    return {"cloth_outline_oracle",
            PluginKind::selector,
            "Measurement only (reads the simulator's truth): another selector's ranked candidates re-ranked so that the first one "
            "whose target lies within near_outline of another cloth's visible region comes first; what a colour camera that "
            "told the clothes apart would be worth",
            selectors::truth_rerank_inputs(),
            selectors::truth_rerank_outputs("rank_chosen, outline_m of the chosen target and of the selector's (-1: none near), "
                                            "found_outline"),
            param_specs<Params>()};
  }
  void configure(const ParamValues& p) override { p_ = read_params<Params>(p); }
  void process(StageContext& ctx) override {
    const sim::Truth truth = selectors::frame_truth(ctx, "cloth_outline_oracle");
    const auto* candidates = selectors::ranked_or_pass_through(ctx);
    if (!candidates) return;
    const auto& ranked = *candidates;
    const TopView view(truth, p_.cell);
    auto outline = [&](const GraspPose& g) { return view.at(truth.X_WC * g.position, p_.near_outline).second; };
    std::size_t chosen = 0;
    const double first = outline(ranked.front());
    double chosen_d = first;
    bool found = false;
    for (std::size_t k = 0; k < ranked.size() && !found; ++k) {
      if (ranked[k].height_above_floor_m < ranked.front().height_above_floor_m - p_.max_drop) continue;
      const double d = k == 0 ? first : outline(ranked[k]);
      if (d <= p_.near_outline) {
        chosen = k;
        chosen_d = d;
        found = true;
      }
    }
    Report r;
    r.set("outline_m", std::isfinite(chosen_d) ? chosen_d : -1.0);
    r.set("selector_outline_m", std::isfinite(first) ? first : -1.0);
    r.set("found_outline", found ? 1.0 : 0.0);
    selectors::output_reranked(ctx, ranked, chosen, std::move(r));
  }

 private:
  Params p_;
};
CREASE_PLUGIN(ClothOutlineOracle)
