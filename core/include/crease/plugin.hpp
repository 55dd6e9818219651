#pragma once
// The plugin interfaces and the single registration macro.
//
// A plugin is one shared library exporting one entry point, `crease_plugin_entry`, made by
// CREASE_PLUGIN(Class). Interfaces are BOOST_SYMBOL_VISIBLE with out-of-line virtual destructors
// in core, so their vtables and type info live in one place.
#include <boost/config.hpp>
#include <boost/dll/alias.hpp>
#include <crease/abi.hpp>
#include <crease/frame.hpp>
#include <crease/hardware.hpp>
#include <crease/params.hpp>
#include <crease/ports.hpp>
#include <memory>
#include <string>
#include <vector>

namespace crease {

enum class PluginKind { source, segmenter, cue, path, pose, selector, planner, robot, judge, stage, sensor };
const char* plugin_kind_name(PluginKind k);
/// Parses "segmenter", "segmenters" (folder name) ...; throws Error when unknown.
PluginKind plugin_kind_from_name(const std::string& name);

/// What a plugin says about itself: the data the registry, validator and docs use.
struct PluginInfo {
  std::string name;
  PluginKind kind = PluginKind::stage;
  std::string description;  // one line
  std::vector<PortSpec> inputs;
  std::vector<PortSpec> outputs;
  std::vector<ParamSpec> params;
  /// A stage that drives or models the arm (a planner): the descriptor must name a `robot:`,
  /// checked when it loads. Stages without it may still use a robot when there is one.
  bool needs_robot = false;
};

/// A processing stage: reads its inputs from the frame, writes its outputs, or ends the frame.
class BOOST_SYMBOL_VISIBLE Stage {
 public:
  virtual ~Stage();
  /// Called once, before the first frame, with checked parameter values.
  virtual void configure(const ParamValues& params) = 0;
  virtual void process(StageContext& ctx) = 0;
  /// Called once before configure with the descriptor's robot and camera (either may be
  /// absent). The robot outlives the stage.
  virtual void connect(const Hardware& hardware) { (void)hardware; }
};

/// A source of frames (files, a simulator, a sensor driver).
class BOOST_SYMBOL_VISIBLE Source {
 public:
  virtual ~Source();
  virtual void configure(const ParamValues& params) = 0;
  /// Fills `cloud` with the next frame; false when the stream is exhausted.
  virtual bool next(Cloud& cloud) = 0;
  /// A short name for the frame just read (file stem, scene id): names per-frame outputs.
  virtual std::string frame_name() const = 0;
  /// A sensor plugin (kind `sensor`) describes its camera; a plain source (files) has none.
  virtual std::optional<CameraModel> camera() const { return std::nullopt; }
  /// The simulated scene of the frame just read, when it is one; written to `<id>.scene` when
  /// the source declares a `scene` output (a judge takes it from there).
  virtual std::optional<SceneRef> scene() const { return std::nullopt; }
  /// Moves the camera to `X_SN` (the new camera frame in the one of the frame just read) and
  /// fills `cloud` with a frame taken from there: a stage asked to look again
  /// (StageContext::look_again). False when this source cannot move its camera (files,
  /// recordings, a fixed sensor); the frame then keeps the stage's status (`look_again`, or
  /// the verdict it gave with end_frame_or_look_again).
  virtual bool look_again(const Eigen::Isometry3d& X_SN, Cloud& cloud) {
    (void)X_SN, (void)cloud;
    return false;
  }
};

/// The table a plugin library exports. Plain data and function pointers: the only thing the
/// runtime reads from a library before it has checked the ABI tag is `abi_tag`.
struct PluginEntry {
  const char* abi_tag;
  PluginInfo (*info)();
  std::unique_ptr<Stage> (*create_stage)();    // null for sources
  std::unique_ptr<Source> (*create_source)();  // null for stages
  std::unique_ptr<Robot> (*create_robot)();    // robots only
};

namespace detail {
template <class T>
std::unique_ptr<Stage> make_stage() {
  if constexpr (std::is_base_of_v<Stage, T>) return std::make_unique<T>();
  else return nullptr;
}
template <class T>
std::unique_ptr<Source> make_source() {
  if constexpr (std::is_base_of_v<Source, T>) return std::make_unique<T>();
  else return nullptr;
}
template <class T>
std::unique_ptr<Robot> make_robot() {
  if constexpr (std::is_base_of_v<Robot, T>) return std::make_unique<T>();
  else return nullptr;
}
}  // namespace detail

}  // namespace crease

/// Registers `Class` (a Stage, Source or Robot with a static `PluginInfo info()`) as this library's
/// plugin. Always exports, whatever the build flags; one per library.
#define CREASE_PLUGIN(Class)                                                                  \
  static_assert(std::is_base_of_v<::crease::Stage, Class> ||                                 \
                    std::is_base_of_v<::crease::Source, Class> ||                            \
                    std::is_base_of_v<::crease::Robot, Class>,                               \
                "CREASE_PLUGIN needs a crease::Stage, crease::Source or crease::Robot");     \
  namespace crease_plugin_registration {                                                     \
  static const ::crease::PluginEntry* crease_entry_function() {                              \
    static const ::crease::PluginEntry entry{                                                \
        CREASE_ABI_TAG, &Class::info,                                                        \
        std::is_base_of_v<::crease::Stage, Class> ? &::crease::detail::make_stage<Class> : nullptr, \
        std::is_base_of_v<::crease::Source, Class> ? &::crease::detail::make_source<Class> : nullptr, \
        std::is_base_of_v<::crease::Robot, Class> ? &::crease::detail::make_robot<Class> : nullptr}; \
    return &entry;                                                                           \
  }                                                                                          \
  }                                                                                          \
  BOOST_DLL_ALIAS(crease_plugin_registration::crease_entry_function, crease_plugin_entry)
