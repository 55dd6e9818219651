#include <crease/error.hpp>
#include <crease/geometry.hpp>
#include <crease/machine/registration.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <nanoflann.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <pcl/features/fpfh.h>
#include <pcl/point_types.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdlib>

namespace crease::machine {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

struct PointsAdaptor {
  const std::vector<Eigen::Vector3f>* pts = nullptr;
  std::size_t kdtree_get_point_count() const { return pts->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*pts)[i][static_cast<Eigen::Index>(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const { return false; }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>, PointsAdaptor, 3>;

using PN = pcl::PointNormal;
using Feature = pcl::FPFHSignature33;

pcl::PointCloud<PN>::Ptr to_pcl(const std::vector<Eigen::Vector3f>& p, const std::vector<Eigen::Vector3f>& n) {
  pcl::PointCloud<PN>::Ptr c(new pcl::PointCloud<PN>);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!n[i].allFinite()) continue;
    PN q;
    q.x = p[i].x(), q.y = p[i].y(), q.z = p[i].z();
    q.normal_x = n[i].x(), q.normal_y = n[i].y(), q.normal_z = n[i].z();
    c->push_back(q);
  }
  return c;
}

pcl::PointCloud<Feature>::Ptr fpfh(const pcl::PointCloud<PN>::Ptr& c, double radius) {
  pcl::FPFHEstimation<PN, PN, Feature> est;
  est.setInputCloud(c);
  est.setInputNormals(c);
  est.setSearchMethod(pcl::search::KdTree<PN>::Ptr(new pcl::search::KdTree<PN>));
  est.setRadiusSearch(radius);
  pcl::PointCloud<Feature>::Ptr f(new pcl::PointCloud<Feature>);
  est.compute(*f);
  return f;
}

// Drops points whose feature came out NaN (too few neighbours), keeping clouds and features aligned.
void drop_nan_features(pcl::PointCloud<PN>::Ptr& c, pcl::PointCloud<Feature>::Ptr& f) {
  pcl::PointCloud<PN>::Ptr c2(new pcl::PointCloud<PN>);
  pcl::PointCloud<Feature>::Ptr f2(new pcl::PointCloud<Feature>);
  for (std::size_t i = 0; i < f->size(); ++i)
    if (std::isfinite((*f)[i].histogram[0])) c2->push_back((*c)[i]), f2->push_back((*f)[i]);
  c = c2;
  f = f2;
}

Eigen::Isometry3d exp_se3(const Eigen::Matrix<double, 6, 1>& d) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = d.head<3>();
  const double a = w.norm();
  if (a > 1e-12) X.linear() = Eigen::AngleAxisd(a, w / a).toRotationMatrix();
  X.translation() = d.tail<3>();
  return X;
}
}  // namespace

ScenePoints scene_points(const Cloud& cloud) {
  ScenePoints s;
  s.points.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.valid(i) && cloud.points[i].allFinite()) s.points.push_back(cloud.points[i]);
  return s;
}

struct Registrar::Impl {
  MachineModel model;
  RegistrationParams p;
  // ICP target: the model at full resolution with normals, in a nanoflann tree (built once).
  std::vector<Eigen::Vector3f> icp_points, icp_normals;
  std::vector<float> icp_reflectance;  // per ICP point: the mean of the model points' nearest to it (empty: none)
  double ring_face_height_m = 0;       // Registrar::ring_face_height
  PointsAdaptor icp_adaptor;
  std::unique_ptr<Tree> icp_tree;
  // Global-step target: downsampled model with normals and FPFH (built once).
  pcl::PointCloud<PN>::Ptr feature_cloud;
  pcl::PointCloud<Feature>::Ptr features;
  pcl::SampleConsensusPrerejective<PN, PN, Feature> scp;
  bool scp_target_set = false;

  // Nearest model point (ICP target) of q, model frame: its index and squared distance.
  std::uint32_t nearest(const Eigen::Vector3f& q, float& d2) const {
    std::uint32_t idx = 0;
    nanoflann::KNNResultSet<float, std::uint32_t> rs(1);
    rs.init(&idx, &d2);
    icp_tree->findNeighbors(rs, q.data(), nanoflann::SearchParams());
    return idx;
  }

  // Point-to-plane ICP of scene points (camera frame) to the model; returns X_MC.
  // Hand-written rather than pcl::IterativeClosestPointWithNormals: PCL's correspondence search
  // goes through FLANN, which opens an OpenMP region per query (~1.5 us each here, build notes),
  // and a warm frame needs ~10^5 queries; nanoflann answers them without that overhead.
  Eigen::Isometry3d icp(const std::vector<Eigen::Vector3f>& src, Eigen::Isometry3d X_MC, double& fitness, double& rmse) const {
    return icp_with(p, src, X_MC, fitness, rmse);
  }
  // `closeness` (optional): the mean over the scene points of exp(-r^2 / 2 s^2), r the
  // point-to-plane residual of an inlier, s = robust_scale: unlike fitness (a 1 cm gate) it tells
  // a fit a few millimetres off from the right one.
  Eigen::Isometry3d icp_with(const RegistrationParams& p, const std::vector<Eigen::Vector3f>& src, Eigen::Isometry3d X_MC, double& fitness,
                             double& rmse, double* closeness = nullptr, double* slide_constraint = nullptr) const {
    const int n_it = std::max(1, p.icp_iterations);
    for (int it = 0; it < n_it; ++it) {
      const double s = n_it == 1 ? 1.0 : static_cast<double>(it) / (n_it - 1);
      const double gate = p.icp_start_distance_m * std::pow(p.icp_end_distance_m / p.icp_start_distance_m, s);
      const float gate2 = static_cast<float>(gate * gate);
      Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
      int used = 0;
      const Eigen::Matrix3f R = X_MC.linear().cast<float>();
      const Eigen::Vector3f t = X_MC.translation().cast<float>();
      for (const auto& ps : src) {
        const Eigen::Vector3f q = R * ps + t;
        float d2 = 0;
        const std::uint32_t idx = nearest(q, d2);
        if (d2 > gate2) continue;
        const Eigen::Vector3d n = icp_normals[idx].cast<double>();
        const Eigen::Vector3d qd = q.cast<double>();
        const double r = (qd - icp_points[idx].cast<double>()).dot(n);
        Eigen::Matrix<double, 6, 1> J;
        J.head<3>() = qd.cross(n);
        J.tail<3>() = n;
        // Cauchy weight: cloth lying on the machine, a few mm off its surface, pulls less.
        const double w = 1.0 / (1.0 + (r * r) / (p.robust_scale_m * p.robust_scale_m));
        A += w * J * J.transpose();
        b += w * J * r;
        ++used;
      }
      if (used < 30) break;
      const Eigen::Matrix<double, 6, 1> d = A.ldlt().solve(-b);
      if (!d.allFinite()) break;
      X_MC = exp_se3(d) * X_MC;
      if (d.head<3>().norm() < 1e-6 && d.tail<3>().norm() < 1e-6 && s > 0.5) break;
    }
    // Acceptance measures.
    const float in2 = static_cast<float>(p.inlier_distance_m * p.inlier_distance_m);
    int inliers = 0;
    double sum2 = 0, close = 0;
    Eigen::Matrix3d normals = Eigen::Matrix3d::Zero();  // sum of n n^T: the translational part of the ICP's normal matrix
    const Eigen::Matrix3f R = X_MC.linear().cast<float>();
    const Eigen::Vector3f t = X_MC.translation().cast<float>();
    for (const auto& ps : src) {
      const Eigen::Vector3f q = R * ps + t;
      float d2 = 0;
      const std::uint32_t idx = nearest(q, d2);
      if (d2 > in2) continue;
      const double r = (q - icp_points[idx]).dot(icp_normals[idx]);
      sum2 += r * r;
      close += std::exp(-0.5 * r * r / (p.robust_scale_m * p.robust_scale_m));
      const Eigen::Vector3d n = icp_normals[idx].cast<double>();
      normals += n * n.transpose();
      ++inliers;
    }
    if (slide_constraint)
      *slide_constraint = inliers ? Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(normals / inliers, Eigen::EigenvaluesOnly).eigenvalues()(0) : 0.0;
    fitness = src.empty() ? 0.0 : static_cast<double>(inliers) / static_cast<double>(src.size());
    if (closeness) *closeness = src.empty() ? 0.0 : close / static_cast<double>(src.size());
    rmse = inliers ? std::sqrt(sum2 / inliers) : 0.0;
    return X_MC;
  }

  // Candidate front planes of a scene: up to three RANSAC planes (PCL), each found among the
  // points the earlier ones left, normals toward the camera. Empty: too few points.
  std::vector<Plane> front_planes(const Cloud& cloud, std::string& why) const {
    const int W = static_cast<int>(cloud.width), H = static_cast<int>(cloud.height);
    pcl::PointCloud<pcl::PointXYZ>::Ptr pts(new pcl::PointCloud<pcl::PointXYZ>);
    for (int r = 0; r < H; r += 2)
      for (int c = 0; c < W; c += 2) {
        const std::size_t i = static_cast<std::size_t>(r) * W + c;
        if (cloud.valid(i)) pts->push_back({cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z()});
      }
    if (pts->size() < 200) { why = "too few valid points for the front plane"; return {}; }
    std::vector<std::uint8_t> used(pts->size(), 0);
    std::vector<Plane> planes;
    for (int attempt = 0; attempt < 3; ++attempt) {
      pcl::PointCloud<pcl::PointXYZ>::Ptr rest(new pcl::PointCloud<pcl::PointXYZ>);
      std::vector<std::size_t> rest_idx;
      for (std::size_t k = 0; k < pts->size(); ++k)
        if (!used[k]) rest->push_back((*pts)[k]), rest_idx.push_back(k);
      if (rest->size() < 200) break;
      pcl::SACSegmentation<pcl::PointXYZ> seg;
      seg.setModelType(pcl::SACMODEL_PLANE);
      if (const auto up = vertical_front_up()) {
        // Up is known and the machine's front stands vertical: only vertical planes can be it (not
        // the floor, nor a big cloth hanging slanted over the panel).
        seg.setModelType(pcl::SACMODEL_PARALLEL_PLANE);
        seg.setAxis(up->cast<float>());
        seg.setEpsAngle(p.max_up_error_rad);
      }
      seg.setMethodType(pcl::SAC_RANSAC);
      seg.setDistanceThreshold(0.008);
      seg.setMaxIterations(300);
      seg.setInputCloud(rest);
      pcl::PointIndices inl;
      pcl::ModelCoefficients coef;
      std::srand(4242);
      seg.segment(inl, coef);
      if (coef.values.size() != 4 || inl.indices.size() < 200) break;
      for (int k : inl.indices) used[rest_idx[static_cast<std::size_t>(k)]] = 1;
      Plane pl;
      pl.normal = Eigen::Vector3d(coef.values[0], coef.values[1], coef.values[2]);
      const double nn = pl.normal.norm();
      pl.normal /= nn;
      pl.offset = coef.values[3] / nn;
      if (pl.offset < 0) pl.normal = -pl.normal, pl.offset = -pl.offset;  // toward the camera
      planes.push_back(pl);
    }
    if (planes.empty()) why = "no plane of 200 points in the scene";
    return planes;
  }

  // The world's up in the camera, when it is known and the model's front stands vertical in the
  // world (within 5 deg); else none.
  std::optional<Eigen::Vector3d> vertical_front_up() const {
    if (!frame_up_C) return std::nullopt;
    const Eigen::Vector3d n_W = model.X_WM->linear() * model.front.normal;
    if (std::abs(n_W.normalized().z()) > std::sin(5.0 * M_PI / 180.0)) return std::nullopt;
    return frame_up_C;
  }

  // The world's up in the camera during one cold() call, when the cloud carries the camera's
  // orientation and the model its pose in the world (see RegistrationParams::max_up_error_rad).
  std::optional<Eigen::Vector3d> frame_up_C;
  // A hypothesis X_MC stands upright (within max_up_error_rad), or nothing is known of up.
  bool upright(const Eigen::Isometry3d& X_MC) const {
    if (!frame_up_C) return true;
    const Eigen::Vector3d machine_up_C = X_MC.linear().transpose() * model.X_WM->linear().transpose() * Eigen::Vector3d::UnitZ();
    return std::acos(std::clamp(machine_up_C.dot(*frame_up_C), -1.0, 1.0)) <= p.max_up_error_rad;
  }

  // The plane_opening global step. Returns candidate X_MC starts, best first (empty: not found).
  std::vector<Eigen::Isometry3d> plane_opening(const Cloud& cloud, const std::vector<Eigen::Vector3f>& coarse,
                                               const std::vector<Plane>& planes, std::string& why) const {
    const int W = static_cast<int>(cloud.width), H = static_cast<int>(cloud.height);
    const double r_open = model.opening_radius_m;
    for (const Plane& pl : planes) {
      // Rim candidates: pixels on or a little in front of the plane (the panel, a door ring or
      // gasket standing proud of it) next to a pixel well behind it (the drum): the occluding
      // edge of the opening, which projects onto the opening's circle.
      std::vector<std::uint8_t> on(cloud.size(), 0);
      for (std::size_t i = 0; i < cloud.size(); ++i)
        if (cloud.valid(i)) {
          const double h = pl.signed_distance(cloud.points[i].cast<double>());
          on[i] = h > -0.01 && h < 0.15;
        }
      Eigen::Vector3d u, v;
      pl.basis(u, v);
      pcl::PointCloud<pcl::PointXYZ>::Ptr rim(new pcl::PointCloud<pcl::PointXYZ>);
      for (int r = 1; r + 1 < H; ++r)
        for (int c = 1; c + 1 < W; ++c) {
          const std::size_t i = static_cast<std::size_t>(r) * W + c;
          if (!on[i]) continue;
          bool edge = false;
          for (std::size_t j : {i - 1, i + 1, i - W, i + W})
            edge |= cloud.valid(j) ? pl.signed_distance(cloud.points[j].cast<double>()) < -0.03 : false;
          if (!edge) continue;
          const Eigen::Vector3d q = pl.project(cloud.points[i].cast<double>());
          rim->push_back({static_cast<float>(q.dot(u)), static_cast<float>(q.dot(v)), 0.f});
        }
      if (rim->size() < 20) continue;
      // Up to three circles per plane (an arc of the ring's outline can win the first RANSAC);
      // every one gives roll hypotheses, all scored by the same coarse ICP.
      struct Hyp { double fitness; Eigen::Isometry3d X_MC; };
      std::vector<Hyp> hyps;
      RegistrationParams coarse_p = p;
      coarse_p.icp_iterations = 8;
      coarse_p.icp_start_distance_m = 0.06;
      coarse_p.icp_end_distance_m = 0.025;
      coarse_p.inlier_distance_m = 0.015;
      const Eigen::Matrix3d R0 = Eigen::Quaterniond::FromTwoVectors(model.front.normal, pl.normal).toRotationMatrix();
      for (int circle = 0; circle < 3 && rim->size() >= 20; ++circle) {
        pcl::SACSegmentation<pcl::PointXYZ> cs;
        cs.setModelType(pcl::SACMODEL_CIRCLE2D);
        cs.setMethodType(pcl::SAC_RANSAC);
        cs.setDistanceThreshold(0.006);
        cs.setRadiusLimits(0.9 * r_open, 1.1 * r_open);
        cs.setMaxIterations(500);
        cs.setInputCloud(rim);
        pcl::PointIndices cin;
        pcl::ModelCoefficients cc;
        std::srand(4243 + circle);
        cs.segment(cin, cc);
        if (cc.values.size() != 3 || cin.indices.size() < 15) break;
        const Eigen::Vector3d centre_C = pl.project(Eigen::Vector3d::Zero()) + cc.values[0] * u + cc.values[1] * v;
        // The model's front normal onto the plane's, then every roll about it.
        for (int k = 0; k < p.roll_steps; ++k) {
          const double a = 2 * M_PI * k / p.roll_steps;
          Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();
          X_CM.linear() = Eigen::AngleAxisd(a, pl.normal).toRotationMatrix() * R0;
          X_CM.translation() = centre_C - X_CM.linear() * model.opening_centre;
          if (!upright(X_CM.inverse())) continue;  // gravity fixes the roll, when it is known
          double f = 0, e = 0;
          const Eigen::Isometry3d X_MC = icp_with(coarse_p, coarse, X_CM.inverse(), f, e);
          hyps.push_back({f, X_MC});
        }
        // Next circle from the rim points this one did not explain.
        std::vector<std::uint8_t> taken(rim->size(), 0);
        for (int k : cin.indices) taken[static_cast<std::size_t>(k)] = 1;
        pcl::PointCloud<pcl::PointXYZ>::Ptr left(new pcl::PointCloud<pcl::PointXYZ>);
        for (std::size_t k = 0; k < rim->size(); ++k)
          if (!taken[k]) left->push_back((*rim)[k]);
        rim = left;
      }
      if (hyps.empty()) continue;
      std::sort(hyps.begin(), hyps.end(), [](const Hyp& a, const Hyp& b) { return a.fitness > b.fitness; });
      std::vector<Eigen::Isometry3d> out;
      for (std::size_t k = 0; k < std::min<std::size_t>(4, hyps.size()); ++k) out.push_back(hyps[k].X_MC);
      return out;
    }
    if (why.empty()) why = "no plane in the scene carries a door opening of radius " + std::to_string(r_open).substr(0, 5) + " m";
    return {};
  }

  // The plane_template global step. Each candidate plane fixes 3 of the 6 degrees of freedom
  // (its normal and offset, taken as the model's front); the other three (the roll about the
  // normal and the 2-D translation in the plane) are searched exhaustively: scene and model are
  // rasterised on their planes into class maps (drum: well behind the front; panel; proud: the
  // door ring, the open door), and for every roll the translation that maximises
  // agreement - disagreement is found by cross-correlation (cv::dft; the model side is
  // transformed once). Unlike the opening's circle it needs no depth edge at the rim, so it works
  // when the drum is full of cloth or the view shows only the lower lip. Returns X_MC starts.
  std::vector<Eigen::Isometry3d> plane_template(const Cloud& cloud, const std::vector<Eigen::Vector3f>& coarse,
                                                const std::vector<Plane>& planes, std::string& why) const {
    const double cell = p.template_cell_m;
    const int W = static_cast<int>(cloud.width), H = static_cast<int>(cloud.height);
    Eigen::Vector3d uM, vM;
    model.front.basis(uM, vM);
    const Eigen::Vector3d nM = model.front.normal, m0 = -model.front.offset * nM;
    struct Hyp { double score; Eigen::Isometry3d X_MC; int roll = 0; };
    std::vector<Hyp> hyps;
    for (const Plane& pl : planes) {
      std::vector<Hyp> on_plane;
      Eigen::Vector3d uS, vS;
      pl.basis(uS, vS);
      std::vector<Eigen::Vector3d> xyh;  // in-plane coordinates and height above the plane
      Eigen::Vector2d centre = Eigen::Vector2d::Zero();
      for (int r = 0; r < H; r += 2)
        for (int c = 0; c < W; c += 2) {
          const std::size_t i = static_cast<std::size_t>(r) * W + c;
          if (!cloud.valid(i)) continue;
          const Eigen::Vector3d q = cloud.points[i].cast<double>();
          const double h = pl.signed_distance(q);
          if (std::abs(h) > kMaxTemplateHeight) continue;
          xyh.emplace_back(q.dot(uS), q.dot(vS), h);
          centre += xyh.back().head<2>();
        }
      if (xyh.size() < 200) continue;
      centre /= static_cast<double>(xyh.size());
      const double radius = kTemplateRadius;
      const int T = template_size;
      const double px0 = template_x0 - T * cell, py0 = template_y0 - T * cell;
      for (int k = 0; k < p.roll_steps; ++k) {
        const double a = 2 * M_PI * k / p.roll_steps;
        const Eigen::Rotation2Dd Ra(a);
        std::vector<Eigen::Vector3d> rotated;
        rotated.reserve(xyh.size());
        for (const auto& e : xyh) {
          const Eigen::Vector2d s = Ra * (e.head<2>() - centre);
          if (s.norm() <= radius) rotated.emplace_back(s.x(), s.y(), e.z());
        }
        const auto templ = class_maps(rotated, -radius, -radius, T, T, cell);
        // score(d) = sum over classes of templ_c (x) (2 model_c - model_any)(x + d): agreement
        // minus disagreement where both are known, by FFT (the model's spectra are built once).
        cv::Mat sum, spec, prod;
        for (int c = 0; c < 3; ++c) {
          cv::Mat t(template_spectra[0].size(), CV_32F, cv::Scalar(0));
          templ[static_cast<std::size_t>(c)].copyTo(t(cv::Rect(0, 0, T, T)));
          cv::dft(t, spec);
          cv::mulSpectrums(template_spectra[static_cast<std::size_t>(c)], spec, prod, 0, true);
          if (sum.empty()) sum = prod;
          else sum += prod;
        }
        cv::Mat score;
        cv::dft(sum, score, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT);
        cv::Mat valid = score(cv::Rect(0, 0, template_valid.width, template_valid.height)).clone();
        // The two best shifts of this roll (the second away from the first): the 2 cm grid's
        // phase can tip a near-tie either way.
        for (int peak = 0; peak < 2; ++peak) {
          double best = 0;
          cv::Point at;
          cv::minMaxLoc(valid, nullptr, &best, nullptr, &at);
          // Sub-cell peak: a parabola through the peak and its neighbours, per axis.
          auto offset = [&](int dx, int dy) {
            const int x = at.x, y = at.y;
            if (x - dx < 0 || y - dy < 0 || x + dx >= valid.cols || y + dy >= valid.rows) return 0.0;
            const double a = valid.at<float>(y - dy, x - dx), b = valid.at<float>(y, x), c = valid.at<float>(y + dy, x + dx);
            const double den = a - 2 * b + c;
            return den < 0 ? std::clamp(0.5 * (a - c) / den, -0.5, 0.5) : 0.0;
          };
          const double sx = at.x + offset(1, 0), sy = at.y + offset(0, 1);
          cv::circle(valid, at, 3, cv::Scalar(-1e9), cv::FILLED);
          // Model coordinates of a scene point s: Ra (s - centre) + t'.
          const Eigen::Vector2d t_prime(px0 + sx * cell + radius, py0 + sy * cell + radius);
          const Eigen::Vector2d t = t_prime - Ra * centre;
          Eigen::Matrix3d B_M, B_S, R2 = Eigen::Matrix3d::Identity();
          B_M << uM, vM, nM;
          B_S << uS, vS, pl.normal;
          R2.topLeftCorner<2, 2>() = Ra.toRotationMatrix();
          Eigen::Isometry3d X_MC = Eigen::Isometry3d::Identity();
          X_MC.linear() = B_M * R2 * B_S.transpose();
          X_MC.translation() = m0 + uM * t.x() + vM * t.y() + pl.offset * nM;
          if (upright(X_MC)) on_plane.push_back({best, X_MC, k});
        }
      }
      // The best four rolls of every plane, 20 deg apart, two shifts each (a floor seen wide can
      // outscore the front on raw agreement; the coarse ICP below tells them apart).
      std::sort(on_plane.begin(), on_plane.end(), [](const Hyp& a, const Hyp& b) { return a.score > b.score; });
      const int apart = std::max(1, p.roll_steps / 18);
      std::vector<Hyp> kept;
      std::vector<int> rolls;
      for (const auto& h : on_plane) {
        bool near = false, same = false;
        for (int r : rolls) {
          const int d = std::abs(h.roll - r);
          near |= d != 0 && std::min(d, p.roll_steps - d) < apart;
          same |= d == 0;
        }
        if (near) continue;
        if (!same) {
          if (rolls.size() == 4) continue;
          rolls.push_back(h.roll);
        }
        kept.push_back(h);
      }
      hyps.insert(hyps.end(), kept.begin(), kept.end());
    }
    if (hyps.empty()) {
      why = "no plane in the scene for the template match";
      return {};
    }
    // The best matches by a coarse ICP, as the opening's roll hypotheses.
    RegistrationParams coarse_p = p;
    coarse_p.icp_iterations = 8;
    coarse_p.icp_start_distance_m = 0.06;
    coarse_p.icp_end_distance_m = 0.025;
    coarse_p.inlier_distance_m = 0.015;
    std::vector<Hyp> refined;
    for (std::size_t k = 0; k < hyps.size(); ++k) {
      double f = 0, e = 0;
      refined.push_back({0, icp_with(coarse_p, coarse, hyps[k].X_MC, f, e)});
      refined.back().score = f;
    }
    std::sort(refined.begin(), refined.end(), [](const Hyp& a, const Hyp& b) { return a.score > b.score; });
    std::vector<Eigen::Isometry3d> out;
    for (std::size_t k = 0; k < std::min<std::size_t>(4, refined.size()); ++k) out.push_back(refined[k].X_MC);
    return out;
  }

  // Class maps of points given as (x, y, height) on a plane: cells of `cell` metres from (x0, y0),
  // the frontmost height per cell classed as drum (well behind), panel or proud; map 3 = any class.
  static std::array<cv::Mat, 4> class_maps(const std::vector<Eigen::Vector3d>& xyh, double x0, double y0, int cols, int rows, double cell) {
    cv::Mat top(rows, cols, CV_32F, cv::Scalar(-1e9f));
    for (const auto& e : xyh) {
      const int c = static_cast<int>(std::floor((e.x() - x0) / cell)), r = static_cast<int>(std::floor((e.y() - y0) / cell));
      if (c < 0 || r < 0 || c >= cols || r >= rows) continue;
      float& h = top.at<float>(r, c);
      h = std::max(h, static_cast<float>(e.z()));
    }
    std::array<cv::Mat, 4> m;
    for (auto& x : m) x = cv::Mat(rows, cols, CV_32F, cv::Scalar(0));
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        const float h = top.at<float>(r, c);
        if (h < -1e8f) continue;
        const int k = h < -0.03f ? 0 : (std::abs(h) <= 0.012f ? 1 : (h > 0.02f ? 2 : -1));
        if (k < 0) continue;
        m[static_cast<std::size_t>(k)].at<float>(r, c) = 1.f;
        m[3].at<float>(r, c) = 1.f;
      }
    return m;
  }
  static constexpr double kMaxTemplateHeight = 0.3;  // farther from the plane: not the front (the floor beyond, a wall)
  static constexpr double kTemplateRadius = 0.6;     // scene points this far from their centroid on the plane take part
  // The model's class maps on its front plane, T cells of nothing around, combined per class as
  // 2 model_c - model_any and transformed (cv::dft, CCS) once; template_valid: the shifts that
  // keep a T x T template inside the padded maps.
  std::array<cv::Mat, 3> template_spectra;
  cv::Size template_valid;
  int template_size = 0;
  double template_x0 = 0, template_y0 = 0;

  // Free-space check: of the model points that project into the image in front of the camera,
  // the fraction where the camera sees *through* them (the scene point on that pixel lies more
  // than 3 cm behind the model surface). A model slid along its own front plane puts panel where
  // the camera looks into the drum; point-to-point fitness cannot tell, this can.
  double see_through(const Cloud& cloud, const Eigen::Isometry3d& X_CM) const {
    const auto K = estimate_pinhole(cloud);
    if (!K || !cloud.organized()) return 0.0;
    int seen = 0, through = 0;
    for (std::size_t i = 0; i < icp_points.size(); i += 7) {
      const Eigen::Vector3d q = X_CM * icp_points[i].cast<double>();
      if (q.z() < 0.1) continue;
      const Eigen::Vector3d n = X_CM.linear() * icp_normals[i].cast<double>();
      if (n.dot(q) > 0) continue;  // faces away from the camera: would not be seen
      const Eigen::Vector2d px = K->project(q);
      const int c = static_cast<int>(px.x()), r = static_cast<int>(px.y());
      if (c < 2 || r < 2 || c >= K->width - 2 || r >= K->height - 2) continue;
      const std::size_t j = static_cast<std::size_t>(r) * cloud.width + static_cast<std::size_t>(c);
      if (!cloud.valid(j)) continue;
      ++seen;
      through += cloud.points[j].norm() > q.norm() + 0.03;
    }
    return seen > 100 ? static_cast<double>(through) / seen : 0.0;
  }

  void accept(RegistrationResult& r) const {
    const double max_in_front = p.max_in_front;
    const double f = r.front_fitness;
    const bool see_ok = r.see_through <= p.max_see_through && f - r.see_through >= p.min_fitness_minus_see_through;
    if (r.in_front > max_in_front) {
      r.ok = false;
      r.reason = std::to_string(static_cast<int>(100 * r.in_front)) + "% of the scene lies in front of the aligned machine front (max " +
                 std::to_string(static_cast<int>(100 * max_in_front)) + "%): too little of the machine is seen to trust the fit";
      return;
    }
    if (r.slide_constraint < p.min_slide_constraint && f >= p.min_fitness && r.rmse_m <= p.max_rmse_m && see_ok) {
      r.ok = false;
      r.reason = "the view does not fix the machine's position (weakest direction " + std::to_string(r.slide_constraint).substr(0, 6) +
                 " < " + std::to_string(p.min_slide_constraint).substr(0, 6) + "): it shows flat panel and floor, which slide along each other";
      return;
    }
    r.ok = f >= p.min_fitness && r.rmse_m <= p.max_rmse_m && see_ok;
    if (!r.ok && f >= p.min_fitness && r.rmse_m <= p.max_rmse_m) {
      r.reason = "the camera sees through " + std::to_string(static_cast<int>(100 * r.see_through)) + "% of the aligned model (max " +
                 std::to_string(static_cast<int>(100 * p.max_see_through)) + "%, and fitness minus that at least " +
                 std::to_string(p.min_fitness_minus_see_through).substr(0, 4) + "): the model is off where the scene is open";
      return;
    }
    if (!r.ok)
      r.reason = "fitness " + std::to_string(f).substr(0, 5) + " over the points not in front of the machine (min " + std::to_string(p.min_fitness).substr(0, 4) +
                 "), inlier RMSE " + std::to_string(r.rmse_m * 1000).substr(0, 5) + " mm (max " +
                 std::to_string(p.max_rmse_m * 1000).substr(0, 4) + " mm)";
  }
};

Registrar::Registrar(const MachineModel& model, const RegistrationParams& params) : impl_(std::make_unique<Impl>()) {
  auto& I = *impl_;
  I.model = model;
  I.p = params;
  const Eigen::Vector3f viewpoint = (model.opening_centre + model.front.normal * 1.0).cast<float>();
  // ICP target at a fine resolution; normals from a 2 cm neighbourhood.
  I.icp_points = voxel_downsample(model.points, std::max(0.003, params.icp_voxel_m * 0.5));
  I.icp_normals = estimate_normals(I.icp_points, 0.02, viewpoint);
  {
    std::vector<Eigen::Vector3f> p, n;
    for (std::size_t i = 0; i < I.icp_points.size(); ++i)
      if (I.icp_normals[i].allFinite()) p.push_back(I.icp_points[i]), n.push_back(I.icp_normals[i]);
    I.icp_points.swap(p);
    I.icp_normals.swap(n);
  }
  if (I.icp_points.size() < 200) throw InputError("machine model '" + model.path + "': too few points with a surface normal for registration");
  I.icp_adaptor.pts = &I.icp_points;
  I.icp_tree = std::make_unique<Tree>(3, I.icp_adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  I.icp_tree->buildIndex();
  // The model's reflectance carried onto the ICP points (the difference map's reflectance check).
  if (!model.reflectance.empty()) {
    if (model.reflectance.size() != model.points.size())
      throw InputError("machine model '" + model.path + "': " + std::to_string(model.reflectance.size()) + " reflectance values for " +
                       std::to_string(model.points.size()) + " points");
    std::vector<double> sum(I.icp_points.size(), 0.0);
    std::vector<int> count(I.icp_points.size(), 0);
    for (std::size_t i = 0; i < model.points.size(); ++i) {
      if (!(model.reflectance[i] > 0)) continue;
      float d2 = 0;
      const std::uint32_t idx = I.nearest(model.points[i], d2);
      if (d2 > 1e-4f) continue;  // 1 cm
      sum[idx] += model.reflectance[i];
      ++count[idx];
    }
    I.icp_reflectance.assign(I.icp_points.size(), 0.f);
    for (std::size_t k = 0; k < sum.size(); ++k)
      if (count[k] > 0) I.icp_reflectance[k] = static_cast<float>(sum[k] / count[k]);
  }
  // The door ring's face: the model's points radially within 3 cm outside the opening.
  {
    std::vector<double> h;
    const Eigen::Vector3d n = model.front.normal.normalized();
    for (const auto& m : model.points) {
      const Eigen::Vector3d rel = m.cast<double>() - model.opening_centre;
      const double radial = (rel - rel.dot(n) * n).norm();
      if (radial >= model.opening_radius_m && radial <= model.opening_radius_m + 0.03) h.push_back(model.front.signed_distance(m.cast<double>()));
    }
    if (h.size() >= 50) {
      const auto k = static_cast<std::ptrdiff_t>(0.9 * static_cast<double>(h.size() - 1));
      std::nth_element(h.begin(), h.begin() + k, h.end());
      I.ring_face_height_m = std::max(0.0, h[static_cast<std::size_t>(k)]);
    }
  }
  // Template target: the model's class maps on its front plane.
  {
    Eigen::Vector3d u, v;
    model.front.basis(u, v);
    std::vector<Eigen::Vector3d> xyh;
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const auto& m : model.points) {
      const Eigen::Vector3d q = m.cast<double>();
      const double h = model.front.signed_distance(q);
      if (std::abs(h) > Impl::kMaxTemplateHeight) continue;
      xyh.emplace_back(q.dot(u), q.dot(v), h);
      x0 = std::min(x0, xyh.back().x()), x1 = std::max(x1, xyh.back().x());
      y0 = std::min(y0, xyh.back().y()), y1 = std::max(y1, xyh.back().y());
    }
    const double cell = params.template_cell_m;
    if (xyh.size() < 200 || (x1 - x0) / cell > 2000 || (y1 - y0) / cell > 2000)
      throw InputError("machine model '" + model.path + "': its front (" + std::to_string(xyh.size()) + " points within " +
                       std::to_string(Impl::kMaxTemplateHeight) + " m of the front plane) is not a machine front for the template match");
    I.template_x0 = x0, I.template_y0 = y0;
    const int cols = static_cast<int>((x1 - x0) / cell) + 1, rows = static_cast<int>((y1 - y0) / cell) + 1;
    const auto maps = Impl::class_maps(xyh, x0, y0, cols, rows, cell);
    const int T = static_cast<int>(std::ceil(2 * Impl::kTemplateRadius / cell)) + 1;
    I.template_size = T;
    const int pc = cols + 2 * T, pr = rows + 2 * T;  // padded
    I.template_valid = cv::Size(pc - T + 1, pr - T + 1);
    // Circular correlation of this size equals the linear one over the valid shifts.
    const cv::Size n(cv::getOptimalDFTSize(pc), cv::getOptimalDFTSize(pr));
    for (int c = 0; c < 3; ++c) {
      cv::Mat g(n, CV_32F, cv::Scalar(0));
      cv::Mat combined = 2.0 * maps[static_cast<std::size_t>(c)] - maps[3];
      combined.copyTo(g(cv::Rect(T, T, cols, rows)));
      cv::dft(g, I.template_spectra[static_cast<std::size_t>(c)]);
    }
  }
  // Feature target.
  const auto fp = voxel_downsample(model.points, params.feature_voxel_m);
  I.feature_cloud = to_pcl(fp, estimate_normals(fp, params.normal_radius_m, viewpoint));
  I.features = fpfh(I.feature_cloud, params.feature_radius_m);
  drop_nan_features(I.feature_cloud, I.features);
}

Registrar::~Registrar() = default;
const MachineModel& Registrar::model() const { return impl_->model; }
bool Registrar::has_reflectance() const { return !impl_->icp_reflectance.empty(); }
double Registrar::ring_face_height() const { return impl_->ring_face_height_m; }
const RegistrationParams& Registrar::params() const { return impl_->p; }

namespace {
// The scene's ICP points: voxel grid, then at most max_points evenly strided.
std::vector<Eigen::Vector3f> icp_points_of(const Cloud& cloud, double voxel, int max_points) {
  auto src = voxel_downsample(scene_points(cloud).points, voxel);
  if (static_cast<int>(src.size()) > max_points) {
    std::vector<Eigen::Vector3f> sub;
    const double stride = static_cast<double>(src.size()) / max_points;
    for (int k = 0; k < max_points; ++k) sub.push_back(src[static_cast<std::size_t>(k * stride)]);
    src.swap(sub);
  }
  return src;
}
}  // namespace

RegistrationResult Registrar::refine(const Cloud& cloud, const Eigen::Isometry3d& X_CM_initial, const std::string& mode) {
  auto& I = *impl_;
  // A cold start comes from a coarse hypothesis: half as many iterations again to converge.
  RegistrationParams p = I.p;
  if (mode == "cold") p.icp_iterations = p.icp_iterations * 3 / 2;
  RegistrationResult r;
  r.mode = mode;
  r.refined = true;
  const auto t0 = Clock::now();
  const auto src = icp_points_of(cloud, I.p.icp_voxel_m, I.p.icp_max_points);
  r.scene_points = static_cast<int>(src.size());
  const Eigen::Isometry3d X_MC = I.icp_with(p, src, X_CM_initial.inverse(), r.fitness, r.rmse_m, &r.closeness, &r.slide_constraint);
  r.X_CM = X_MC.inverse();
  r.see_through = I.see_through(cloud, r.X_CM);
  {
    // Scene points in front of the aligned front plane (toward the camera) that the model does
    // not explain: the cloth out of place. The open door and the door ring stand proud of the
    // front too, but lie on the model (inliers), so they count for the fit, not against it.
    std::size_t in_front = 0;
    const float in2 = static_cast<float>(I.p.inlier_distance_m * I.p.inlier_distance_m);
    for (const auto& q : src) {
      const Eigen::Vector3f qm = (X_MC * q.cast<double>()).cast<float>();
      if (I.model.front.signed_distance(qm.cast<double>()) <= I.p.in_front_distance_m) continue;
      float d2 = 0;
      I.nearest(qm, d2);
      in_front += d2 > in2;
    }
    r.in_front = src.empty() ? 0.0 : static_cast<double>(in_front) / static_cast<double>(src.size());
    r.front_fitness = r.in_front < 1.0 ? r.fitness / (1.0 - r.in_front) : 0.0;
  }
  r.icp_ms = ms_since(t0);
  I.accept(r);
  return r;
}

RegistrationResult Registrar::cold(const Cloud& cloud) {
  auto& I = *impl_;
  // Which way is up, when the camera's orientation in the world is known (a robot's FK, even
  // when its hand-eye or the machine's place is not trusted): a view of the floor, the panel and
  // the door ring's lower lip matches the model turned upside down (its top, the panel, the upper
  // lip) about as well as the right way up, and a view of the round opening alone fixes no roll.
  // Hypotheses and fits whose machine up is more than max_up_error_rad off the world's are dropped.
  I.frame_up_C.reset();
  if (cloud.X_WS && I.model.X_WM && I.p.max_up_error_rad > 0) I.frame_up_C = cloud.X_WS->linear().transpose() * Eigen::Vector3d::UnitZ();
  struct ResetUp {
    Impl& impl;
    ~ResetUp() { impl.frame_up_C.reset(); }
  } reset_up{I};
  RegistrationResult r;
  r.mode = "cold";
  auto t0 = Clock::now();
  std::vector<Eigen::Isometry3d> starts;  // X_MC
  std::vector<Eigen::Vector3f> coarse;
  std::vector<Plane> planes;
  if (I.p.global_method == "plane_opening" || I.p.global_method == "plane_template") {
    coarse = icp_points_of(cloud, 0.02, 500);
    r.features_ms = ms_since(t0);
    t0 = Clock::now();
    planes = I.front_planes(cloud, r.reason);
    if (I.p.global_method == "plane_opening") starts = I.plane_opening(cloud, coarse, planes, r.reason);
    else starts = I.plane_template(cloud, coarse, planes, r.reason);
    r.global_ms = ms_since(t0);
  } else {
    const auto sp = voxel_downsample(scene_points(cloud).points, I.p.feature_voxel_m);
    auto src = to_pcl(sp, estimate_normals(sp, I.p.normal_radius_m, Eigen::Vector3f::Zero()));
    auto src_f = fpfh(src, I.p.feature_radius_m);
    drop_nan_features(src, src_f);
    r.features_ms = ms_since(t0);
    if (src->size() < 30) {
      r.reason = "only " + std::to_string(src->size()) + " scene points carry features";
      return r;
    }
    t0 = Clock::now();
    auto& scp = I.scp;
    if (!I.scp_target_set) {
      scp.setInputTarget(I.feature_cloud);
      scp.setTargetFeatures(I.features);
      I.scp_target_set = true;
    }
    scp.setInputSource(src);
    scp.setSourceFeatures(src_f);
    scp.setMaximumIterations(I.p.global_iterations);
    scp.setNumberOfSamples(3);
    scp.setCorrespondenceRandomness(I.p.correspondence_randomness);
    scp.setSimilarityThreshold(static_cast<float>(I.p.similarity_threshold));
    scp.setMaxCorrespondenceDistance(I.p.global_inlier_distance_m);
    scp.setInlierFraction(static_cast<float>(I.p.global_inlier_fraction));
    std::srand(12345);  // SCP samples with rand(): the same frame gives the same result
    pcl::PointCloud<PN> aligned;
    scp.align(aligned);
    r.global_ms = ms_since(t0);
    if (scp.hasConverged()) starts.emplace_back(scp.getFinalTransformation().cast<double>());
    else
      r.reason = "the global step (FPFH + SampleConsensusPrerejective) found no alignment with " +
                 std::to_string(static_cast<int>(I.p.global_inlier_fraction * 100)) + "% inliers";
  }
  RegistrationResult best;
  std::vector<RegistrationResult> accepted;
  auto refine_all = [&](const std::vector<Eigen::Isometry3d>& from) {
    for (const auto& X_MC : from) {
      RegistrationResult fine = refine(cloud, X_MC.inverse(), "cold");
      if (I.frame_up_C) {
        const Eigen::Vector3d machine_up_C = fine.X_CM.linear() * I.model.X_WM->linear().transpose() * Eigen::Vector3d::UnitZ();
        const double off = std::acos(std::clamp(machine_up_C.dot(*I.frame_up_C), -1.0, 1.0));
        if (off > I.p.max_up_error_rad) {
          fine.reason = "the machine would stand " + std::to_string(static_cast<int>(std::lround(off * 180 / M_PI))) + " deg off upright";
          fine.ok = false;
          fine.upright = false;
        }
      }
      // Every start is refined and the closest fit wins: on the near-symmetric front a wrong
      // start (another circle, a wrong roll) can converge and pass the thresholds, but it explains
      // fewer points, less closely, than the right one. (Fitness, a 1 cm gate, can prefer a fit
      // slid 1 cm along the panel by half a percent.)
      if (fine.ok) accepted.push_back(fine);
      // Accepted first, then (among refused fits) upright ones: the best refused fit says where to look again.
      const auto rank = [](const RegistrationResult& x) { return 2 * static_cast<int>(x.ok) + static_cast<int>(x.upright); };
      if (best.mode.empty() || rank(fine) > rank(best) || (rank(fine) == rank(best) && fine.closeness > best.closeness)) best = fine;
    }
  };
  refine_all(starts);
  bool from_template = false;
  if ((best.mode.empty() || !best.ok) && I.p.global_method == "plane_opening" && I.p.template_fallback && !planes.empty()) {
    // No opening hypothesis accepted: the template match over the same planes.
    const auto t1 = Clock::now();
    std::string why;
    const auto more = I.plane_template(cloud, coarse, planes, why);
    r.global_ms += ms_since(t1);
    const std::string opening_reason = best.mode.empty() ? r.reason : best.reason;
    refine_all(more);
    from_template = best.ok;
    if (!best.ok) {
      best.reason = (best.mode.empty() ? why : best.reason) + " (the door opening: " + opening_reason + "; then the template match)";
      best.mode = "cold";
    }
  }
  if (best.mode.empty()) return r;
  // Polish: on a view of the lower lip and a straight panel the fit is nearly flat along the
  // panel, and the ICP's closing gate can leave it in a shallow minimum a centimetre off. Starts
  // slid 1 cm each way along the front are refined too, and the best fit kept, while it improves.
  // (The opening's circle fixes the shift in the plane; only the template's starts need it.)
  if (best.ok && (from_template || I.p.global_method == "plane_template")) {
    Eigen::Vector3d u, v;
    I.model.front.basis(u, v);
    for (int round = 0; round < 2; ++round) {
      const RegistrationResult before = best;
      for (const Eigen::Vector3d& d : {u, Eigen::Vector3d(-u), v, Eigen::Vector3d(-v)}) {
        Eigen::Isometry3d X = before.X_CM;
        X.translate(0.01 * d);
        RegistrationResult slid = refine(cloud, X, "cold");
        if (slid.ok && slid.closeness > best.closeness + 0.002) {
          slid.icp_ms += best.icp_ms;
          accepted.push_back(slid);
          best = slid;
        }
      }
      if (best.closeness <= before.closeness) break;
    }
  }
  // A view that shows only the round opening and flat panel around it fixes no roll, and one
  // that shows only the lower lip and a straight panel edge fixes no slide along that edge: two
  // solutions rotated or slid apart that explain the scene equally well are refused, not guessed.
  for (const auto& other : accepted) {
    const double angle = Eigen::AngleAxisd(other.X_CM.linear().transpose() * best.X_CM.linear()).angle();
    const double apart = (other.X_CM * I.model.opening_centre - best.X_CM * I.model.opening_centre).norm();
    if (best.ok && (angle > I.p.ambiguity_angle_rad || apart > I.p.ambiguity_distance_m) && best.fitness - other.fitness < I.p.ambiguity_fitness) {
      best.ok = false;
      best.reason = "ambiguous: two registrations " + std::to_string(static_cast<int>(angle * 180 / M_PI)) + " deg and " +
                    std::to_string(static_cast<int>(apart * 1000)) + " mm apart fit equally well (fitness " + std::to_string(best.fitness).substr(0, 5) +
                    " and " + std::to_string(other.fitness).substr(0, 5) + "); the view shows too little of the machine";
      break;
    }
  }
  best.features_ms = r.features_ms;
  best.global_ms = r.global_ms;
  return best;
}

RegistrationResult Registrar::refine_or_cold(const Cloud& cloud, const Eigen::Isometry3d& X_CM_initial, const std::string& mode) {
  RegistrationResult r = refine(cloud, X_CM_initial, mode);
  if (r.ok) return r;
  RegistrationResult c = cold(cloud);
  c.fell_back = true;
  c.icp_ms += r.icp_ms;
  c.reason = (c.ok ? "" : c.reason + "; ") + "the " + mode + " start was not accepted (" + r.reason + "), the global step ran";
  return c;
}

Difference Registrar::difference(const Cloud& cloud, const Eigen::Isometry3d& X_CM, const DifferenceParams& p) const {
  const auto& I = *impl_;
  const MachineModel& model = I.model;
  const Eigen::Isometry3d X_MC = X_CM.inverse();
  const Eigen::Matrix3f R_MC = X_MC.linear().cast<float>();
  const Eigen::Vector3f t_MC = X_MC.translation().cast<float>();
  const float max2 = static_cast<float>(p.max_distance_m * p.max_distance_m);
  // Step 2: signed distance in front of the nearest model surface (model frame), NaN when unmodelled.
  auto in_front = [&](const Eigen::Vector3f& pc) {
    const Eigen::Vector3f q = R_MC * pc + t_MC;
    float d2 = 0;
    const std::uint32_t idx = I.nearest(q, d2);
    if (d2 > max2) return std::numeric_limits<float>::quiet_NaN();
    const float along = (q - I.icp_points[idx]).dot(I.icp_normals[idx]);
    // In front of that surface, not beside it: a floor seen beyond the model's edge has its
    // nearest model point on another face (a side of the machine), off to one side.
    if (along < 0.7f * std::sqrt(d2)) return 0.f;
    return along;
  };
  Difference d;
  const std::size_t n = cloud.size();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  d.difference.assign(n, nan);
  d.misplaced.assign(n, 0);
  // Front plane in the camera frame.
  const Eigen::Vector3d nC = X_CM.linear() * model.front.normal;
  const Eigen::Vector3d pC = X_CM * (-model.front.offset * model.front.normal);
  d.front_C.normal = nC;
  d.front_C.offset = -nC.dot(pC);
  Eigen::Vector3d u, v;
  d.front_C.basis(u, v);
  // In the door ring's bore: inside the opening's radius and lower than the ring's face.
  const Eigen::Vector3d opening_C = X_CM * model.opening_centre;
  auto in_bore = [&](const Eigen::Vector3d& q, double h) {
    if (!p.bore_inside || !(h < I.ring_face_height_m)) return false;
    const Eigen::Vector3d rel = q - opening_C;
    return (rel - rel.dot(nC) * nC).norm() < model.opening_radius_m;
  };
  // The model's height map on the plane: the frontmost model point per cell.
  std::vector<Eigen::Vector3d> mc;
  mc.reserve(model.points.size());
  double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
  for (const auto& m : model.points) {
    const Eigen::Vector3d q = X_CM * m.cast<double>();
    mc.push_back(q);
    umin = std::min(umin, q.dot(u)), umax = std::max(umax, q.dot(u));
    vmin = std::min(vmin, q.dot(v)), vmax = std::max(vmax, q.dot(v));
  }
  const double res = p.resolution_m;
  const int cols = static_cast<int>((umax - umin) / res) + 1, rows = static_cast<int>((vmax - vmin) / res) + 1;
  if (cols <= 0 || rows <= 0 || static_cast<long long>(cols) * rows > 50'000'000LL)
    throw InputError("machine model '" + model.path + "' spans " + std::to_string((umax - umin)) + " x " + std::to_string(vmax - vmin) +
                     " m on its front plane: not a machine front");
  cv::Mat height(rows, cols, CV_32F, cv::Scalar(-1e9f));
  for (const auto& q : mc) {
    const int c = static_cast<int>((q.dot(u) - umin) / res), r = static_cast<int>((q.dot(v) - vmin) / res);
    float& h = height.at<float>(r, c);
    h = std::max(h, static_cast<float>(d.front_C.signed_distance(q)));
  }
  if (p.tolerance_cells > 0) {
    const int k = 2 * p.tolerance_cells + 1;
    cv::dilate(height, height, cv::getStructuringElement(cv::MORPH_RECT, {k, k}));
  }
  // Scene points against it.
  cv::Mat mask(static_cast<int>(std::max<std::uint32_t>(1, cloud.height)), static_cast<int>(cloud.width), CV_8U, cv::Scalar(0));
  for (std::size_t i = 0; i < n; ++i) {
    if (!cloud.valid(i)) continue;
    const Eigen::Vector3d q = cloud.points[i].cast<double>();
    const int c = static_cast<int>(std::floor((q.dot(u) - umin) / res)), r = static_cast<int>(std::floor((q.dot(v) - vmin) / res));
    const bool covered = c >= 0 && r >= 0 && c < cols && r < rows;
    const float hm = covered ? height.at<float>(r, c) : -1e9f;
    const double hs = d.front_C.signed_distance(q);
    if (hm > -1e8f) d.difference[i] = static_cast<float>(hs - hm);
    if (hs <= -p.inside_margin_m || (hm > -1e8f && hs - hm <= p.threshold_m)) continue;
    const float local = in_front(cloud.points[i]);  // step 2 (also for cells the projection does not cover)
    if (!(local > p.threshold_m)) continue;
    if (hm <= -1e8f) d.difference[i] = local;
    if (in_bore(q, hs)) {
      ++d.in_bore;
      continue;
    }
    mask.at<uchar>(static_cast<int>(i / cloud.width), static_cast<int>(i % cloud.width)) = 1;
  }
  // Small blobs are noise and flying pixels, not cloth.
  cv::Mat labels, stats, centroids;
  const int nl = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  for (std::size_t i = 0; i < n; ++i) {
    const int l = labels.at<int>(static_cast<int>(i / cloud.width), static_cast<int>(i % cloud.width));
    if (l > 0 && l < nl && stats.at<int>(l, cv::CC_STAT_AREA) >= p.min_component_points) {
      d.misplaced[i] = 1;
      ++d.misplaced_count;
    }
  }
  if (p.view_threshold_m > 0 || (p.reflectance_contrast > 0 && !I.icp_reflectance.empty())) view_check(cloud, X_CM, p, d);
  return d;
}

// The view check: the aligned model seen from the camera, pixel by pixel, against the scene. The
// paper's difference map measures heights along the front's normal, so cloth that hangs down the
// outer side of the door ring, or lies flat on the panel, sits within the height of the ring's
// column or the threshold and is not seen. Here each model point is put in the scene pixel whose
// ray it lies on (the scene's own rays: the lens's distortion is in them), the nearest along the
// ray kept: the surface the camera would see there without cloth. On the front outside the door
// opening, a scene point nearer the camera than that surface by view_threshold is misplaced; one
// on it, whose intensity is off the model's reflectance there (times |cos| of the incidence over
// range^2, one gain per view: the median) by more than reflectance_contrast, darker or brighter,
// too. Pixels on a range step of the model's view (the ring's silhouette, where a millimetre of
// registration error is centimetres along the ray) and grazing views are left out.
// Blobs of at least view_min_points (with the height test's pixels they touch) count.
void Registrar::view_check(const Cloud& cloud, const Eigen::Isometry3d& X_CM, const DifferenceParams& p, Difference& d) const {
  const auto& I = *impl_;
  const MachineModel& model = I.model;
  const std::size_t n = cloud.size();
  const int W = static_cast<int>(cloud.width), H = static_cast<int>(std::max<std::uint32_t>(1, cloud.height));
  // The scene's rays as points (x/z, y/z, 0) in a tree; a pixel's angular size.
  const CloudRays cr = cloud_rays(cloud);
  if (cr.gap <= 0) return;
  const auto& rays = cr.rays;
  const auto& ray_pixel = cr.pixel;
  const float gap = cr.gap;
  PointsAdaptor ad{&rays};
  Tree tree(3, ad, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  // The model's view: per pixel the nearest model point along its ray (index into the ICP
  // points). Each point covers the pixels within its own spacing around its ray, so that the
  // view has no holes between the points.
  const float spacing = static_cast<float>(std::max(0.003, I.p.icp_voxel_m * 0.5));
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> model_range(n, inf);
  std::vector<std::int32_t> model_point(n, -1);
  std::vector<std::pair<std::uint32_t, float>> hits;
  nanoflann::SearchParams sp;
  sp.sorted = false;
  for (std::size_t k = 0; k < I.icp_points.size(); ++k) {
    const Eigen::Vector3f q = (X_CM * I.icp_points[k].cast<double>()).cast<float>();
    if (q.z() <= 0.05f) continue;
    const Eigen::Vector3f r(q.x() / q.z(), q.y() / q.z(), 0.f);
    const float range = q.norm(), radius = std::max(0.75f * gap, 0.75f * spacing / q.z());
    hits.clear();
    tree.radiusSearch(r.data(), radius * radius, hits, sp);
    for (const auto& [idx, d2] : hits) {
      const std::size_t px = ray_pixel[idx];
      if (range < model_range[px]) model_range[px] = range, model_point[px] = static_cast<std::int32_t>(k);
    }
  }
  auto at = [&](int r, int c) { return static_cast<std::size_t>(r) * cloud.width + static_cast<std::size_t>(c); };
  // A range step to a neighbour in the model's view (the ring's silhouette), or the model unseen
  // there. Steps in the scene are the cloth's own edges and folds: not left out.
  auto silhouette = [&](std::size_t i) {
    const int r = static_cast<int>(i / cloud.width), c = static_cast<int>(i % cloud.width);
    const float zm = model_range[i];
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        const int rr = r + dr, cc = c + dc;
        if (rr < 0 || cc < 0 || rr >= H || cc >= W) return true;
        const std::size_t j = at(rr, cc);
        if (!(model_range[j] < inf) || std::abs(model_range[j] - zm) > 0.01f) return true;
      }
    return false;
  };
  const Eigen::Vector3d o = X_CM * model.opening_centre, nC = d.front_C.normal;
  const bool use_intensity = p.reflectance_contrast > 0 && !I.icp_reflectance.empty() && cloud.intensity.size() == n;
  std::vector<std::size_t> on_surface, nearer;
  std::vector<double> ratio;
  auto& cls = d.view_class;
  cls.assign(n, static_cast<std::uint8_t>(ViewClass::not_compared));
  for (std::size_t i = 0; i < n; ++i) {
    if (d.misplaced[i]) cls[i] = static_cast<std::uint8_t>(ViewClass::flagged_height);
    if (!cloud.valid(i) || d.misplaced[i] || model_point[i] < 0) continue;
    const Eigen::Vector3d q = cloud.points[i].cast<double>();
    if (d.front_C.signed_distance(q) <= -p.inside_margin_m) continue;  // inside the drum
    const Eigen::Vector3d rel = q - o;
    if ((rel - rel.dot(nC) * nC).norm() < model.opening_radius_m) continue;  // in the opening: cloth there is not out
    const auto k = static_cast<std::size_t>(model_point[i]);
    const Eigen::Vector3d normal = X_CM.linear() * I.icp_normals[k].cast<double>();
    const double cosine = std::abs(normal.dot(q.normalized()));
    if (silhouette(i)) {
      cls[i] = static_cast<std::uint8_t>(ViewClass::silhouette);
      continue;
    }
    if (cosine < std::cos(70.0 * M_PI / 180.0)) continue;
    ++d.view_compared;
    cls[i] = static_cast<std::uint8_t>(ViewClass::agrees);
    const double ahead = model_range[i] - q.norm();
    if (p.view_threshold_m > 0 && ahead > p.view_threshold_m) {
      nearer.push_back(i);
      cls[i] = static_cast<std::uint8_t>(ViewClass::nearer);
    } else if (use_intensity && std::abs(ahead) < p.threshold_m && I.icp_reflectance[k] > 0 && cloud.intensity[i] > 0 &&
               normal.dot(nC) > std::cos(20.0 * M_PI / 180.0)) {  // faces parallel to the front only: on edges and walls the
                                                                      // model's smoothed normal predicts the shading badly
      on_surface.push_back(i);
      ratio.push_back(cloud.intensity[i] * q.squaredNorm() / (I.icp_reflectance[k] * cosine));
    }
  }
  cv::Mat mask(H, W, CV_8U, cv::Scalar(0));
  for (const std::size_t i : nearer) mask.at<uchar>(static_cast<int>(i / cloud.width), static_cast<int>(i % cloud.width)) = 1;
  if (on_surface.size() >= 100) {
    std::vector<double> sorted = ratio;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double gain = sorted[sorted.size() / 2];
    const double low = 1.0 - p.reflectance_contrast, high = 1.0 / low;
    if (gain > 0)
      for (std::size_t k = 0; k < on_surface.size(); ++k) {
        const double r = ratio[k] / gain;
        if (r < low || r > high) {
          mask.at<uchar>(static_cast<int>(on_surface[k] / cloud.width), static_cast<int>(on_surface[k] % cloud.width)) = 1;
          cls[on_surface[k]] = static_cast<std::uint8_t>(ViewClass::reflectance);
        }
      }
  }
  // Blobs: the flagged pixels and the ones the height test flagged, joined across the gaps the
  // left-out pixels leave (a 5 x 5 closing), each counting its flagged pixels only. The height
  // test's pixels count too: a drape lying on the front, curled off it at its tip, is one blob
  // (seed 350 of the 0.36 m cell: 45 pixels by height at the tip, 51 by the view above it).
  cv::Mat both = mask.clone();
  for (std::size_t i = 0; i < n; ++i)
    if (d.misplaced[i]) both.at<uchar>(static_cast<int>(i / cloud.width), static_cast<int>(i % cloud.width)) = 1;
  cv::Mat joined;
  cv::morphologyEx(both, joined, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
  cv::Mat labels;
  const int nl = cv::connectedComponents(joined, labels, 8, CV_32S);
  std::vector<int> flagged(static_cast<std::size_t>(nl), 0);
  for (std::size_t i = 0; i < n; ++i)
    if (both.at<uchar>(static_cast<int>(i / cloud.width), static_cast<int>(i % cloud.width)))
      ++flagged[static_cast<std::size_t>(labels.at<int>(static_cast<int>(i / cloud.width), static_cast<int>(i % cloud.width)))];
  for (std::size_t i = 0; i < n; ++i) {
    if (!mask.at<uchar>(static_cast<int>(i / cloud.width), static_cast<int>(i % cloud.width))) continue;
    const int l = labels.at<int>(static_cast<int>(i / cloud.width), static_cast<int>(i % cloud.width));
    if (l > 0 && flagged[static_cast<std::size_t>(l)] >= p.view_min_points) {
      d.misplaced[i] = 1;
      ++d.misplaced_count;
      ++d.view_misplaced;
      cls[i] = static_cast<std::uint8_t>(ViewClass::misplaced_view);
    }
  }
}

std::pair<double, double> pose_error(const MachineModel& model, const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const double dt = (a * model.opening_centre - b * model.opening_centre).norm();
  const double dr = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
  return {dt, dr};
}

std::optional<OpeningLook> look_toward_opening(const MachineModel& model, const RegistrationResult& r, double max_turn_rad) {
  if (r.ok || !r.refined || !r.upright || max_turn_rad <= 0) return std::nullopt;
  if (r.front_fitness < 0.6) return std::nullopt;  // a fit that explains little of the view says nothing of where the machine is
  const Eigen::Vector3d o = r.X_CM * model.opening_centre;
  if (o.z() < 0.15 || o.norm() > 3.0) return std::nullopt;
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ(), d = o.normalized();
  const double angle = std::acos(std::clamp(z.dot(d), -1.0, 1.0));
  // Already looking at it: the same view again would be refused again.
  if (angle < 5.0 * M_PI / 180.0) return std::nullopt;
  OpeningLook look;
  look.turn_rad = std::min(angle, max_turn_rad);
  look.X_SN = Eigen::Isometry3d::Identity();
  look.X_SN.linear() = Eigen::AngleAxisd(look.turn_rad, z.cross(d).normalized()).toRotationMatrix();
  return look;
}

}  // namespace crease::machine
