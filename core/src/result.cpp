#include <crease/geometry.hpp>
#include <crease/result.hpp>

#include <cmath>

namespace crease {

namespace {
nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
}  // namespace

nlohmann::json grasp_to_json(const GraspPose& g) {
  auto q = quaternion_xyzw(g.rotation);
  return {{"position", vec(g.position)},
          {"orientation_xyzw", {q[0], q[1], q[2], q[3]}},
          {"approach_axis", vec(g.approach_axis())},
          {"sliding_axis", vec(g.sliding_axis())},
          {"closing_axis", vec(g.closing_axis())},
          {"score", g.score},
          {"spline_id", g.spline_id},
          {"height_above_floor_m", g.height_above_floor_m},
          {"depth_below_top_m", g.depth_below_top_m},
          // null when not measured (JSON has no NaN)
          {"crest_curvature_per_m", std::isfinite(g.crest_curvature_per_m) ? nlohmann::json(g.crest_curvature_per_m) : nlohmann::json()}};
}

nlohmann::json transform_to_json(const Transform& t) {
  auto q = quaternion_xyzw(t.X.linear());
  return {{"parent", t.parent}, {"child", t.child}, {"position", vec(t.X.translation())}, {"orientation_xyzw", {q[0], q[1], q[2], q[3]}}};
}

nlohmann::json frame_result_json(const Frame& frame, const PipelineSpec& spec) {
  nlohmann::json j;
  j["pipeline"] = spec.name;
  j["frame"] = frame.name;
  j["status"] = frame.status;
  j["reason"] = frame.reason;
  if (frame.looks > 0) j["looks"] = frame.looks;  // views taken again after a stage's look_again
  if (!frame.ended_by.empty()) j["ended_by"] = frame.ended_by;
  if (!frame.fallback_stage.empty())
    j["fallback"] = {{"stage", frame.fallback_stage}, {"after", frame.fallback_after}, {"reason", frame.fallback_reason}};
  std::string frame_id = "sensor";
  if (frame.has(spec.source.id + ".cloud")) frame_id = frame.get<Cloud>(spec.source.id + ".cloud").frame_id;
  j["frame_id"] = frame_id;
  if (!spec.grasp_key.empty() && frame.has(spec.grasp_key) && !frame.ended)
    j["grasp"] = grasp_to_json(frame.get<GraspPose>(spec.grasp_key));
  else
    j["grasp"] = nullptr;
  j["candidates"] = nlohmann::json::array();
  if (!spec.candidates_key.empty() && frame.has(spec.candidates_key))
    for (const auto& g : frame.get<PoseList>(spec.candidates_key).poses) j["candidates"].push_back(grasp_to_json(g));
  nlohmann::json reports = nlohmann::json::object();
  for (const auto& key : frame.keys()) {
    if (frame.type_of(key) != PortType::report) continue;
    const auto& r = frame.get<Report>(key);
    nlohmann::json jr = nlohmann::json::object();
    for (const auto& [k, v] : r.numbers) jr[k] = v;
    for (const auto& [k, v] : r.texts) jr[k] = v;
    reports[key] = jr;
  }
  j["reports"] = reports;
  nlohmann::json scalars = nlohmann::json::object();  // single numbers stages output (counts, scores)
  for (const auto& key : frame.keys())
    if (frame.type_of(key) == PortType::scalar) {
      const auto& v = frame.get<Scalar>(key);
      scalars[key] = {{"value", v.value}, {"unit", v.unit}};
    }
  j["scalars"] = scalars;
  // Transforms (registration results, the drum frame), all in the camera frame like the grasp;
  // the recovery task's registration and drum centre are lifted to the top level.
  nlohmann::json transforms = nlohmann::json::object();
  for (const auto& key : frame.keys()) {
    if (frame.type_of(key) != PortType::transform) continue;
    const auto& t = frame.get<Transform>(key);
    transforms[key] = transform_to_json(t);
    const std::string stage = key.substr(0, key.find('.'));
    if (t.child == "drum") {
      j["drum_centre"] = vec(t.origin());
      j["drum_axis"] = vec(t.z_axis());
    }
    if (t.child == "machine" && frame.has(stage + ".registration") && frame.type_of(stage + ".registration") == PortType::report) {
      nlohmann::json reg = reports[stage + ".registration"];
      reg["X_CM"] = transform_to_json(t);
      j["registration"] = reg;
    }
  }
  j["transforms"] = transforms;
  nlohmann::json t = nlohmann::json::object();
  double total = 0;
  for (const auto& s : frame.timings) {  // a stage run on several views: the sum of its runs
    t[s.stage_id] = t.value(s.stage_id, 0.0) + s.ms;
    total += s.ms;
  }
  t["total"] = total;
  j["timings_ms"] = t;
  return j;
}

}  // namespace crease
