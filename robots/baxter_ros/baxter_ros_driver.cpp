#include "baxter_ros_driver.hpp"

#include <crease/error.hpp>
#include <crease/ros1/node.hpp>

#include <baxter_core_msgs/EndEffectorCommand.h>
#include <baxter_core_msgs/JointCommand.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <thread>

namespace crease::baxter_ros {

namespace {
template <class Ready>
bool wait_until(double timeout_s, Ready ready) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!ready()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}
}  // namespace

Connection::Connection(const robot::ArmModel& model, const DriverOptions& o) : model_(model) {
  ros::NodeHandle& nh = ros1::node(o.connect_timeout_s);
  states_topic = o.ns + "/joint_states";
  command_topic = o.ns + "/limb/" + o.arm + "/joint_command";
  gripper_topic = o.ns + "/end_effector/" + o.arm + "_gripper/command";
  states_ = nh.subscribe<sensor_msgs::JointState>(states_topic, 4, [this](const sensor_msgs::JointStateConstPtr& m) { on_state(m); });
  command = nh.advertise<baxter_core_msgs::JointCommand>(command_topic, 4);
  gripper = nh.advertise<baxter_core_msgs::EndEffectorCommand>(gripper_topic, 4);
  if (!wait_until(o.connect_timeout_s, [&] { return state().valid; })) {
    std::string names;
    for (const auto& j : model_.joints) names += (names.empty() ? "" : " ") + j.name;
    throw Error("baxter_ros: no joint state with " + names + " on " + states_topic + " within " +
                ros1::seconds(o.connect_timeout_s) + " (" + std::to_string(states_.getNumPublishers()) +
                " publishers, master " + ros1::master_uri() + ")");
  }
  if (!wait_until(o.connect_timeout_s, [&] { return command.getNumSubscribers() > 0 && gripper.getNumSubscribers() > 0; }))
    throw Error("baxter_ros: nobody subscribes to " + (command.getNumSubscribers() == 0 ? command_topic : gripper_topic) +
                " within " + ros1::seconds(o.connect_timeout_s) + ": is the robot enabled and its SDK running?");
}

void Connection::on_state(const sensor_msgs::JointStateConstPtr& m) {
  const int n = model_.dof();
  robot::Vector q(n), v(n);
  const bool has_velocity = m->velocity.size() == m->name.size();
  for (int i = 0; i < n; ++i) {
    const std::string& name = model_.joints[std::size_t(i)].name;
    std::size_t k = 0;
    while (k < m->name.size() && m->name[k] != name) ++k;
    if (k == m->name.size() || k >= m->position.size()) return;  // a state of other joints (the gripper's, the head's)
    q[i] = m->position[k];
    v[i] = has_velocity ? m->velocity[k] : 0.0;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  state_ = {q, v, std::chrono::steady_clock::now(), true};
}

Connection::State Connection::state() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return state_;
}

Driver::Driver(robot::ArmModel model, const robot::Vector& q_start, DriverOptions options, std::shared_ptr<Connection> connection)
    : model_(std::move(model)), options_(std::move(options)), connection_(std::move(connection)) {
  const robot::Vector q = joint_positions();
  for (int i = 0; i < model_.dof(); ++i)
    if (std::abs(q[i] - q_start[i]) > options_.start_tolerance_rad) {
      std::ostringstream s;
      s << "baxter_ros: the arm is not where the frame was taken from: " << model_.joints[std::size_t(i)].name << " is at "
        << q[i] << " rad, the observation pose has " << q_start[i] << " (tolerance " << options_.start_tolerance_rad
        << "); move it to the observation pose first";
      throw Error(s.str());
    }
  next_tick_ = std::chrono::steady_clock::now();
}

Driver::~Driver() {
  try {
    publish(robot::Vector::Zero(model_.dof()));
  } catch (...) {  // a destructor does not throw; the Baxter stops on its own 0.2 s after the last command
  }
}

robot::Vector Driver::joint_positions() const { return connection_->state().q; }
robot::Vector Driver::joint_velocities() const { return connection_->state().qdot; }

void Driver::send_joint_velocities(const robot::Vector& qdot) {
  if (qdot.size() != model_.dof())
    throw Error("baxter_ros: " + std::to_string(qdot.size()) + " velocities for " + std::to_string(model_.dof()) + " joints");
  const Connection::State s = connection_->state();
  const double age = std::chrono::duration<double>(std::chrono::steady_clock::now() - s.time).count();
  if (age > options_.state_timeout_s) {
    publish(robot::Vector::Zero(model_.dof()));  // stop, in case only the states are lost
    std::ostringstream m;
    m << "baxter_ros: joint states on " << connection_->states_topic << " stopped (the last is " << age << " s old, limit "
      << options_.state_timeout_s << " s); commanded zero velocity";
    throw Error(m.str());
  }
  // The driver, not the controller, guarantees the limits: each speed within its joint's limit,
  // and no joint driven past a position limit while this command can stay in force (until the next
  // one, or the arm's command timeout if that comes late: `command_hold_s`). The position is the
  // last joint state carried forward by its velocity over the state's age.
  robot::Vector v = qdot;
  const double dt = std::max(period_s(), options_.command_hold_s);
  for (int i = 0; i < model_.dof(); ++i) {
    const auto& j = model_.joints[std::size_t(i)];
    if (!std::isfinite(v[i])) throw Error("baxter_ros: non-finite velocity for " + j.name);
    if (std::abs(v[i]) > j.max_velocity) {
      v[i] = std::copysign(j.max_velocity, v[i]);
      ++velocity_clamps_;
    }
    // Stop at a position limit at the end of this period; motion back inside is always allowed.
    const double q = s.q[i] + (s.qdot.size() == s.q.size() ? s.qdot[i] * age : 0.0);
    const double next = q + v[i] * dt;
    if (next > j.upper && v[i] > 0) {
      v[i] = std::max(0.0, (j.upper - q) / dt);
      ++limit_stops_;
    } else if (next < j.lower && v[i] < 0) {
      v[i] = std::min(0.0, (j.lower - q) / dt);
      ++limit_stops_;
    }
  }
  publish(v);
}

void Driver::publish(const robot::Vector& qdot) {
  baxter_core_msgs::JointCommand cmd;
  cmd.mode = baxter_core_msgs::JointCommand::VELOCITY_MODE;
  for (int i = 0; i < model_.dof(); ++i) {
    cmd.names.push_back(model_.joints[std::size_t(i)].name);
    cmd.command.push_back(qdot[i]);
  }
  connection_->command.publish(cmd);
}

void Driver::set_gripper(bool closed) {
  baxter_core_msgs::EndEffectorCommand cmd;
  cmd.id = options_.gripper_id;
  cmd.command = closed ? baxter_core_msgs::EndEffectorCommand::CMD_GRIP : baxter_core_msgs::EndEffectorCommand::CMD_RELEASE;
  cmd.sender = "crease";
  cmd.sequence = ++sequence_;
  connection_->gripper.publish(cmd);
  closed_ = closed;
  // The jaws take time to close or open: hold the arm still meanwhile (zero velocity commands,
  // which keep the Baxter in velocity mode), so that the lift does not start with open jaws.
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.gripper_time_s);
  while (std::chrono::steady_clock::now() < until) {
    publish(robot::Vector::Zero(model_.dof()));
    wait_period();
  }
}

void Driver::wait_period() {
  next_tick_ += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(period_s()));
  const auto now = std::chrono::steady_clock::now();
  if (next_tick_ < now) next_tick_ = now;  // late (a slow period): do not try to catch up with a burst
  std::this_thread::sleep_until(next_tick_);
}

}  // namespace crease::baxter_ros
