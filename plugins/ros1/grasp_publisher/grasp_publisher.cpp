// Stage `ros_grasp_publisher`: publishes the chosen grasp (geometry_msgs/PoseStamped) and the
// candidates it was chosen from (geometry_msgs/PoseArray), in the cloud's frame and with its
// stamp, for a ROS grasp executor or RViz. Place it after the selector (and its fallback).
#include <crease/error.hpp>
#include <crease/frame.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>
#include <crease/ros1/conversions.hpp>
#include <crease/ros1/node.hpp>

#include <ros/ros.h>

#include <chrono>
#include <thread>

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  std::string grasp_topic = "/crease/grasp";
  std::string candidates_topic = "/crease/grasp_candidates";
  bool latch = true;
  long long wait_for_subscribers = 0;
  double wait_timeout = 10.0;
  double linger = 0.3;
  double master_timeout = 5.0;

  template <class A>
  void describe(A& a) {
    a.text("grasp_topic", grasp_topic, {}, "the PoseStamped topic");
    a.text("candidates_topic", candidates_topic, {}, "the PoseArray topic; empty = not published");
    a.boolean("latch", latch, "latched topics: a subscriber that connects later still gets the last grasp");
    a.integer("wait_for_subscribers", wait_for_subscribers, 0, 1000,
              "before the first grasp, wait until this many nodes subscribe to the grasp topic (0 = publish at once)");
    a.real("wait_timeout", wait_timeout, "s", 0.0, 3600.0, "how long to wait for them; then an error naming the topic");
    a.real("linger", linger, "s", 0.0, 60.0,
           "keep the process alive this long after the last message, so that roscpp's writer threads deliver it");
    a.real("master_timeout", master_timeout, "s", 0.1, 600.0, "how long to wait for the ROS master at configure");
  }
};
}  // namespace

class RosGraspPublisher final : public crease::Stage {
 public:
  static crease::PluginInfo info() {
    using namespace crease;
    return {"ros_grasp_publisher",
            PluginKind::stage,
            "Publishes the chosen grasp (geometry_msgs/PoseStamped) and the candidates (geometry_msgs/PoseArray) on ROS 1 topics",
            {port<GraspPose>("grasp", "the selected grasp, camera optical frame"),
             port<PoseList>("poses", "the candidate grasp frames", /*optional=*/true),
             port<Cloud>("cloud", "the frame's cloud: its frame id and stamp head the messages", /*optional=*/true)},
            {},
            crease::param_specs<Params>()};
  }

  void configure(const crease::ParamValues& p) override {
    const Params params = crease::read_params<Params>(p);
    ros::NodeHandle& nh = crease::ros1::node(params.master_timeout);
    const bool latch = params.latch;
    grasp_ = nh.advertise<geometry_msgs::PoseStamped>(params.grasp_topic, 4, latch);
    if (!params.candidates_topic.empty()) candidates_ = nh.advertise<geometry_msgs::PoseArray>(params.candidates_topic, 4, latch);
    wait_for_ = params.wait_for_subscribers;
    wait_timeout_s_ = params.wait_timeout;
    linger_s_ = params.linger;
  }

  void process(crease::StageContext& ctx) override {
    const crease::GraspPose& g = ctx.input<crease::GraspPose>("grasp");
    const crease::Cloud* cloud = ctx.optional_input<crease::Cloud>("cloud");
    const std::string frame_id = cloud ? cloud->frame_id : "sensor";
    const double stamp = cloud ? cloud->stamp_s : 0.0;
    if (wait_for_ > 0 && !waited_) {
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_timeout_s_);
      while (grasp_.getNumSubscribers() < static_cast<std::uint32_t>(wait_for_)) {
        if (std::chrono::steady_clock::now() >= deadline)
          throw crease::Error("ros_grasp_publisher: " + std::to_string(grasp_.getNumSubscribers()) + " of " +
                              std::to_string(wait_for_) + " subscribers on " + grasp_.getTopic() + " after " +
                              crease::ros1::seconds(wait_timeout_s_));
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      waited_ = true;
    }
    // Candidates first: a listener that acts on the grasp has its alternatives already.
    if (candidates_) {
      if (const crease::PoseList* poses = ctx.optional_input<crease::PoseList>("poses"))
        candidates_.publish(crease::ros1::to_pose_array(*poses, frame_id, stamp));
    }
    grasp_.publish(crease::ros1::to_pose_stamped(g, frame_id, stamp));
    published_ = true;
  }

  ~RosGraspPublisher() override {
    if (published_ && linger_s_ > 0) std::this_thread::sleep_for(std::chrono::duration<double>(linger_s_));
  }

 private:
  ros::Publisher grasp_, candidates_;
  long long wait_for_ = 0;
  double wait_timeout_s_ = 10, linger_s_ = 0.3;
  bool waited_ = false, published_ = false;
};

CREASE_PLUGIN(RosGraspPublisher)
