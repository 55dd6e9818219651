#pragma once
// Multi-grasp episodes: the scene a judged grasp or a load leaves behind becomes the next scene,
// so a bin can be emptied grasp by grasp and a machine loaded cloth by cloth. The bin and the
// machine are two worlds side by side: they share nothing but the cloth the arm carries across.
#include <crease/sim/judge.hpp>
#include <crease/sim/scene.hpp>

#include <string>
#include <vector>

namespace crease::sim {

struct BinUpdate {
  Truth scene;                       // the bin afterwards: lifted and dropped cloths removed, the rest settled
  std::vector<std::string> lifted;   // cloth kinds out of the bin in the gripper (two or more: a multi-cloth pick)
  std::vector<int> held_nodes;       // per lifted cloth, the node the jaws hold it by (-1: not pinched itself)
  std::vector<std::string> dropped;  // cloth kinds that ended outside the bin
  double settle_s = 0;               // simulated settling of the rest
};
/// The bin after a judged bin grasp on `before` (JudgeOutcome::cloth_nodes_after). A cloth is
/// lifted when more than `lifted_fraction` of its nodes are above the rim; the others are let go
/// where the judge left them and settle for `settle_s`. `state` names the new scene (SceneSpec::state).
BinUpdate bin_after_grasp(const Truth& before, const JudgeOutcome& outcome, const std::string& state,
                          double lifted_fraction = 0.9, double settle_s = 1.5);

struct LoadUpdate {
  Truth scene;          // the machine with the cloth added
  double inside = 0;    // fraction of the new cloth's nodes inside the drum
  double hanging = 0;   // fraction hanging out of the door ring
  double simulated_s = 0;
};
/// Carries a cloth of kind `cloth` into the drum of `machine` (a machine scene, with or without
/// cloths already in it) to `depth_m` past the front, releases it and lets it settle. The cloth
/// hangs from `held_node` (where the bin grasp pinched it), or from a corner or the middle of a
/// short edge when it is -1. `feed_m` > 0: at depth the hand rises that far inside the drum
/// before it lets go, drawing in the part that trails over the lip; 0: it lowers the cloth
/// toward the drum's floor and lets go there (the drum scenes' load).
LoadUpdate load_into_machine(const Truth& machine, const std::string& cloth, double depth_m, std::uint64_t seed,
                             const std::string& state, int held_node = -1, double feed_m = 0.0);

/// A robot's load: as load_into_machine, the cloth carried along `tip_path_W` (the jaw tips in
/// the world, one point every `path_dt_s`: a planned and tracked arm motion) and released at its
/// end.
LoadUpdate load_along_path(const Truth& machine, const std::string& cloth, const std::vector<Eigen::Vector3d>& tip_path_W, double path_dt_s,
                           const std::string& state, int held_node = -1);

/// The machine after a judged recovery push (JudgeOutcome::cloth_nodes_after, already settled).
Truth machine_after_push(const Truth& before, const JudgeOutcome& outcome, const std::string& state);

/// An empty machine front for an episode (the drum_empty scene of `seed`).
Truth empty_machine(std::uint64_t seed);

/// Per cloth of a machine scene: the fraction hanging out of the door ring.
std::vector<double> hanging_fractions(const Truth& machine);

}  // namespace crease::sim
