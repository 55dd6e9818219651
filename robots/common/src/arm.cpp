#include <crease/error.hpp>
#include <crease/robot/arm.hpp>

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
std::string where(const std::string& file, const YAML::Node& n) {
  return file + ":" + std::to_string(n.Mark().line + 1) + ":" + std::to_string(n.Mark().column + 1);
}
void only_keys(const std::string& file, const YAML::Node& n, const std::set<std::string>& allowed, const std::string& what) {
  if (!n.IsMap()) throw ConfigError({{file, n.Mark().line + 1, n.Mark().column + 1, "", "", what, "must be a mapping"}});
  for (const auto& kv : n) {
    const auto k = kv.first.as<std::string>();
    if (!allowed.count(k))
      throw ConfigError({{file, kv.first.Mark().line + 1, kv.first.Mark().column + 1, "", "", k, "unknown key in " + what}});
  }
  for (const auto& k : allowed)
    if (!n[k]) throw ConfigError({{file, n.Mark().line + 1, n.Mark().column + 1, "", "", k, "missing in " + what}});
}
Eigen::Vector3d vec3(const std::string& file, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence() || n.size() != 3)
    throw ConfigError({{file, n.Mark().line + 1, n.Mark().column + 1, "", "", key, "needs 3 numbers"}});
  return {n[0].as<double>(), n[1].as<double>(), n[2].as<double>()};
}
Eigen::Isometry3d origin(const std::string& file, const YAML::Node& n, const std::string& what) {
  only_keys(file, n, {"xyz", "rpy"}, what);
  return origin_xyz_rpy(vec3(file, n["xyz"], "xyz"), vec3(file, n["rpy"], "rpy"));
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
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw ConfigError({{file, e.mark.line + 1, e.mark.column + 1, "", "", "", e.msg}});
  }
  only_keys(file, root, {"name", "base_frame", "arms", "gripper"}, "the robot description");
  const YAML::Node arms = root["arms"];
  if (!arms[arm_name]) {
    std::string known;
    for (const auto& kv : arms) known += (known.empty() ? "" : ", ") + kv.first.as<std::string>();
    throw ConfigError({{file, arms.Mark().line + 1, arms.Mark().column + 1, "", "", arm_name, "no such arm; known: " + known}});
  }
  const YAML::Node a = arms[arm_name];
  only_keys(file, a, {"mount", "joints", "elbow_joint", "tool"}, "arm '" + arm_name + "'");
  ArmModel m;
  m.robot = root["name"].as<std::string>();
  m.arm = arm_name;
  m.mount = origin(file, a["mount"], "mount");
  m.tool = origin(file, a["tool"], "tool");
  for (const auto& j : a["joints"]) {
    only_keys(file, j, {"name", "xyz", "rpy", "lower", "upper", "velocity"}, "a joint");
    Joint joint;
    joint.name = j["name"].as<std::string>();
    joint.origin = origin_xyz_rpy(vec3(file, j["xyz"], "xyz"), vec3(file, j["rpy"], "rpy"));
    joint.lower = j["lower"].as<double>();
    joint.upper = j["upper"].as<double>();
    joint.max_velocity = j["velocity"].as<double>();
    if (!(joint.lower < joint.upper) || joint.max_velocity <= 0)
      throw ConfigError({{file, j.Mark().line + 1, j.Mark().column + 1, "", "", joint.name, "needs lower < upper and velocity > 0"}});
    m.joints.push_back(joint);
  }
  const std::string elbow = a["elbow_joint"].as<std::string>();
  m.elbow_joint = -1;
  for (int i = 0; i < m.dof(); ++i)
    if (m.joints[static_cast<std::size_t>(i)].name == elbow) m.elbow_joint = i;
  if (m.elbow_joint < 0) throw ConfigError({{file, a["elbow_joint"].Mark().line + 1, a["elbow_joint"].Mark().column + 1, "", "", "elbow_joint", "'" + elbow + "' is not a joint of this arm"}});
  (void)where;
  return m;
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
