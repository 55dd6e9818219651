// Stage `ros_grasp_publisher`: publishes the chosen grasp (geometry_msgs/PoseStamped) and the
// candidates it was chosen from (geometry_msgs/PoseArray), in the cloud's frame and with its
// stamp, for a ROS grasp executor or RViz. Place it after the selector (and its fallback).
#include <crease/error.hpp>
#include <crease/frame.hpp>
#include <crease/plugin.hpp>
#include <crease/ros1/conversions.hpp>
#include <crease/ros1/node.hpp>

#include <ros/ros.h>

#include <chrono>
#include <thread>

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
            {param_text("grasp_topic", std::string("/crease/grasp"), {}, "the PoseStamped topic"),
             param_text("candidates_topic", std::string("/crease/grasp_candidates"), {}, "the PoseArray topic; empty = not published"),
             param_bool("latch", true, "latched topics: a subscriber that connects later still gets the last grasp"),
             param_int("wait_for_subscribers", 0, 0, 1000,
                       "before the first grasp, wait until this many nodes subscribe to the grasp topic (0 = publish at once)"),
             param_real("wait_timeout", 10.0, "s", 0.0, 3600.0, "how long to wait for them; then an error naming the topic"),
             param_real("linger", 0.3, "s", 0.0, 60.0,
                        "keep the process alive this long after the last message, so that roscpp's writer threads deliver it"),
             param_real("master_timeout", 5.0, "s", 0.1, 600.0, "how long to wait for the ROS master at configure")}};
  }

  void configure(const crease::ParamValues& p) override {
    ros::NodeHandle& nh = crease::ros1::node(p.real("master_timeout"));
    const bool latch = p.boolean("latch");
    grasp_ = nh.advertise<geometry_msgs::PoseStamped>(p.text("grasp_topic"), 4, latch);
    if (!p.text("candidates_topic").empty()) candidates_ = nh.advertise<geometry_msgs::PoseArray>(p.text("candidates_topic"), 4, latch);
    wait_for_ = p.integer("wait_for_subscribers");
    wait_timeout_s_ = p.real("wait_timeout");
    linger_s_ = p.real("linger");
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
