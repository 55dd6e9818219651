#pragma once
// The frame: a typed blackboard that carries one sensor frame through the stages, with every
// stage's outputs (key "stage_id.port"), its wall times and how it ended.
#include <crease/error.hpp>
#include <crease/ports.hpp>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace crease {

class Frame {
 public:
  template <class T>
  void put(const std::string& key, T value) {
    slots_[key] = Slot{PortTraits<T>::type, std::make_shared<const T>(std::move(value))};
  }
  template <class T>
  const T& get(const std::string& key) const {
    const Slot& s = slot(key, PortTraits<T>::type);
    return *static_cast<const T*>(s.data.get());  // type checked by tag above
  }
  bool has(const std::string& key) const { return slots_.count(key) != 0; }
  std::optional<PortType> type_of(const std::string& key) const;
  std::vector<std::string> keys() const;

  struct StageTiming {
    std::string stage_id;
    double ms = 0.0;
  };
  std::string name;                  // frame name from the source (file stem, scene id)
  std::vector<StageTiming> timings;  // in execution order
  bool ended = false;                // a stage ended the frame early
  std::string status = "ok";         // "ok" or a word: "no_bin", "nothing_to_grasp", ...
  std::string reason;                // human-readable why
  std::string ended_by;              // stage id
  /// Set when a fallback stage took over: which one, what ended the frame before, and why.
  std::string fallback_stage, fallback_after, fallback_reason;
  /// Where a stage asks the camera to move (the new camera frame in the current one) to see what
  /// it needs: with the status `look_again`, or with a verdict that stands if the camera cannot
  /// move (StageContext::end_frame_or_look_again); `looks`: how many times it has moved.
  std::optional<Eigen::Isometry3d> look_request;
  int looks = 0;

 private:
  struct Slot {
    PortType type = PortType::cloud;
    std::shared_ptr<const void> data;
  };
  const Slot& slot(const std::string& key, PortType expected) const;
  std::map<std::string, Slot> slots_;
};

/// How one stage's ports map onto frame keys (resolved and type-checked by the loader).
struct StageBinding {
  std::string stage_id;
  std::string plugin;
  struct Port {
    std::string key;  // frame key; "" = unconnected optional input
    PortType type = PortType::cloud;
  };
  std::map<std::string, Port> inputs;   // port name -> binding
  std::map<std::string, Port> outputs;
};

/// What a stage sees while it processes a frame.
class StageContext {
 public:
  StageContext(Frame& frame, const StageBinding& binding, std::string debug_dir)
      : frame_(frame), binding_(binding), debug_dir_(std::move(debug_dir)) {}

  template <class T>
  const T& input(const std::string& port) const {
    const std::string& key = input_key(port, PortTraits<T>::type, false);
    return frame_.get<T>(key);
  }
  /// nullptr when the optional input is not connected.
  template <class T>
  const T* optional_input(const std::string& port) const {
    const std::string& key = input_key(port, PortTraits<T>::type, true);
    if (key.empty() || !frame_.has(key)) return nullptr;
    return &frame_.get<T>(key);
  }
  template <class T>
  void output(const std::string& port, T value) {
    frame_.put<T>(output_key(port, PortTraits<T>::type), std::move(value));
  }
  /// Ends the frame: later stages do not run; status and reason go into the result.
  void end_frame(const std::string& status, const std::string& reason);
  /// Ends the frame with the status `look_again`, asking the source to move the camera to
  /// `X_SN` (the new camera frame in the current one) and the pipeline to run on that view.
  void look_again(const Eigen::Isometry3d& X_SN, const std::string& reason);
  /// Ends the frame with `status` (a verdict on this view, e.g. `registration_failed`) and asks
  /// the source to move the camera to `X_SN` all the same: if it can, the pipeline runs on the
  /// new view; if it cannot (a file, a fixed camera, the look limit), the verdict stands.
  void end_frame_or_look_again(const std::string& status, const std::string& reason, const Eigen::Isometry3d& X_SN);
  bool ended() const { return frame_.ended; }

  bool debug() const { return !debug_dir_.empty(); }
  /// "<output dir>/<stage id>_<file>", for debug artefacts; only valid when debug().
  std::string debug_path(const std::string& file) const;
  const std::string& stage_id() const { return binding_.stage_id; }
  const Frame& frame() const { return frame_; }

 private:
  const std::string& input_key(const std::string& port, PortType t, bool optional) const;
  const std::string& output_key(const std::string& port, PortType t) const;
  Frame& frame_;
  const StageBinding& binding_;
  std::string debug_dir_;
};

}  // namespace crease
