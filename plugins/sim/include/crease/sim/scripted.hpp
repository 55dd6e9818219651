#pragma once
// Scripted grasps with a known expected outcome, chosen from a bin scene's ground truth, to
// validate the grasp judge: a judge whose verdicts rank plugin variants must tell these apart in
// the direction a roboticist expects (ridge across > ridge along > flat; a one-node pinch and an
// empty grasp never lift a towel). Shared by the tests and `crease judge --validate`.
#include <crease/sim/judge.hpp>
#include <crease/sim/scene.hpp>

#include <optional>
#include <string>
#include <vector>

namespace crease::sim {

enum class ScriptedClass {
  ridge_across,  // jaws straddling a ridge crest, closing across it
  ridge_along,   // the same crest, jaws closing along it (a misread wrinkle direction)
  flat,          // a flat region of a single layer lying on the floor
  edge,          // the edge of a single flat layer, one finger on the cloth, one on the floor
  few_nodes,     // the ridge-across grasp with the pinch cut to one or two nodes
  empty,         // bare bin floor, no cloth within 4 cm
};
std::vector<ScriptedClass> scripted_classes();
const char* scripted_class_name(ScriptedClass k);

struct ScriptedGrasp {
  ScriptedClass kind;
  GraspPose pose_W;            // world frame; columns closing, sliding, approach
  int max_pinched_nodes = 0;   // few_nodes: 1 or 2; else 0 (no limit)
  std::string where;           // what was found, for the record
};

/// The `which`-th grasp of a class on a bin scene (distinct ridges, flat spots, ...), or nothing
/// when the scene has none (a scene with no flat single layer, say). Deterministic.
std::optional<ScriptedGrasp> scripted_grasp(const Truth& scene, ScriptedClass kind, int which);

}  // namespace crease::sim
