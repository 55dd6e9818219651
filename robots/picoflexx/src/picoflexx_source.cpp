// Sensor `picoflexx`: the PicoFlexx camera (a source of frames that describes its camera). It renders simulated scenes through the sensor model
// or, with `replay` set, plays recorded PCD sequences (or saved simulated datasets): swapping
// simulated for recorded data is one line of a descriptor.
#include <cloud_io.hpp>
#include <crease/error.hpp>
#include <crease/picoflexx/simulated.hpp>
#include <crease/plugin.hpp>
#include <crease/sim/scene.hpp>

#include <filesystem>
#include <random>
#include <sstream>

namespace fs = std::filesystem;

class PicoFlexxSource final : public crease::Source {
 public:
  static crease::PluginInfo info() {
    using namespace crease;
    std::vector<std::string> modes;
    for (const auto& m : picoflexx::use_cases()) modes.push_back(m.name);
    const picoflexx::Intrinsics lens;
    const picoflexx::NoiseModel noise;
    return {"picoflexx",
            PluginKind::sensor,
            "pmd PicoFlexx ToF camera (224x171): simulated Bullet scenes through the sensor model, or replayed recordings",
            {},
            {port<Cloud>("cloud", "organised 224x171 cloud, pico_flexx_optical_frame, fields x y z noise intensity gray"),
             port<SceneRef>("scene", "the simulated scene the frame was rendered from (or the saved scene replayed), for a judge")},
            {param_text("replay", std::string(""), {},
                        "a recorded .pcd/.ply, a folder of them, or a `crease sim` dataset folder; empty = simulate"),
             param_text("scene", std::string("bin"), {"bin", "bin_over_rim", "bin_flat", "drum", "drum_empty"}, "simulated scene kind"),
             param_text("cloth", std::string("towel"), {}, "cloth kinds, comma-separated: towel, small_towel, shirt, jeans, sweater"),
             param_text("stiffness", std::string("default"), {"default", "soft", "stiff"}, "cloth bending stiffness"),
             param_int("seed", 7, 0, std::nullopt, "first scene seed; frame k uses seed + k"),
             param_int("frames", 1, 1, 100000, "number of simulated scenes"),
             param_text("mode", std::string("MODE_9_5FPS_2000"), modes, "use case: phases, frame rate, exposure"),
             param_real_list("intrinsics", {lens.fx, lens.fy, lens.cx, lens.cy}, "px", 0.0, 2000.0, "fx fy cx cy (calibrated unit)"),
             param_real_list("distortion", {lens.k1, lens.k2, lens.p1, lens.p2, lens.k3}, "", -100.0, 100.0, "k1 k2 p1 p2 k3 (Brown-Conrady)"),
             param_real("noise_at_half_metre", noise.sigma_at_half_metre_m, "m", 0.0, 0.05,
                        "range noise std dev at 0.5 m, albedo 0.5, in MODE_9_5FPS_2000"),
             param_real("flying_pixels", noise.flying_pixel_probability, "", 0.0, 1.0, "probability an edge pixel mixes depths"),
             param_bool("camera_pose", true, "attach the camera pose (X_WS) to each frame, as the robot's forward kinematics + hand-eye would"),
             param_real_list("camera_pose_error", {0.0, 0.0}, "m, deg", 0.0, 90.0,
                             "error of that pose: translation and rotation magnitudes (a hand-eye calibration error), random direction per frame")}};
  }

  void configure(const crease::ParamValues& p) override {
    using namespace crease;
    replay_ = p.text("replay");
    camera_pose_ = p.boolean("camera_pose");
    pose_error_ = p.real_list("camera_pose_error");
    if (pose_error_.size() != 2) throw Error("picoflexx: camera_pose_error needs 2 numbers (m, deg)");
    const auto k = p.real_list("intrinsics");
    const auto d = p.real_list("distortion");
    if (k.size() != 4) throw Error("picoflexx: intrinsics needs 4 numbers (fx fy cx cy), got " + std::to_string(k.size()));
    if (d.size() != 5) throw Error("picoflexx: distortion needs 5 numbers (k1 k2 p1 p2 k3), got " + std::to_string(d.size()));
    lens_.fx = k[0], lens_.fy = k[1], lens_.cx = k[2], lens_.cy = k[3];
    lens_.k1 = d[0], lens_.k2 = d[1], lens_.p1 = d[2], lens_.p2 = d[3], lens_.k3 = d[4];
    mode_ = picoflexx::use_case(p.text("mode"));
    picoflexx::NoiseModel noise;
    noise.sigma_at_half_metre_m = p.real("noise_at_half_metre");
    noise.flying_pixel_probability = p.real("flying_pixels");
    sensor_ = std::make_unique<picoflexx::Sensor>(lens_, noise, mode_);  // also a saved scene's second look
    if (!replay_.empty()) {
      collect_replay_files();
      return;
    }
    spec_.kind = sim::scene_kind_from_name(p.text("scene"));
    spec_.stiffness = p.text("stiffness");
    spec_.cloths.clear();
    std::stringstream ss(p.text("cloth"));
    for (std::string c; std::getline(ss, c, ',');) {
      sim::cloth_kind(c, spec_.stiffness);  // throws with the known kinds
      spec_.cloths.push_back(c);
    }
    seed_ = static_cast<std::uint64_t>(p.integer("seed"));
    frames_ = p.integer("frames");
  }

  bool next(crease::Cloud& cloud) override {
    using namespace crease;
    if (!replay_.empty()) {
      if (index_ >= static_cast<long long>(files_.size())) return false;
      const fs::path file = files_[static_cast<std::size_t>(index_++)];
      // Named before reading: a folder run records an unreadable file under its own name.
      name_ = file.filename() == "cloud.pcd" ? file.parent_path().filename().string() : file.stem().string();
      cloud = io::read_cloud(file.string());
      if (fs::exists(file.parent_path() / "truth.json")) {
        // A saved simulated scene: make its truth findable by the judge.
        const auto truth = sim::remember_scene(sim::load_truth(file.parent_path().string()));
        cloud.origin = truth->spec.id();
        if (camera_pose_) cloud.X_WS = perturbed(truth->X_WC, truth->spec.seed);
        scene_ = SceneRef{truth->spec.id(), file.parent_path().string()};
        truth_ = truth;
      } else {
        scene_.reset();  // a recording: no scene to judge in
        truth_.reset();
      }
      return true;
    }
    if (index_ >= frames_) return false;
    auto spec = spec_;
    spec.seed = seed_ + static_cast<std::uint64_t>(index_++);
    const auto truth = sim::cached_scene(spec);
    cloud = picoflexx::render_truth(*sensor_, *truth, spec.seed);
    if (camera_pose_) cloud.X_WS = perturbed(truth->X_WC, spec.seed);
    name_ = std::string(sim::scene_kind_name(spec.kind)) + "_" + std::to_string(spec.seed);
    scene_ = SceneRef{truth->spec.id(), ""};
    truth_ = truth;
    return true;
  }

  // A simulated scene is rendered again from the moved camera, as the arm would move it: a new
  // scene state ("<state>look<n>") with the same cloths, so that the judge finds the camera the
  // grasp was perceived from. A recording cannot be looked at again.
  bool look_again(const Eigen::Isometry3d& X_SN, crease::Cloud& cloud) override {
    using namespace crease;
    if (!truth_) return false;
    sim::Truth view = *truth_;
    view.X_WC = truth_->X_WC * X_SN;
    view.spec.state = truth_->spec.state + "look" + std::to_string(++looks_);
    const auto moved = sim::remember_scene(std::move(view));
    cloud = picoflexx::render_truth(*sensor_, *moved, moved->spec.seed);
    if (camera_pose_) cloud.X_WS = perturbed(moved->X_WC, moved->spec.seed);
    cloud.origin = moved->spec.id();
    scene_ = SceneRef{moved->spec.id(), ""};
    truth_ = moved;
    return true;
  }
  std::optional<crease::SceneRef> scene() const override { return scene_; }
  std::string frame_name() const override { return name_; }
  std::optional<crease::CameraModel> camera() const override {
    crease::CameraModel c;
    c.name = "pmd PicoFlexx";
    c.frame_id = "pico_flexx_optical_frame";
    c.width = lens_.width, c.height = lens_.height;
    c.fx = lens_.fx, c.fy = lens_.fy, c.cx = lens_.cx, c.cy = lens_.cy;
    c.distortion = {lens_.k1, lens_.k2, lens_.p1, lens_.p2, lens_.k3};
    c.min_range_m = 0.1, c.max_range_m = 4.0;  // hardware.md
    c.frame_rate_hz = mode_.fps;
    return c;
  }

 private:
  void collect_replay_files() {
    std::error_code ec;
    if (!fs::exists(replay_, ec)) throw crease::InputError("picoflexx replay: '" + replay_ + "' does not exist");
    if (!fs::is_directory(replay_, ec)) {
      files_.push_back(replay_);
      return;
    }
    if (fs::exists(fs::path(replay_) / "cloud.pcd") && fs::exists(fs::path(replay_) / "truth.json")) {
      files_.push_back((fs::path(replay_) / "cloud.pcd").string());  // one `crease sim` scene: its meshes are not frames
      return;
    }
    for (const auto& e : fs::directory_iterator(replay_)) {
      const auto ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".pcd" || ext == ".ply")) files_.push_back(e.path().string());
      if (e.is_directory() && fs::exists(e.path() / "cloud.pcd")) files_.push_back((e.path() / "cloud.pcd").string());
    }
    std::sort(files_.begin(), files_.end());
    if (files_.empty())
      throw crease::InputError("picoflexx replay: '" + replay_ + "' holds no .pcd/.ply file and no scene folder with cloud.pcd");
  }

  // The pose a robot would report: the true one, off by the configured error in a direction
  // drawn from the frame's seed (deterministic).
  Eigen::Isometry3d perturbed(const Eigen::Isometry3d& X, std::uint64_t seed) const {
    if (pose_error_[0] <= 0 && pose_error_[1] <= 0) return X;
    std::mt19937_64 rng(seed * 0x2545F4914F6CDD1Dull + 11);
    std::normal_distribution<double> g(0, 1);
    const Eigen::Vector3d dt = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() * pose_error_[0];
    const Eigen::Vector3d ax = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
    E.linear() = Eigen::AngleAxisd(pose_error_[1] * M_PI / 180.0, ax).toRotationMatrix();
    E.translation() = dt;
    return X * E;
  }
  bool camera_pose_ = true;
  std::vector<double> pose_error_{0.0, 0.0};
  std::string replay_, name_;
  std::vector<std::string> files_;
  crease::sim::SceneSpec spec_;
  std::uint64_t seed_ = 7;
  long long frames_ = 1, index_ = 0;
  std::unique_ptr<crease::picoflexx::Sensor> sensor_;
  crease::picoflexx::Intrinsics lens_;
  crease::picoflexx::UseCase mode_;
  std::optional<crease::SceneRef> scene_;
  std::shared_ptr<const crease::sim::Truth> truth_;  // the scene of the frame just read (none: a recording)
  int looks_ = 0;
};

CREASE_PLUGIN(PicoFlexxSource)
