#include <crease/error.hpp>
#include <crease/ros1/node.hpp>

#include <ros/ros.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

namespace crease::ros1 {

std::string seconds(double s) {
  std::ostringstream out;
  out << s << " s";
  return out.str();
}

std::string master_uri() {
  const char* uri = std::getenv("ROS_MASTER_URI");
  return uri && *uri ? uri : "http://localhost:11311";
}

ros::NodeHandle& node(double master_timeout_s) {
  static std::mutex mutex;
  static std::unique_ptr<ros::NodeHandle> handle;
  static std::unique_ptr<ros::AsyncSpinner> spinner;
  std::lock_guard<std::mutex> lock(mutex);
  if (handle) return *handle;
  if (!ros::isInitialized()) {
    int argc = 0;
    // No SIGINT handler: crease's own process decides when to stop; no remapping from argv.
    ros::init(argc, nullptr, "crease", ros::init_options::NoSigintHandler | ros::init_options::AnonymousName);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(master_timeout_s);
  while (!ros::master::check()) {
    if (std::chrono::steady_clock::now() >= deadline)
      throw Error("no ROS master answers at " + master_uri() + " (waited " + seconds(master_timeout_s) +
                  "): start roscore, or set ROS_MASTER_URI");
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  handle = std::make_unique<ros::NodeHandle>();
  spinner = std::make_unique<ros::AsyncSpinner>(2);
  spinner->start();
  return *handle;
}

}  // namespace crease::ros1
