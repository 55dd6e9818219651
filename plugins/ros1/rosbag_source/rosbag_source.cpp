// Sensor `rosbag`: replays PicoFlexx recordings from ROS 1 bag files: the PointCloud2 messages of
// one topic (pico_flexx_driver's `/pico_flexx/points` by default), in time order, and the
// camera model from the bag's CameraInfo. Needs no ROS master: the bag is read as a file.
#include <crease/error.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>
#include <crease/ros1/conversions.hpp>

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <set>

namespace fs = std::filesystem;

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  std::string path;
  std::string topic = "/pico_flexx/points";
  std::string camera_info_topic = "/pico_flexx/camera_info";
  long long max_frames = 0;
  bool loop = false;

  template <class A>
  void describe(A& a) {
    a.required_text("path", path, {}, "a .bag file, or a directory of them (read in name order)");
    a.text("topic", topic, {}, "the PointCloud2 topic");
    a.text("camera_info_topic", camera_info_topic, {},
           "the CameraInfo topic giving the camera model; empty or absent from the bag = no model");
    a.integer("max_frames", max_frames, 0, 1e9, "stop after this many frames (0 = all)");
    a.boolean("loop", loop, "start again at the first frame after the last (for long-running demos)");
  }
};
}  // namespace

class RosbagSource final : public crease::Source {
 public:
  static crease::PluginInfo info() {
    using namespace crease;
    return {"rosbag",
            PluginKind::sensor,
            "Replays sensor_msgs/PointCloud2 frames (pico_flexx_driver layout) and the CameraInfo from ROS 1 bag files",
            {},
            {port<Cloud>("cloud", "the organised cloud, sensor optical frame (the message's frame id and stamp), NaN = invalid")},
            crease::param_specs<Params>()};
  }

  void configure(const crease::ParamValues& p) override {
    const Params params = crease::read_params<Params>(p);
    topic_ = params.topic;
    info_topic_ = params.camera_info_topic;
    max_frames_ = params.max_frames;
    loop_ = params.loop;
    const std::string path = params.path;
    std::error_code ec;
    if (!fs::exists(path, ec)) throw crease::InputError("input '" + path + "' does not exist");
    if (fs::is_directory(path, ec)) {
      for (const auto& e : fs::directory_iterator(path))
        if (e.is_regular_file() && e.path().extension() == ".bag") files_.push_back(e.path().string());
      std::sort(files_.begin(), files_.end());
      if (files_.empty()) throw crease::InputError("input directory '" + path + "' holds no .bag file");
    } else {
      files_.push_back(path);
    }
    // Open every bag now: a bag that is not one, or lacks the topic, is refused before the first frame.
    for (const auto& f : files_) {
      rosbag::Bag bag;
      open(bag, f);
      rosbag::View all(bag);
      std::set<std::string> topics;
      bool has_topic = false;
      for (const rosbag::ConnectionInfo* c : all.getConnections()) {
        topics.insert(c->topic + " (" + c->datatype + ")");
        if (c->topic == topic_) {
          has_topic = true;
          if (c->datatype != "sensor_msgs/PointCloud2")
            throw crease::InputError("bag '" + f + "': topic " + topic_ + " holds " + c->datatype + ", not sensor_msgs/PointCloud2");
        }
      }
      if (!has_topic) {
        std::string known;
        for (const auto& t : topics) known += "\n    " + t;
        throw crease::InputError("bag '" + f + "' has no topic " + topic_ + "; its topics:" + (known.empty() ? " none" : known));
      }
      if (!camera_ && !info_topic_.empty()) {
        rosbag::View infos(bag, rosbag::TopicQuery(info_topic_));
        for (const rosbag::MessageInstance& m : infos) {
          if (auto info = m.instantiate<sensor_msgs::CameraInfo>()) {
            camera_ = crease::ros1::from_camera_info(*info, "pmd PicoFlexx (" + f + ")");
            break;
          }
        }
      }
    }
  }

  bool next(crease::Cloud& cloud) override {
    if (max_frames_ > 0 && read_ >= max_frames_) return false;
    while (true) {
      if (!view_ || it_ == view_->end()) {
        if (!open_next()) return false;
        continue;
      }
      const auto index = index_in_bag_++;
      auto msg = it_->instantiate<sensor_msgs::PointCloud2>();  // before ++: the iterator owns the instance
      ++it_;
      if (!msg) throw crease::InputError("bag '" + files_[file_ - 1] + "': message " + std::to_string(index) + " on " + topic_ + " is not a PointCloud2");
      const std::string origin = files_[file_ - 1] + " " + topic_ + " #" + std::to_string(index);
      cloud = crease::ros1::from_point_cloud2(*msg, origin);
      name_ = fs::path(files_[file_ - 1]).stem().string() + "_" + std::to_string(index);
      ++read_;
      return true;
    }
  }
  std::string frame_name() const override { return name_; }
  std::optional<crease::CameraModel> camera() const override { return camera_; }

 private:
  static void open(rosbag::Bag& bag, const std::string& f) {
    try {
      bag.open(f, rosbag::bagmode::Read);
    } catch (const rosbag::BagException& e) {
      throw crease::InputError("cannot read bag '" + f + "': " + e.what());
    }
  }
  bool open_next() {
    if (file_ >= files_.size()) {
      if (!loop_ || read_ == 0) return false;
      file_ = 0;
    }
    view_.reset();
    bag_ = std::make_unique<rosbag::Bag>();
    open(*bag_, files_[file_++]);
    view_ = std::make_unique<rosbag::View>(*bag_, rosbag::TopicQuery(topic_));
    it_ = view_->begin();
    index_in_bag_ = 0;
    return true;
  }

  std::string topic_, info_topic_, name_;
  long long max_frames_ = 0, read_ = 0;
  bool loop_ = false;
  std::vector<std::string> files_;
  std::size_t file_ = 0, index_in_bag_ = 0;
  std::unique_ptr<rosbag::Bag> bag_;
  std::unique_ptr<rosbag::View> view_;
  rosbag::View::iterator it_;
  std::optional<crease::CameraModel> camera_;
};

CREASE_PLUGIN(RosbagSource)
