#pragma once
// Pipeline descriptors (YAML) -> validated specs -> a runnable pipeline.
#include <crease/registry.hpp>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace crease {

struct StageSpec {
  std::string id;
  std::string plugin;
  std::string file;  // where it was declared
  int line = 0;
  int column = 0;
  ParamValues params;
  StageBinding binding;
  /// `fallback_for: ID` in the descriptor: this stage stands in for stage ID (a selector, say)
  /// when ID or a stage before it ends the frame `nothing_to_grasp`. It is skipped otherwise;
  /// its outputs are written to ID's keys, so the stages after ID read them unchanged.
  std::string fallback_for;
  const LoadedPlugin* loaded = nullptr;
};

struct PipelineSpec {
  std::string name;
  std::string description;
  std::string file;
  StageSpec robot;             // `robot:`; loaded == nullptr when the descriptor names none
  StageSpec source;            // `source:` or `sensor:`; binding.outputs: "cloud" -> "<source id>.cloud"
  std::vector<StageSpec> stages;
  std::string grasp_key;       // frame key of the chosen grasp ("" when none is produced)
  std::string candidates_key;  // frame key of the candidate poses ("" when none)
};

struct LoadOptions {
  /// Replaces the descriptor's source with the `file` source reading this path (--input).
  std::optional<std::string> input_override;
  /// Source parameters set over the descriptor's (a benchmark suite's trial: cloth, seed);
  /// validated like the descriptor's own.
  std::map<std::string, std::string> source_params;
};

/// Parses and validates a descriptor, loading the plugins it names. Every problem found is
/// collected and thrown together as one ConfigError.
PipelineSpec load_pipeline(const std::string& path, Registry& registry,
                           const LoadOptions& options = {});

/// Instantiated, configured plugins of a validated spec.
class Pipeline {
 public:
  Pipeline(PipelineSpec spec);
  /// As above, with the application's own camera in place of the descriptor's source (a task
  /// whose robot moves the camera when a stage asks to look again). The spec's source entry
  /// still names the frame keys (`<id>.cloud`, `<id>.scene`); `camera` must not be null.
  Pipeline(PipelineSpec spec, std::shared_ptr<Source> camera);
  const PipelineSpec& spec() const { return spec_; }
  /// Reads the next frame from the source into `frame` (cleared first); false at the end.
  /// A frame the source cannot read throws InputError; the source has then moved past it, so
  /// the caller may record it and read on (source_frame_name() names it).
  bool next(Frame& frame);
  /// The name of the frame the source read last (or failed to read).
  std::string source_frame_name() const { return source_->frame_name(); }
  /// Runs every stage on the frame, recording times; stops early if a stage ends the frame.
  /// `debug_dir` empty = no debug artefacts. A stage's exception becomes a StageError naming it.
  /// A frame a stage ends with a look request (`look_again`, or a verdict with
  /// end_frame_or_look_again) is taken again from where the stage asked the camera to move
  /// (Source::look_again), up to kMaxLooks times, when the source can move.
  void process(Frame& frame, const std::string& debug_dir);
  static constexpr int kMaxLooks = 2;
  /// The robot and camera every stage was connected to (hardware_.robot points into robot_).
  const Hardware& hardware() const { return hardware_; }

 private:
  Pipeline(PipelineSpec spec, std::shared_ptr<Source> camera, bool supplied);
  void process_view(Frame& frame, const std::string& debug_dir);
  void fill_frame(Frame& frame, Cloud&& cloud, const Eigen::Isometry3d& X_moved);
  PipelineSpec spec_;
  std::shared_ptr<Robot> robot_;
  Hardware hardware_;
  std::shared_ptr<Source> source_;
  std::vector<std::shared_ptr<Stage>> stages_;
};

}  // namespace crease
