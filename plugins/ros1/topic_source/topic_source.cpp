// Sensor `ros_topic`: frames from a live sensor_msgs/PointCloud2 topic (pico_flexx_driver's
// `/pico_flexx/points` by default) and the camera model from its CameraInfo. Each frame is the
// newest cloud that arrived after the previous frame was taken, so a slow pipeline skips frames
// rather than falling behind.
#include <crease/error.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>
#include <crease/ros1/conversions.hpp>
#include <crease/ros1/node.hpp>

#include <ros/ros.h>

#include <chrono>
#include <condition_variable>
#include <mutex>

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  std::string topic = "/pico_flexx/points";
  std::string camera_info_topic = "/pico_flexx/camera_info";
  long long frames = 0;
  double timeout = 10.0;
  double master_timeout = 5.0;

  template <class A>
  void describe(A& a) {
    a.text("topic", topic, {}, "the PointCloud2 topic");
    a.text("camera_info_topic", camera_info_topic, {}, "the CameraInfo topic; empty = none");
    a.integer("frames", frames, 0, 1e9, "stop after this many frames (0 = run until the topic goes quiet)");
    a.real("timeout", timeout, "s", 0.1, 3600.0,
           "how long to wait for a cloud: with `frames` unmet this is an error naming the topic and its publishers; "
           "with frames 0 the stream ends");
    a.real("master_timeout", master_timeout, "s", 0.1, 600.0, "how long to wait for the ROS master at configure");
  }
};
}  // namespace

class RosTopicSource final : public crease::Source {
 public:
  static crease::PluginInfo info() {
    using namespace crease;
    return {"ros_topic",
            PluginKind::sensor,
            "Subscribes to a live sensor_msgs/PointCloud2 topic (pico_flexx_driver layout) and its CameraInfo (ROS 1)",
            {},
            {port<Cloud>("cloud", "the organised cloud, sensor optical frame (the message's frame id and stamp), NaN = invalid")},
            crease::param_specs<Params>()};
  }

  void configure(const crease::ParamValues& p) override {
    const Params params = crease::read_params<Params>(p);
    topic_ = params.topic;
    frames_ = params.frames;
    timeout_s_ = params.timeout;
    ros::NodeHandle& nh = crease::ros1::node(params.master_timeout);
    sub_ = nh.subscribe<sensor_msgs::PointCloud2>(topic_, 2, [this](const sensor_msgs::PointCloud2ConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      latest_ = m;
      ++received_;
      arrived_.notify_all();
    });
    const std::string info_topic = params.camera_info_topic;
    if (!info_topic.empty())
      info_sub_ = nh.subscribe<sensor_msgs::CameraInfo>(info_topic, 1, [this](const sensor_msgs::CameraInfoConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex_);
        info_ = m;
      });
  }

  bool next(crease::Cloud& cloud) override {
    if (frames_ > 0 && read_ >= frames_) return false;
    sensor_msgs::PointCloud2ConstPtr msg;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      const bool got = arrived_.wait_for(lock, std::chrono::duration<double>(timeout_s_), [&] { return latest_ != nullptr; });
      if (!got) {
        if (frames_ == 0 && read_ > 0) return false;  // the stream went quiet: the run ends
        throw crease::InputError("no PointCloud2 on " + topic_ + " for " + crease::ros1::seconds(timeout_s_) + " (" +
                                 std::to_string(sub_.getNumPublishers()) + " publishers, master " + crease::ros1::master_uri() +
                                 "; frames read: " + std::to_string(read_) + ")");
      }
      msg.swap(latest_);
      if (info_ && !camera_) camera_ = crease::ros1::from_camera_info(*info_, "pmd PicoFlexx (" + info_sub_.getTopic() + ")");
    }
    cloud = crease::ros1::from_point_cloud2(*msg, topic_ + " seq " + std::to_string(msg->header.seq));
    name_ = "frame_" + std::to_string(read_);
    ++read_;
    return true;
  }
  std::string frame_name() const override { return name_; }
  std::optional<crease::CameraModel> camera() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return camera_;
  }

 private:
  std::string topic_, name_;
  long long frames_ = 0, read_ = 0, received_ = 0;
  double timeout_s_ = 10;
  ros::Subscriber sub_, info_sub_;
  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  sensor_msgs::PointCloud2ConstPtr latest_;
  sensor_msgs::CameraInfoConstPtr info_;
  std::optional<crease::CameraModel> camera_;
};

CREASE_PLUGIN(RosTopicSource)
