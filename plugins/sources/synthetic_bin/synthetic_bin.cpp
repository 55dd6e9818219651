// Source `synthetic_bin`: the built-in default input, a procedural bin of cloth with ridges.
#include <crease/perception/synthetic_scene.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  long long seed = 7;
  long long frames = 1;
  long long ridges = 3;
  double bin_yaw = 0.3;
  double camera_height = 0.85;
  double camera_tilt = 0.05;
  bool with_bin = true;
  bool with_cloth = true;
  long long width = 224;
  long long height = 171;

  template <class A>
  void describe(A& a) {
    a.integer("seed", seed, 0, std::nullopt, "random seed; the same seed gives the same cloud");
    a.integer("frames", frames, 1, 100000, "number of frames (seed, seed+1, ...)");
    a.integer("ridges", ridges, 0, 12, "number of random ridges (wrinkles) on the cloth");
    a.real("bin_yaw", bin_yaw, "rad", -3.1416, 3.1416, "bin yaw about the vertical");
    a.real("camera_height", camera_height, "m", 0.3, 1.5, "camera height above the ground");
    a.real("camera_tilt", camera_tilt, "rad", -0.4, 0.4, "camera tilt about its x axis");
    a.boolean("with_bin", with_bin, "false: the cloth lies on a flat table (no bin)");
    a.boolean("with_cloth", with_cloth, "false: an empty bin");
    a.integer("width", width, 16, 4096,
              "image width (px); the focal length and centre scale with it, so the field of view stays the PicoFlexx's");
    a.integer("height", height, 16, 4096, "image height (px)");
  }
};
}  // namespace

class SyntheticBinSource final : public crease::Source {
 public:
  static crease::PluginInfo info() {
    using namespace crease;
    return {"synthetic_bin",
            PluginKind::source,
            "Procedural bin-of-cloth scene (height field with ridges) rendered as a PicoFlexx-like cloud; no physics",
            {},
            {port<Cloud>("cloud", "organised cloud (224x171 by default) in the camera optical frame")},
            crease::param_specs<Params>()};
  }
  void configure(const crease::ParamValues& v) override {
    p_.seed = static_cast<std::uint64_t>(v.integer("seed"));
    frames_ = v.integer("frames");
    p_.random_ridges = static_cast<int>(v.integer("ridges"));
    p_.bin_yaw_rad = v.real("bin_yaw");
    p_.camera_height_m = v.real("camera_height");
    p_.camera_tilt_rad = v.real("camera_tilt");
    p_.with_bin = v.boolean("with_bin");
    p_.with_cloth = v.boolean("with_cloth");
    // Same field of view at another resolution (a 640x480 sensor of the same scene).
    const double sx = static_cast<double>(v.integer("width")) / p_.width, sy = static_cast<double>(v.integer("height")) / p_.height;
    p_.fx *= sx, p_.cx *= sx, p_.fy *= sy, p_.cy *= sy;
    p_.width = static_cast<int>(v.integer("width"));
    p_.height = static_cast<int>(v.integer("height"));
  }
  bool next(crease::Cloud& cloud) override {
    if (index_ >= frames_) return false;
    auto p = p_;
    p.seed = p_.seed + static_cast<std::uint64_t>(index_);
    name_ = "synthetic_bin_" + std::to_string(p.seed);
    cloud = crease::synthetic::render(p).cloud;
    ++index_;
    return true;
  }
  std::string frame_name() const override { return name_; }

 private:
  crease::synthetic::SceneParams p_;
  long long frames_ = 1, index_ = 0;
  std::string name_;
};

CREASE_PLUGIN(SyntheticBinSource)
