#include <crease/error.hpp>
#include <crease/robot/arm.hpp>

#include <crease/yaml.hpp>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <unistd.h>

namespace crease::robot {

Eigen::Isometry3d origin_xyz_rpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = xyz;
  return X;
}

Vector ArmModel::lower() const {
  Vector v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints[static_cast<std::size_t>(i)].lower;
  return v;
}
Vector ArmModel::upper() const {
  Vector v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints[static_cast<std::size_t>(i)].upper;
  return v;
}
Vector ArmModel::max_velocity() const {
  Vector v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints[static_cast<std::size_t>(i)].max_velocity;
  return v;
}

namespace {
Eigen::Isometry3d rot_z(double q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(q, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}
}  // namespace

std::vector<Eigen::Isometry3d> ArmModel::frames(const Vector& q) const {
  if (q.size() != dof()) throw Error(robot + " " + arm + ": expected " + std::to_string(dof()) + " joint values, got " + std::to_string(q.size()));
  std::vector<Eigen::Isometry3d> out;
  Eigen::Isometry3d X = mount;
  for (int i = 0; i < dof(); ++i) {
    X = X * joints[static_cast<std::size_t>(i)].origin * rot_z(q[i]);
    out.push_back(X);
  }
  out.push_back(X * tool);
  return out;
}

Eigen::Isometry3d ArmModel::forward(const Vector& q) const { return frames(q).back(); }

Matrix ArmModel::jacobian(const Vector& q) const {
  const auto f = frames(q);
  const Eigen::Vector3d p = f.back().translation();
  Matrix J(6, dof());
  for (int i = 0; i < dof(); ++i) {
    const Eigen::Vector3d z = f[static_cast<std::size_t>(i)].linear().col(2), o = f[static_cast<std::size_t>(i)].translation();
    J.block<3, 1>(0, i) = z.cross(p - o);
    J.block<3, 1>(3, i) = z;
  }
  return J;
}

Eigen::Vector3d ArmModel::elbow(const Vector& q) const { return frames(q)[static_cast<std::size_t>(elbow_joint)].translation(); }

Matrix ArmModel::elbow_jacobian(const Vector& q) const {
  const auto f = frames(q);
  const Eigen::Vector3d p = f[static_cast<std::size_t>(elbow_joint)].translation();
  Matrix J = Matrix::Zero(3, dof());
  for (int i = 0; i < elbow_joint; ++i)
    J.col(i) = f[static_cast<std::size_t>(i)].linear().col(2).cross(p - f[static_cast<std::size_t>(i)].translation());
  return J;
}

// ------------------------------------------------------------------ description loading
namespace {
Eigen::Isometry3d origin(yaml::Checker& c, const YAML::Node& parent, const std::string& key) {
  const YAML::Node n = parent[key];
  if (!n) {
    c.add(parent, key, "missing");
    return Eigen::Isometry3d::Identity();
  }
  if (!c.keys(n, {"xyz", "rpy"}, {"xyz", "rpy"}, key)) return Eigen::Isometry3d::Identity();
  const auto xyz = c.reals(n, "xyz", 3), rpy = c.reals(n, "rpy", 3);
  if (!xyz || !rpy) return Eigen::Isometry3d::Identity();
  return origin_xyz_rpy({(*xyz)[0], (*xyz)[1], (*xyz)[2]}, {(*rpy)[0], (*rpy)[1], (*rpy)[2]});
}
}  // namespace

std::string find_robot_description(const std::string& name) {
  namespace fs = std::filesystem;
  if (name.find('/') != std::string::npos || fs::path(name).extension() == ".yaml") {
    if (!fs::exists(name)) throw InputError("robot description '" + name + "' does not exist");
    return name;
  }
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("CREASE_ROBOT_PATH")) dirs.emplace_back(env);
  std::error_code ec;
  const auto exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path() / ".." / "share" / "crease" / "robots");
#ifdef CREASE_INSTALL_ROBOT_DIR
  dirs.emplace_back(CREASE_INSTALL_ROBOT_DIR);
#endif
  std::string tried;
  for (const auto& d : dirs) {
    const auto p = d / name / (name + ".yaml");
    if (fs::exists(p)) return p.string();
    tried += "\n  " + p.string();
  }
  throw InputError("no robot description for '" + name + "'; looked in:" + tried);
}

ArmModel load_arm(const std::string& description, const std::string& arm_name) {
  const std::string file = find_robot_description(description);
  // Every problem of the file is collected and thrown at once (yaml::Checker), with file:line:col.
  yaml::Checker c(file);
  const YAML::Node root = c.load(file);
  c.throw_if_any();
  ArmModel m;
  m.arm = arm_name;
  c.guard([&] {
    if (!c.keys(root, {"name", "base_frame", "arms", "gripper"}, {"name", "base_frame", "arms", "gripper"}, "the robot description")) return;
    m.robot = c.text(root, "name").value_or("");
    c.text(root, "base_frame");
    const YAML::Node arms = root["arms"];
    if (!arms.IsMap()) {
      c.add(arms, "arms", "must be a map of arm name: arm");
      return;
    }
    if (!arms[arm_name]) {
      std::string known;
      for (const auto& kv : arms)
        if (auto k = c.key_text(kv.first)) known += (known.empty() ? "" : ", ") + *k;
      c.add(arms, arm_name, "no such arm; known: " + known);
      return;
    }
    const YAML::Node a = arms[arm_name];
    if (!c.keys(a, {"mount", "joints", "elbow_joint", "tool"}, {"mount", "joints", "elbow_joint", "tool"}, "arm '" + arm_name + "'")) return;
    m.mount = origin(c, a, "mount");
    m.tool = origin(c, a, "tool");
    const YAML::Node joints = a["joints"];
    if (!joints.IsSequence() || joints.size() == 0 || joints.size() > 64) {
      c.add(joints, "joints", "must be a list of 1 to 64 joints");
      return;
    }
    for (const auto& j : joints) {
      if (!c.keys(j, {"name", "xyz", "rpy", "lower", "upper", "velocity"}, {"name", "xyz", "rpy", "lower", "upper", "velocity"}, "a joint")) continue;
      Joint joint;
      joint.name = c.text(j, "name").value_or("");
      const auto xyz = c.reals(j, "xyz", 3), rpy = c.reals(j, "rpy", 3);
      const auto lower = c.real(j, "lower"), upper = c.real(j, "upper"), velocity = c.real(j, "velocity");
      if (!xyz || !rpy || !lower || !upper || !velocity) continue;
      joint.origin = origin_xyz_rpy({(*xyz)[0], (*xyz)[1], (*xyz)[2]}, {(*rpy)[0], (*rpy)[1], (*rpy)[2]});
      joint.lower = *lower;
      joint.upper = *upper;
      joint.max_velocity = *velocity;
      if (!(joint.lower < joint.upper) || joint.max_velocity <= 0) c.add(j, joint.name, "needs lower < upper and velocity > 0");
      m.joints.push_back(joint);
    }
    const auto elbow = c.text(a, "elbow_joint");
    m.elbow_joint = -1;
    for (int i = 0; i < m.dof(); ++i)
      if (elbow && m.joints[static_cast<std::size_t>(i)].name == *elbow) m.elbow_joint = i;
    if (elbow && m.elbow_joint < 0) c.add(a["elbow_joint"], "elbow_joint", "'" + *elbow + "' is not a joint of this arm");
  });
  c.throw_if_any();
  return m;
}

GripperSpec load_gripper(const std::string& description) {
  const std::string file = find_robot_description(description);
  yaml::Checker c(file);
  const YAML::Node root = c.load(file);
  c.throw_if_any();
  GripperSpec g;
  c.guard([&] {
    const YAML::Node n = root["gripper"];
    if (!n || !n.IsMap()) {
      c.add(n ? n : root, "gripper", "the robot description needs a 'gripper' map");
      return;
    }
    const std::set<std::string> keys = {"finger_length", "pad_width", "finger_thickness", "open_gap", "closed_gap", "closing_axis"};
    if (!c.keys(n, keys, keys, "the gripper")) return;
    const auto L = c.real(n, "finger_length"), W = c.real(n, "pad_width"), T = c.real(n, "finger_thickness");
    const auto open = c.real(n, "open_gap"), closed = c.real(n, "closed_gap");
    if (auto axis = c.text(n, "closing_axis"); axis && *axis != "y")
      c.add(n["closing_axis"], "closing_axis", "crease's planners and judges close along the endpoint's y axis; got '" + *axis + "'");
    if (!L || !W || !T || !open || !closed) return;
    g = {*L, *W, *T, *open, *closed};
    if (!(*L > 0 && *W > 0 && *T > 0)) c.add(n, "gripper", "finger_length, pad_width and finger_thickness must be positive");
    if (!(*closed >= 0 && *closed < *open)) c.add(n, "gripper", "needs 0 <= closed_gap < open_gap");
  });
  c.throw_if_any();
  return g;
}

// ------------------------------------------------------------------ simulated arm
SimulatedArm::SimulatedArm(ArmModel model, Vector q0, double rate_hz)
    : model_(std::move(model)), q_(std::move(q0)), dt_(1.0 / rate_hz) {
  if (q_.size() != model_.dof()) throw Error("simulated arm: q0 has " + std::to_string(q_.size()) + " values");
  qdot_ = command_ = Vector::Zero(model_.dof());
}

void SimulatedArm::send_joint_velocities(const Vector& qdot) {
  if (qdot.size() != model_.dof() || !qdot.allFinite()) throw Error("simulated arm: bad velocity command");
  command_ = qdot;
}

void SimulatedArm::wait_period() {
  const Vector vmax = model_.max_velocity(), lo = model_.lower(), hi = model_.upper();
  for (int i = 0; i < model_.dof(); ++i) {
    double v = command_[i];
    if (std::abs(v) > vmax[i] * (1 + 1e-9)) { v = std::copysign(vmax[i], v); ++velocity_clamps_; }
    double q = q_[i] + v * dt_;
    if (q < lo[i] || q > hi[i]) { q = std::clamp(q, lo[i], hi[i]); v = (q - q_[i]) / dt_; ++limit_stops_; }
    q_[i] = q;
    qdot_[i] = v;
  }
}

}  // namespace crease::robot
