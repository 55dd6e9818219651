#pragma once
// The JSON result of one frame (result.json): status, reason, chosen grasp, candidates, times.
#include <crease/pipeline.hpp>
#include <nlohmann/json.hpp>

namespace crease {
nlohmann::json grasp_to_json(const GraspPose& g);
nlohmann::json transform_to_json(const Transform& t);
nlohmann::json frame_result_json(const Frame& frame, const PipelineSpec& spec);
}  // namespace crease
