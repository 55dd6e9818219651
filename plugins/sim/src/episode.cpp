// Episodes: the scene after a grasp or a load, from the judge's final cloth state.
#include "world_impl.hpp"

#include <crease/error.hpp>
#include <crease/sim/episode.hpp>

#include <cmath>

namespace crease::sim {

namespace {
double fraction_inside_bin(const BinGeometry& b, const std::vector<Eigen::Vector3d>& nodes) {
  int in = 0;
  const Eigen::Isometry3d X_BW = b.X_WB.inverse();
  for (const auto& p : nodes) {
    const Eigen::Vector3d q = X_BW * p;
    in += std::abs(q.x()) <= b.inner_length_m / 2 + 0.01 && std::abs(q.y()) <= b.inner_width_m / 2 + 0.01 && p.z() <= b.rim_z + 0.05;
  }
  return nodes.empty() ? 0.0 : static_cast<double>(in) / static_cast<double>(nodes.size());
}

Truth with_cloths(const Truth& before, const std::vector<std::size_t>& keep, const std::vector<std::vector<Eigen::Vector3d>>& nodes,
                  const std::string& state) {
  Truth t = before;
  t.spec.state = state;
  t.cloth_names.clear();
  t.cloth_nodes.clear();
  t.cloth_triangles.clear();
  for (std::size_t i : keep) {
    t.cloth_names.push_back(before.cloth_names[i]);
    t.cloth_nodes.push_back(nodes[i]);
    t.cloth_triangles.push_back(before.cloth_triangles[i]);
  }
  t.spec.cloths = t.cloth_names;
  return t;
}
}  // namespace

BinUpdate bin_after_grasp(const Truth& before, const JudgeOutcome& o, const std::string& state, double lifted_fraction, double settle_s) {
  if (!before.bin) throw Error("bin_after_grasp: scene " + before.spec.id() + " has no bin");
  BinUpdate u;
  const auto& nodes = o.cloth_nodes_after.empty() ? before.cloth_nodes : o.cloth_nodes_after;
  if (nodes.size() != before.cloth_nodes.size())
    throw Error("bin_after_grasp: the judge left " + std::to_string(nodes.size()) + " cloths of " + std::to_string(before.cloth_nodes.size()));
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (fraction_above(nodes[i], before.bin->rim_z) > lifted_fraction) {
      u.lifted.push_back(before.cloth_names[i]);
      int held = -1;
      for (const auto& [cloth, node] : o.pinched_nodes)
        if (cloth == static_cast<int>(i)) {
          held = node;
          break;
        }
      u.held_nodes.push_back(held);
    } else {
      keep.push_back(i);
    }
  }
  Truth rest = with_cloths(before, keep, nodes, state);
  if (!rest.cloth_nodes.empty() && settle_s > 0) {
    // The cloths the grasp disturbed start at rest where it left them and fall back into place.
    auto world = World::restore(rest);
    world->impl().set_damping(0.04);
    world->step(steps_for(settle_s));
    rest.cloth_nodes = world->cloth_nodes();
    u.settle_s = settle_s;
  }
  std::vector<std::size_t> in_bin;
  for (std::size_t i = 0; i < rest.cloth_nodes.size(); ++i) {
    if (fraction_inside_bin(*rest.bin, rest.cloth_nodes[i]) < 0.5) u.dropped.push_back(rest.cloth_names[i]);
    else in_bin.push_back(i);
  }
  u.scene = with_cloths(rest, in_bin, rest.cloth_nodes, state);
  return u;
}

namespace {
LoadUpdate finish_load(const Truth& machine, World& world, const std::string& cloth, const std::string& state, double simulated_s) {
  LoadUpdate u;
  u.simulated_s = simulated_s;
  Truth t = machine;
  t.spec.state = state;
  t.cloth_nodes = world.cloth_nodes();
  t.cloth_names.push_back(cloth);
  t.cloth_triangles.push_back(world.impl().cloths.back().triangles);
  t.spec.cloths = t.cloth_names;
  u.inside = fraction_inside_drum(*t.machine, t.cloth_nodes.back());
  u.hanging = fraction_hanging_out(*t.machine, t.cloth_nodes.back());
  u.scene = std::move(t);
  return u;
}
}  // namespace

LoadUpdate load_into_machine(const Truth& machine, const std::string& cloth, double depth_m, std::uint64_t seed, const std::string& state,
                             int held_node, double feed_m) {
  if (!machine.machine) throw Error("load_into_machine: scene " + machine.spec.id() + " has no machine");
  auto world = World::restore(machine);
  const double s = carry_cloth_into_drum(world->impl(), cloth_kind(cloth, machine.spec.stiffness), depth_m, seed, held_node, feed_m);
  return finish_load(machine, *world, cloth, state, s);
}

LoadUpdate load_along_path(const Truth& machine, const std::string& cloth, const std::vector<Eigen::Vector3d>& tip_path_W, double path_dt_s,
                           const std::string& state, int held_node) {
  if (!machine.machine) throw Error("load_along_path: scene " + machine.spec.id() + " has no machine");
  auto world = World::restore(machine);
  const double s = carry_cloth_along(world->impl(), cloth_kind(cloth, machine.spec.stiffness), tip_path_W, path_dt_s, held_node);
  return finish_load(machine, *world, cloth, state, s);
}

Truth machine_after_push(const Truth& before, const JudgeOutcome& o, const std::string& state) {
  Truth t = before;
  t.spec.state = state;
  if (!o.cloth_nodes_after.empty()) {
    if (o.cloth_nodes_after.size() != before.cloth_nodes.size()) throw Error("machine_after_push: cloth count changed");
    t.cloth_nodes = o.cloth_nodes_after;
  }
  return t;
}

Truth empty_machine(std::uint64_t seed) {
  SceneSpec spec;
  spec.kind = SceneKind::drum_empty;
  spec.cloths.clear();
  spec.seed = seed;
  return World::generate(spec)->truth();
}

std::vector<double> hanging_fractions(const Truth& machine) {
  std::vector<double> f;
  if (!machine.machine) return f;
  for (const auto& c : machine.cloth_nodes) f.push_back(fraction_hanging_out(*machine.machine, c));
  return f;
}

}  // namespace crease::sim
