#include <crease/control/task_priority.hpp>
#include <crease/error.hpp>

#include <Eigen/SVD>
#include <crease/yaml.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>

namespace crease::control {

double bell_down(double x, double x0, double x1) {
  if (x0 == x1) return x <= x0 ? 1.0 : 0.0;
  const double s = std::clamp((x - x0) / (x1 - x0), 0.0, 1.0);
  return 0.5 * (1.0 + std::cos(M_PI * s));
}

Matrix regularised_pinv(const Matrix& M, double threshold, double lambda) {
  Eigen::JacobiSVD<Matrix> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vector& s = svd.singularValues();
  Matrix S = Matrix::Zero(M.cols(), M.rows());
  for (int i = 0; i < s.size(); ++i) {
    const double p = lambda * bell_down(s[i], 0.0, threshold);
    const double d = s[i] * s[i] + p;
    S(i, i) = d > 0 ? s[i] / d : 0.0;
  }
  return svd.matrixV() * S * svd.matrixU().transpose();
}

Eigen::Matrix<double, 6, 1> pose_error(const Eigen::Isometry3d& current, const Eigen::Isometry3d& goal) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = goal.translation() - current.translation();
  const Eigen::AngleAxisd aa(goal.linear() * current.linear().transpose());
  e.tail<3>() = aa.axis() * aa.angle();
  return e;
}

Vector scale_to_limits(const Vector& qdot, const Vector& vmax) {
  double ratio = 1.0;
  for (int i = 0; i < qdot.size(); ++i) ratio = std::max(ratio, std::abs(qdot[i]) / vmax[i]);
  return qdot / ratio;
}

namespace {
class JointLimits final : public Task {
 public:
  JointLimits(double band, double gain) : band_(band), gain_(gain) {}
  std::string name() const override { return "joint_limits"; }
  void update(const State& s, Matrix& J, Vector& xdot, Vector& a) const override {
    const int n = s.model->dof();
    J = Matrix::Identity(n, n);
    xdot = Vector::Zero(n);
    a = Vector::Zero(n);
    const Vector lo = s.model->lower(), hi = s.model->upper();
    for (int i = 0; i < n; ++i) {
      const double al = bell_down(s.q[i], lo[i] + 0.25 * band_, lo[i] + band_);
      const double au = bell_down(-s.q[i], -hi[i] + 0.25 * band_, -hi[i] + band_);
      if (al >= au) { a[i] = al; xdot[i] = gain_ * (lo[i] + band_ - s.q[i]); }
      else { a[i] = au; xdot[i] = gain_ * (hi[i] - band_ - s.q[i]); }
    }
  }
 private:
  double band_, gain_;
};

class EndEffector final : public Task {
 public:
  EndEffector(double kp, double ko) : kp_(kp), ko_(ko) {}
  std::string name() const override { return "end_effector"; }
  void update(const State& s, Matrix& J, Vector& xdot, Vector& a) const override {
    J = s.model->jacobian(s.q);
    const auto e = pose_error(s.model->forward(s.q), s.goal);
    xdot = s.goal_twist;
    xdot.head<3>() += kp_ * e.head<3>();
    xdot.tail<3>() += ko_ * e.tail<3>();
    a = Vector::Ones(6);
  }
 private:
  double kp_, ko_;
};

class ElbowHeight final : public Task {
 public:
  ElbowHeight(double min, double band, double gain) : min_(min), band_(band), gain_(gain) {}
  std::string name() const override { return "elbow_height"; }
  void update(const State& s, Matrix& J, Vector& xdot, Vector& a) const override {
    J = s.model->elbow_jacobian(s.q).row(2);
    const double z = s.model->elbow(s.q).z();
    xdot = Vector::Constant(1, gain_ * (min_ + band_ - z));
    a = Vector::Constant(1, bell_down(z, min_, min_ + band_));
  }
 private:
  double min_, band_, gain_;
};

double manipulability(const robot::ArmModel& m, const Vector& q) {
  const Matrix J = m.jacobian(q);
  return std::sqrt(std::max(0.0, (J * J.transpose()).determinant()));
}

class Manipulability final : public Task {
 public:
  Manipulability(double threshold, double band, double gain) : thr_(threshold), band_(band), gain_(gain) {}
  std::string name() const override { return "manipulability"; }
  void update(const State& s, Matrix& J, Vector& xdot, Vector& a) const override {
    const int n = s.model->dof();
    const double w = manipulability(*s.model, s.q);
    J = Matrix::Zero(1, n);
    const double h = 1e-6;  // central differences: the analytic gradient needs the Hessian
    for (int i = 0; i < n; ++i) {
      Vector qp = s.q, qm = s.q;
      qp[i] += h;
      qm[i] -= h;
      J(0, i) = (manipulability(*s.model, qp) - manipulability(*s.model, qm)) / (2 * h);
    }
    xdot = Vector::Constant(1, gain_ * (thr_ - w));
    a = Vector::Constant(1, bell_down(w, thr_ - band_, thr_));
  }
 private:
  double thr_, band_, gain_;
};

class VelocityMinimisation final : public Task {
 public:
  std::string name() const override { return "velocity_minimisation"; }
  void update(const State& s, Matrix& J, Vector& xdot, Vector& a) const override {
    const int n = s.model->dof();
    J = Matrix::Identity(n, n);
    xdot = Vector::Zero(n);
    a = Vector::Ones(n);
  }
};
}  // namespace

std::unique_ptr<Task> joint_limits_task(double band, double gain) { return std::make_unique<JointLimits>(band, gain); }
std::unique_ptr<Task> end_effector_task(double kp, double ko) { return std::make_unique<EndEffector>(kp, ko); }
std::unique_ptr<Task> elbow_height_task(double min, double band, double gain) { return std::make_unique<ElbowHeight>(min, band, gain); }
std::unique_ptr<Task> manipulability_task(double t, double b, double g) { return std::make_unique<Manipulability>(t, b, g); }
std::unique_ptr<Task> velocity_minimisation_task() { return std::make_unique<VelocityMinimisation>(); }

TaskPriorityController::TaskPriorityController(std::vector<std::unique_ptr<Task>> tasks, SolverOptions options)
    : tasks_(std::move(tasks)), options_(options) {
  if (tasks_.empty()) throw Error("task-priority controller: no tasks");
}

Vector TaskPriorityController::solve(const State& s) const {
  const int n = s.model->dof();
  const Matrix I = Matrix::Identity(n, n);
  Vector rho = Vector::Zero(n);
  Matrix Q = I;
  Matrix J;
  Vector xdot, a;
  for (const auto& task : tasks_) {
    task->update(s, J, xdot, a);
    const Matrix A = a.asDiagonal();
    const Matrix X = J * Q;
    const Matrix XtAX = X.transpose() * A * X;
    const Matrix IQ = I - Q;
    const Matrix pinv_AQ =
        regularised_pinv(XtAX + options_.eta * IQ.transpose() * IQ, options_.pinv_threshold, options_.pinv_lambda) * X.transpose() * A * A;
    const Matrix W = X * pinv_AQ;
    const Matrix pinv_AI = regularised_pinv(XtAX, options_.pinv_threshold, options_.pinv_lambda) * X.transpose() * A * A;
    rho = rho + Q * pinv_AI * W * (xdot - J * rho);
    Q = Q * (I - pinv_AI * X);
  }
  return rho;
}

TaskPriorityController default_controller() {
  std::vector<std::unique_ptr<Task>> t;
  t.push_back(joint_limits_task(0.15, 1.0));
  t.push_back(end_effector_task(2.0, 2.0));
  t.push_back(elbow_height_task(0.05, 0.10, 1.0));
  t.push_back(manipulability_task(0.02, 0.01, 0.5));
  t.push_back(velocity_minimisation_task());
  return TaskPriorityController(std::move(t), SolverOptions{});
}

TaskPriorityController load_controller(const std::string& file) {
  // Every problem of the file at once (yaml::Checker), each with file:line:col and key.
  yaml::Checker c(file);
  const YAML::Node root = c.load(file);
  c.throw_if_any();
  SolverOptions o;
  std::vector<std::unique_ptr<Task>> tasks;
  c.guard([&] {
    if (!c.keys(root, {"solver", "tasks"}, {"solver", "tasks"}, "the controller")) return;
    const YAML::Node solver = root["solver"];
    if (c.keys(solver, {"pinv_threshold", "pinv_lambda", "eta"}, {"pinv_threshold", "pinv_lambda", "eta"}, "solver")) {
      const auto t = c.real(solver, "pinv_threshold"), l = c.real(solver, "pinv_lambda"), e = c.real(solver, "eta");
      if (t && l && e) {
        o = SolverOptions{*t, *l, *e};
        if (*t <= 0 || *l < 0 || *e <= 0) c.add(solver, "solver", "needs pinv_threshold > 0, pinv_lambda >= 0 and eta > 0");
      }
    }
    const YAML::Node list = root["tasks"];
    if (!list.IsSequence() || list.size() == 0 || list.size() > 32) {
      c.add(list, "tasks", "must be a list of 1 to 32 tasks");
      return;
    }
    for (const auto& t : list) {
      const auto type = t.IsMap() ? c.text(t, "type") : std::nullopt;
      if (!t.IsMap()) c.add(t, "tasks", "each task must be a map with 'type'");
      if (!type) continue;
      auto task = [&](const std::set<std::string>& keys) {
        std::set<std::string> all = keys;
        all.insert("type");
        if (!c.keys(t, all, all, "task '" + *type + "'")) return std::vector<double>{};
        std::vector<double> v;
        for (const auto& k : keys) {  // std::set: alphabetical
          auto x = c.real(t, k);
          if (!x) return std::vector<double>{};
          if (*x < 0 || (k == "band" && *x == 0)) {
            c.add(t[k], k, k == "band" ? "must be positive" : "must not be negative");
            return std::vector<double>{};
          }
          v.push_back(*x);
        }
        return v;
      };
      if (*type == "joint_limits") {
        if (auto v = task({"band", "gain"}); !v.empty()) tasks.push_back(joint_limits_task(v[0], v[1]));
      } else if (*type == "end_effector") {
        if (auto v = task({"orientation_gain", "position_gain"}); !v.empty()) tasks.push_back(end_effector_task(v[1], v[0]));
      } else if (*type == "elbow_height") {
        if (auto v = task({"band", "gain", "min_height"}); !v.empty()) tasks.push_back(elbow_height_task(v[2], v[0], v[1]));
      } else if (*type == "manipulability") {
        if (auto v = task({"band", "gain", "threshold"}); !v.empty()) tasks.push_back(manipulability_task(v[2], v[0], v[1]));
      } else if (*type == "velocity_minimisation") {
        if (c.keys(t, {"type"}, {"type"}, "task 'velocity_minimisation'")) tasks.push_back(velocity_minimisation_task());
      } else {
        c.add(t["type"], "type", "unknown task '" + *type + "'; known: joint_limits, end_effector, elbow_height, manipulability, velocity_minimisation");
      }
    }
  });
  for (auto& d : c.diagnostics()) d.plugin = "task_priority";
  c.throw_if_any();
  return TaskPriorityController(std::move(tasks), o);
}

Vector damped_least_squares(const State& s, double kp, double ko, double damping) {
  const Matrix J = s.model->jacobian(s.q);
  const auto e = pose_error(s.model->forward(s.q), s.goal);
  Eigen::Matrix<double, 6, 1> xdot = s.goal_twist;
  xdot.head<3>() += kp * e.head<3>();
  xdot.tail<3>() += ko * e.tail<3>();
  const Matrix JJt = J * J.transpose() + damping * damping * Matrix::Identity(6, 6);
  return J.transpose() * JJt.ldlt().solve(xdot);
}

bool within_reach(const robot::ArmModel& m, const Eigen::Vector3d& target, double* distance, double* reach) {
  const Eigen::Vector3d shoulder = (m.mount * m.joints[0].origin).translation();
  double r = m.tool.translation().norm();
  for (std::size_t i = 1; i < m.joints.size(); ++i) r += m.joints[i].origin.translation().norm();
  const double d = (target - shoulder).norm();
  if (distance) *distance = d;
  if (reach) *reach = r;
  return d <= r;
}

ReachResult reach(robot::ArmDriver& arm, const Eigen::Isometry3d& goal, const TaskPriorityController* controller, Method method,
                  double timeout_s, double tol_m, double tol_rad, double max_acceleration) {
  ReachResult r;
  const auto& m = arm.model();
  double dist = 0, max_reach = 0;
  if (!within_reach(m, goal.translation(), &dist, &max_reach)) {
    r.reason = "unreachable: target " + std::to_string(dist) + " m from the shoulder, reach " + std::to_string(max_reach) + " m";
    return r;
  }
  const double dt = arm.period_s();
  const Eigen::Isometry3d start = m.forward(arm.joint_positions());
  const Eigen::Quaterniond q0(start.linear()), q1(goal.linear());
  // Reference: straight line and slerp with a cubic time scaling (zero speed at both ends),
  // at most 0.25 m/s and 0.8 rad/s on average.
  const double T = std::max({0.5, 1.5 * (goal.translation() - start.translation()).norm() / 0.25, 1.5 * q0.angularDistance(q1) / 0.8});
  Vector previous = Vector::Zero(m.dof()), previous_raw = Vector::Zero(m.dof());
  const Vector vmax = m.max_velocity(), lo = m.lower(), hi = m.upper();
  double best = 1e9, best_time = 0;
  for (double t = 0; t < timeout_s; t += dt) {
    const double tau = std::min(1.0, t / T);
    const double sc = 3 * tau * tau - 2 * tau * tau * tau, dsc = t < T ? (6 * tau - 6 * tau * tau) / T : 0.0;
    State s;
    s.q = arm.joint_positions();
    s.model = &m;
    s.goal.translation() = start.translation() + sc * (goal.translation() - start.translation());
    s.goal.linear() = q0.slerp(sc, q1).toRotationMatrix();
    s.goal_twist.head<3>() = dsc * (goal.translation() - start.translation());
    const Eigen::AngleAxisd total(q1 * q0.inverse());
    s.goal_twist.tail<3>() = dsc * total.angle() * total.axis();
    Vector qdot = method == Method::task_priority ? controller->solve(s) : damped_least_squares(s, 2.0, 2.0, 0.05);
    qdot = scale_to_limits(qdot, vmax);
    r.raw_max_velocity_step = std::max(r.raw_max_velocity_step, (qdot - previous_raw).cwiseAbs().maxCoeff());
    previous_raw = qdot;
    // Acceleration bound: what a real arm's joint controllers would do to a step anyway.
    const double max_step = max_acceleration * dt;
    qdot = previous + (qdot - previous).cwiseMax(-max_step).cwiseMin(max_step);
    for (int i = 0; i < m.dof(); ++i)
      if (s.q[i] + qdot[i] * dt < lo[i] || s.q[i] + qdot[i] * dt > hi[i]) { ++r.limit_violations; break; }
    r.max_velocity_step = std::max(r.max_velocity_step, (qdot - previous).cwiseAbs().maxCoeff());
    r.max_velocity_ratio = std::max(r.max_velocity_ratio, (qdot.cwiseAbs().array() / vmax.array()).maxCoeff());
    previous = qdot;
    arm.send_joint_velocities(qdot);
    arm.wait_period();
    r.trajectory.push_back(arm.joint_positions());
    const auto e = pose_error(m.forward(arm.joint_positions()), goal);
    r.position_error_m = e.head<3>().norm();
    r.orientation_error_rad = e.tail<3>().norm();
    r.time_s = t + dt;
    if (t >= T && r.position_error_m < tol_m && r.orientation_error_rad < tol_rad) {
      r.reached = true;
      r.reason = "reached";
      return r;
    }
    const double err = r.position_error_m + 0.1 * r.orientation_error_rad;
    if (err < best - 5e-4) { best = err; best_time = t; }
    if (t > T && t - best_time > 2.0) {
      r.reason = "unreachable: stalled " + std::to_string(1000 * r.position_error_m) + " mm / " +
                 std::to_string(r.orientation_error_rad * 180 / M_PI) + " deg from the target";
      return r;
    }
  }
  r.reason = "timeout: " + std::to_string(1000 * r.position_error_m) + " mm from the target after " + std::to_string(timeout_s) + " s";
  return r;
}

}  // namespace crease::control
