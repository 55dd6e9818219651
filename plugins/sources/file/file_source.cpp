// Source `file`: one .pcd/.ply file, or every .pcd/.ply of a directory in name order.
#include "cloud_io.hpp"

#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  std::string path;
  bool loop = false;
  std::string frame_id;
  long long max_points = 8388608;
  bool camera_pose = true;

  template <class A>
  void describe(A& a) {
    a.required_text("path", path, {},
                    "a .pcd or .ply file, or a directory of them or of `crease sim` scene folders (read in name order)");
    a.boolean("loop", loop, "start again at the first file after the last (for long-running demos)");
    a.text("frame_id", frame_id, {}, "overrides the cloud's frame id when not empty");
    a.integer(
        "max_points", max_points, 1, 1LL << 32,
        "refuse a file declaring more points than this (bounds what a header can make crease allocate: about 60 bytes a point)");
    a.boolean("camera_pose", camera_pose,
              "attach the camera pose stored with a `crease sim` scene (truth.json) as the cloud's X_WS, "
              "as a robot's forward kinematics + hand-eye would give it");
  }
};
}  // namespace

class FileSource final : public crease::Source {
 public:
  static crease::PluginInfo info() {
    return {"file",
            crease::PluginKind::source,
            "Reads organised point clouds from a .pcd/.ply file or a directory of them (PicoFlexx fields kept)",
            {},
            {crease::port<crease::Cloud>("cloud", "the organised cloud, sensor optical frame, NaN = invalid"),
             crease::port<crease::SceneRef>("scene", "the `crease sim` scene folder a cloud.pcd was read from (truth.json beside it), for a judge")},
            crease::param_specs<Params>()};
  }
  void configure(const crease::ParamValues& p) override {
    const Params params = crease::read_params<Params>(p);
    path_ = params.path;
    loop_ = params.loop;
    frame_id_ = params.frame_id;
    camera_pose_ = params.camera_pose;
    limits_.max_points = static_cast<std::uint64_t>(params.max_points);
    limits_.max_body_bytes = std::max<std::uint64_t>(limits_.max_body_bytes, limits_.max_points * 64);
    std::error_code ec;
    if (!fs::exists(path_, ec)) throw crease::InputError("input '" + path_ + "' does not exist");
    if (fs::is_directory(path_, ec) && fs::exists(fs::path(path_) / "cloud.pcd") && fs::exists(fs::path(path_) / "truth.json")) {
      files_.push_back((fs::path(path_) / "cloud.pcd").string());  // one `crease sim` scene: its meshes are not frames
    } else if (fs::is_directory(path_, ec)) {
      for (const auto& e : fs::directory_iterator(path_)) {
        auto ext = e.path().extension().string();
        if (e.is_regular_file() && (ext == ".pcd" || ext == ".ply" || ext == ".PCD" || ext == ".PLY"))
          files_.push_back(e.path().string());
        // A `crease sim` dataset: one folder per scene with its cloud.pcd.
        if (e.is_directory() && fs::exists(e.path() / "cloud.pcd")) files_.push_back((e.path() / "cloud.pcd").string());
      }
      std::sort(files_.begin(), files_.end());
      if (files_.empty()) throw crease::InputError("input directory '" + path_ + "' holds no .pcd or .ply file");
    } else {
      files_.push_back(path_);
    }
  }
  bool next(crease::Cloud& cloud) override {
    if (index_ >= files_.size()) {
      if (!loop_) return false;
      index_ = 0;
    }
    const fs::path file = files_[index_];
    name_ = file.filename() == "cloud.pcd" ? file.parent_path().filename().string() : file.stem().string();
    cloud = crease::io::read_cloud(files_[index_++], limits_);
    if (!frame_id_.empty()) cloud.frame_id = frame_id_;
    scene_.reset();
    if (file.filename() == "cloud.pcd" && fs::exists(file.parent_path() / "truth.json")) {
      if (camera_pose_) cloud.X_WS = camera_pose(file.parent_path() / "truth.json");
      scene_ = crease::SceneRef{"", file.parent_path().string()};
    }
    return true;
  }
  std::string frame_name() const override { return name_; }
  std::optional<crease::SceneRef> scene() const override { return scene_; }

 private:
  static Eigen::Isometry3d camera_pose(const fs::path& truth) {
    std::ifstream in(truth);
    try {
      const auto j = nlohmann::json::parse(in);
      const auto& c = j.at("camera_optical_frame_in_world");
      const auto& p = c.at("position");
      const auto& q = c.at("quaternion_xyzw");
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear() = Eigen::Quaterniond(q.at(3).get<double>(), q.at(0).get<double>(), q.at(1).get<double>(), q.at(2).get<double>())
                       .normalized().toRotationMatrix();
      X.translation() = Eigen::Vector3d(p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>());
      return X;
    } catch (const std::exception& e) {
      throw crease::InputError("cannot read the camera pose in '" + truth.string() + "': " + e.what());
    }
  }
  bool camera_pose_ = true;
  crease::io::ReadLimits limits_;
  std::string path_, frame_id_, name_;
  bool loop_ = false;
  std::vector<std::string> files_;
  std::optional<crease::SceneRef> scene_;
  std::size_t index_ = 0;
};

CREASE_PLUGIN(FileSource)
