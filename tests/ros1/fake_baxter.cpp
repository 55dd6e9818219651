// A fake Baxter for the ROS tests: speaks the Baxter SDK topics like the robot does, and checks
// every command it gets against the robot's limits, independently of the driver under test.
//   publishes  <ns>/joint_states (all of Baxter's joints, alphabetical, as the robot does) at --rate
//   subscribes <ns>/limb/<arm>/joint_command (JointCommand), <ns>/end_effector/<arm>_gripper/command
// Velocity commands are integrated; like the robot, the arm holds still when commands stop for
// 0.2 s. On SIGINT/SIGTERM it writes --report (JSON): counts of commands and of violations
// (mode, names, speed over the limit, a position beyond a limit), the gripper commands, the
// final joints.
#include <crease/robot/arm.hpp>

#include <baxter_core_msgs/EndEffectorCommand.h>
#include <baxter_core_msgs/JointCommand.h>
#include <nlohmann/json.hpp>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>

namespace {
struct State {
  std::mutex mutex;
  crease::robot::ArmModel arm;
  std::vector<double> q, v;
  ros::WallTime last_command;
  long commands = 0, mode_violations = 0, name_violations = 0, speed_violations = 0, position_violations = 0;
  double max_speed_ratio = 0, min_margin = 1e9;
  std::vector<std::string> gripper;
  std::vector<std::string> problems;  // the first few, for the test's message
  void problem(const std::string& p) {
    if (problems.size() < 10) problems.push_back(p);
  }
};
std::vector<double> parse_list(const std::string& s) {
  std::vector<double> out;
  std::stringstream in(s);
  for (std::string x; std::getline(in, x, ',');) out.push_back(std::stod(x));
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "fake_baxter");
  std::string description = "baxter", arm = "right", report = "fake_baxter.json", joints, ns = "/robot";
  double rate = 100;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--description") description = v;
    else if (a == "--arm") arm = v;
    else if (a == "--joints") joints = v;
    else if (a == "--report") report = v;
    else if (a == "--rate") rate = std::stod(v);
    else if (a == "--namespace") ns = v;
    else { std::cerr << "fake_baxter: unknown option " << a << "\n"; return 2; }
  }
  State s;
  s.arm = crease::robot::load_arm(description, arm);
  const std::size_t n = s.arm.joints.size();
  s.q = joints.empty() ? std::vector<double>(n, 0.0) : parse_list(joints);
  if (s.q.size() != n) { std::cerr << "fake_baxter: --joints needs " << n << " values\n"; return 2; }
  s.v.assign(n, 0.0);
  ros::NodeHandle nh;
  const auto states = nh.advertise<sensor_msgs::JointState>(ns + "/joint_states", 10);
  const auto on_command = [&](const baxter_core_msgs::JointCommandConstPtr& m) {
    std::lock_guard<std::mutex> lock(s.mutex);
    ++s.commands;
    if (m->mode != baxter_core_msgs::JointCommand::VELOCITY_MODE) {
      ++s.mode_violations;
      s.problem("mode " + std::to_string(m->mode));
      return;
    }
    if (m->names.size() != m->command.size()) {
      ++s.name_violations;
      s.problem("names and command differ in size");
      return;
    }
    for (std::size_t k = 0; k < m->names.size(); ++k) {
      std::size_t j = 0;
      while (j < n && s.arm.joints[j].name != m->names[k]) ++j;
      if (j == n) {
        ++s.name_violations;
        s.problem("unknown joint " + m->names[k]);
        continue;
      }
      const double limit = s.arm.joints[j].max_velocity;
      s.max_speed_ratio = std::max(s.max_speed_ratio, std::abs(m->command[k]) / limit);
      if (!std::isfinite(m->command[k]) || std::abs(m->command[k]) > limit * (1 + 1e-9)) {
        ++s.speed_violations;
        s.problem(m->names[k] + " at " + std::to_string(m->command[k]) + " rad/s, limit " + std::to_string(limit));
        continue;
      }
      s.v[j] = m->command[k];
    }
    s.last_command = ros::WallTime::now();
  };
  const auto commands = nh.subscribe<baxter_core_msgs::JointCommand>(ns + "/limb/" + arm + "/joint_command", 10, on_command);
  const auto grips = nh.subscribe<baxter_core_msgs::EndEffectorCommand>(
      ns + "/end_effector/" + arm + "_gripper/command", 10, [&](const baxter_core_msgs::EndEffectorCommandConstPtr& m) {
        std::lock_guard<std::mutex> lock(s.mutex);
        s.gripper.push_back(m->command);
      });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  // Baxter's joint_states: head, both arms, torso, alphabetical; the other arm at zero.
  std::vector<std::string> names = {"head_nod", "head_pan"};
  const std::string other = arm == "right" ? "left" : "right";
  for (const char* j : {"e0", "e1", "s0", "s1", "w0", "w1", "w2"}) names.push_back((arm < other ? arm : other) + "_" + j);
  for (const char* j : {"e0", "e1", "s0", "s1", "w0", "w1", "w2"}) names.push_back((arm < other ? other : arm) + "_" + j);
  names.push_back("torso_t0");
  ros::WallRate tick(rate);
  const double dt = 1.0 / rate;
  while (ros::ok()) {
    sensor_msgs::JointState js;
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      if ((ros::WallTime::now() - s.last_command).toSec() > 0.2) std::fill(s.v.begin(), s.v.end(), 0.0);
      for (std::size_t j = 0; j < n; ++j) {
        s.q[j] += s.v[j] * dt;
        const auto& J = s.arm.joints[j];
        s.min_margin = std::min({s.min_margin, s.q[j] - J.lower, J.upper - s.q[j]});
        if (s.q[j] > J.upper + 1e-9 || s.q[j] < J.lower - 1e-9) {
          ++s.position_violations;
          s.problem(J.name + " at " + std::to_string(s.q[j]) + " rad, beyond [" + std::to_string(J.lower) + ", " + std::to_string(J.upper) + "]");
          s.q[j] = std::clamp(s.q[j], J.lower, J.upper);  // the hard stop
        }
      }
      js.header.stamp = ros::Time::now();
      for (const auto& name : names) {
        double q = 0, v = 0;
        for (std::size_t j = 0; j < n; ++j)
          if (s.arm.joints[j].name == name) q = s.q[j], v = s.v[j];
        js.name.push_back(name);
        js.position.push_back(q);
        js.velocity.push_back(v);
        js.effort.push_back(0);
      }
    }
    states.publish(js);
    tick.sleep();
  }
  std::lock_guard<std::mutex> lock(s.mutex);
  nlohmann::json j = {{"commands", s.commands},           {"mode_violations", s.mode_violations},
                      {"name_violations", s.name_violations}, {"speed_violations", s.speed_violations},
                      {"position_violations", s.position_violations}, {"max_speed_ratio", s.max_speed_ratio},
                      {"min_limit_margin_rad", s.min_margin}, {"gripper", s.gripper},
                      {"final_joints", s.q},                  {"problems", s.problems}};
  std::ofstream(report) << j.dump(2) << "\n";
  return 0;
}
