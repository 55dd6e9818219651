// Scripted grasps with known expected outcomes, from a bin scene's ground truth (scripted.hpp).
#include <crease/error.hpp>
#include <crease/sim/scripted.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <map>

namespace crease::sim {

std::vector<ScriptedClass> scripted_classes() {
  return {ScriptedClass::ridge_across, ScriptedClass::ridge_along, ScriptedClass::flat,
          ScriptedClass::edge,         ScriptedClass::few_nodes,   ScriptedClass::empty};
}

const char* scripted_class_name(ScriptedClass k) {
  switch (k) {
    case ScriptedClass::ridge_across: return "ridge_across";
    case ScriptedClass::ridge_along: return "ridge_along";
    case ScriptedClass::flat: return "flat_single_layer";
    case ScriptedClass::edge: return "single_layer_edge";
    case ScriptedClass::few_nodes: return "one_or_two_nodes";
    case ScriptedClass::empty: return "empty";
  }
  return "?";
}

namespace {

constexpr double kCell = 0.01;      // height-map cell (m)
constexpr double kWallMargin = 0.06;  // fingers open 70 mm + 10 mm thick: keep clear of the walls

// The cloth's top surface over the bin floor, in the bin frame: per 1 cm cell, the highest node
// above the floor (empty cells: no cloth, height 0).
struct TopMap {
  const Truth& t;
  Eigen::Isometry3d X_BW;
  int nx, ny;
  std::vector<double> h;
  std::vector<int> count;

  explicit TopMap(const Truth& truth) : t(truth) {
    if (!t.bin) throw Error("scripted grasps need a bin scene");
    X_BW = t.bin->X_WB.inverse();
    nx = static_cast<int>(std::ceil(t.bin->inner_length_m / kCell));
    ny = static_cast<int>(std::ceil(t.bin->inner_width_m / kCell));
    h.assign(static_cast<std::size_t>(nx * ny), 0.0);
    count.assign(h.size(), 0);
    for (const auto& cloth : t.cloth_nodes)
      for (const auto& x : cloth) {
        const int i = cell_of(x);
        if (i < 0) continue;
        h[static_cast<std::size_t>(i)] = std::max(h[static_cast<std::size_t>(i)], height(x));
        ++count[static_cast<std::size_t>(i)];
      }
  }
  double height(const Eigen::Vector3d& x) const { return t.reference_plane.signed_distance(x); }
  Eigen::Vector2d uv(const Eigen::Vector3d& x) const { return (X_BW * x).head<2>(); }
  int cell_of(const Eigen::Vector3d& x) const { return cell_at(uv(x)); }
  int cell_at(const Eigen::Vector2d& p) const {
    const int i = static_cast<int>(std::floor((p.x() + t.bin->inner_length_m / 2) / kCell));
    const int j = static_cast<int>(std::floor((p.y() + t.bin->inner_width_m / 2) / kCell));
    return i < 0 || j < 0 || i >= nx || j >= ny ? -1 : j * nx + i;
  }
  Eigen::Vector2d centre(int cell) const {
    return {(cell % nx + 0.5) * kCell - t.bin->inner_length_m / 2, (cell / nx + 0.5) * kCell - t.bin->inner_width_m / 2};
  }
  bool clear_of_walls(const Eigen::Vector3d& x) const {
    const Eigen::Vector2d p = uv(x);
    return std::abs(p.x()) < t.bin->inner_length_m / 2 - kWallMargin && std::abs(p.y()) < t.bin->inner_width_m / 2 - kWallMargin;
  }
  // Cells within [r0, r1] of p.
  template <class F>
  void around(const Eigen::Vector2d& p, double r0, double r1, F&& f) const {
    const int reach = static_cast<int>(std::ceil(r1 / kCell));
    const int c = cell_at(p);
    if (c < 0) return;
    for (int dj = -reach; dj <= reach; ++dj)
      for (int di = -reach; di <= reach; ++di) {
        const int i = c % nx + di, j = c / nx + dj;
        if (i < 0 || j < 0 || i >= nx || j >= ny) continue;
        const double r = (centre(j * nx + i) - p).norm();
        if (r >= r0 && r <= r1) f(j * nx + i);
      }
  }
  bool on_top(const Eigen::Vector3d& x) const {
    const int c = cell_of(x);
    return c >= 0 && height(x) > h[static_cast<std::size_t>(c)] - 0.004;
  }
  // A single flat layer on the floor around p: every cell within r holds cloth no higher than 1 cm.
  bool flat_single_layer(const Eigen::Vector2d& p, double r) const {
    bool ok = true;
    int with_cloth = 0, cells = 0;
    around(p, 0, r, [&](int c) {
      ++cells;
      if (h[static_cast<std::size_t>(c)] > 0.010) ok = false;
      if (count[static_cast<std::size_t>(c)] > 0) ++with_cloth;
    });
    return ok && with_cloth * 10 >= cells * 6;
  }
};

GraspPose down(const Eigen::Vector3d& p, const Eigen::Vector3d& sliding) {
  return GraspPose::from_axes(p, -Eigen::Vector3d::UnitZ(), sliding);
}

struct Ridge {
  Eigen::Vector3d crest;
  Eigen::Vector3d direction;  // along the crest, horizontal
  double prominence;
};

// Ridges: top-surface nodes standing out of their surroundings (the mean height 3-5 cm away),
// whose high band is elongated (a crest, not a bump), lower on both sides across it (not a
// step). Strongest first, 6 cm apart.
std::vector<Ridge> ridges(const TopMap& m) {
  std::vector<Ridge> found;
  const Eigen::Matrix3d R_WB = m.t.bin->X_WB.linear();
  for (const auto& cloth : m.t.cloth_nodes)
    for (const auto& x : cloth) {
      const double hx = m.height(x);
      if (hx < 0.02 || !m.on_top(x) || !m.clear_of_walls(x)) continue;
      const Eigen::Vector2d p = m.uv(x);
      double ring = 0;
      int n = 0;
      m.around(p, 0.03, 0.05, [&](int c) { ring += m.h[static_cast<std::size_t>(c)]; ++n; });
      if (n == 0) continue;
      const double prominence = hx - ring / n;
      if (prominence < 0.015) continue;
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      std::vector<Eigen::Vector2d> band;
      m.around(p, 0, 0.03, [&](int c) {
        if (m.h[static_cast<std::size_t>(c)] > hx - 0.01) band.push_back(m.centre(c));
      });
      if (band.size() < 3) continue;
      for (const auto& b : band) mean += b;
      mean /= static_cast<double>(band.size());
      Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
      for (const auto& b : band) cov += (b - mean) * (b - mean).transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
      if (es.eigenvalues()(1) < 2.0 * std::max(es.eigenvalues()(0), 1e-6)) continue;  // a bump, not a crest
      const Eigen::Vector2d along = es.eigenvectors().col(1), across(-along.y(), along.x());
      auto lower = [&](const Eigen::Vector2d& q) {
        const int c = m.cell_at(q);
        return c < 0 || m.h[static_cast<std::size_t>(c)] < hx - 0.01;
      };
      if (!lower(p + 0.025 * across) || !lower(p - 0.025 * across)) continue;
      found.push_back({x, R_WB * Eigen::Vector3d(along.x(), along.y(), 0), prominence});
    }
  std::sort(found.begin(), found.end(), [](const Ridge& a, const Ridge& b) { return a.prominence > b.prominence; });
  std::vector<Ridge> distinct;
  for (const auto& r : found)
    if (std::none_of(distinct.begin(), distinct.end(), [&](const Ridge& d) { return (d.crest - r.crest).head<2>().norm() < 0.06; }))
      distinct.push_back(r);
  return distinct;
}

// Deterministic picks spread over a list: the k-th candidate at least `spacing` from earlier picks.
template <class T, class Pos>
std::optional<T> spread_pick(const std::vector<T>& all, int which, double spacing, Pos pos) {
  std::vector<const T*> picked;
  for (const auto& c : all) {
    if (std::any_of(picked.begin(), picked.end(), [&](const T* p) { return (pos(*p) - pos(c)).norm() < spacing; })) continue;
    picked.push_back(&c);
    if (static_cast<int>(picked.size()) > which) return c;
  }
  return std::nullopt;
}

}  // namespace

std::optional<ScriptedGrasp> scripted_grasp(const Truth& t, ScriptedClass kind, int which) {
  const TopMap m(t);
  const Eigen::Matrix3d R_WB = t.bin->X_WB.linear();
  char where[200];
  switch (kind) {
    case ScriptedClass::ridge_across:
    case ScriptedClass::ridge_along:
    case ScriptedClass::few_nodes: {
      const auto all = ridges(m);
      const int index = kind == ScriptedClass::few_nodes ? which / 2 : which;
      if (index >= static_cast<int>(all.size())) return std::nullopt;
      const Ridge& r = all[static_cast<std::size_t>(index)];
      const Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(r.direction);
      ScriptedGrasp g{kind, down(r.crest, kind == ScriptedClass::ridge_along ? across : r.direction), 0, ""};
      if (kind == ScriptedClass::few_nodes) g.max_pinched_nodes = 1 + which % 2;
      std::snprintf(where, sizeof where, "ridge %d: crest %.3f m above the floor, %.3f m prominent", index, m.height(r.crest), r.prominence);
      g.where = where;
      return g;
    }
    case ScriptedClass::flat:
    case ScriptedClass::edge: {
      struct Spot { Eigen::Vector3d x, outward; };
      std::vector<Spot> spots;
      for (std::size_t ci = 0; ci < t.cloth_nodes.size(); ++ci) {
        const auto k = cloth_kind(t.cloth_names[ci]);
        const int rx = static_cast<int>(std::lround(k.length_m / 0.01)) + 1;
        const int ry = static_cast<int>(std::lround(k.width_m / 0.01)) + 1;
        const auto& nodes = t.cloth_nodes[ci];
        for (std::size_t n = 0; n < nodes.size(); ++n) {
          const Eigen::Vector3d& x = nodes[n];
          if (m.height(x) > 0.008 || !m.clear_of_walls(x)) continue;
          const int ix = static_cast<int>(n) % rx, iy = static_cast<int>(n) / rx;
          const bool boundary = ix == 0 || iy == 0 || ix == rx - 1 || iy == ry - 1;
          if (boundary != (kind == ScriptedClass::edge)) continue;
          const Eigen::Vector2d p = m.uv(x);
          if (kind == ScriptedClass::flat) {
            if (m.flat_single_layer(p, 0.025)) spots.push_back({x, Eigen::Vector3d::Zero()});
            continue;
          }
          // Edge: flat cloth on the inside, bare floor 2-4 cm outside.
          Eigen::Vector2d mean = Eigen::Vector2d::Zero();
          int cnt = 0;
          for (const auto& q : nodes)
            if ((m.uv(q) - p).norm() < 0.03) { mean += m.uv(q); ++cnt; }
          const Eigen::Vector2d out = (p - mean / cnt).normalized();
          if (!out.allFinite()) continue;
          bool inside_flat = true, outside_bare = true;
          m.around(p - 0.02 * out, 0, 0.015, [&](int c) { if (m.h[static_cast<std::size_t>(c)] > 0.010) inside_flat = false; });
          for (double r = 0.02; r <= 0.04; r += 0.01) {
            const int c = m.cell_at(p + r * out);
            if (c >= 0 && m.count[static_cast<std::size_t>(c)] > 0) outside_bare = false;
          }
          if (inside_flat && outside_bare) spots.push_back({x, R_WB * Eigen::Vector3d(out.x(), out.y(), 0)});
        }
      }
      const auto s = spread_pick(spots, which, 0.05, [](const Spot& q) { return Eigen::Vector3d(q.x); });
      if (!s) return std::nullopt;
      ScriptedGrasp g{kind, {}, 0, ""};
      if (kind == ScriptedClass::flat) {
        const double angle = 0.7 * which;  // orientation varied per pick
        g.pose_W = down(s->x, R_WB * Eigen::Vector3d(std::cos(angle), std::sin(angle), 0));
      } else {
        g.pose_W = down(s->x, Eigen::Vector3d::UnitZ().cross(s->outward));  // closing across the edge
      }
      std::snprintf(where, sizeof where, "%s at %.3f m above the floor", kind == ScriptedClass::flat ? "flat single layer" : "single-layer edge",
                    m.height(s->x));
      g.where = where;
      return g;
    }
    case ScriptedClass::empty: {
      struct Free { Eigen::Vector3d x; double clear; };
      std::vector<Free> free;
      for (double u = -t.bin->inner_length_m / 2 + kWallMargin; u <= t.bin->inner_length_m / 2 - kWallMargin; u += 0.01)
        for (double v = -t.bin->inner_width_m / 2 + kWallMargin; v <= t.bin->inner_width_m / 2 - kWallMargin; v += 0.01) {
          const Eigen::Vector3d p = t.bin->X_WB * Eigen::Vector3d(u, v, 0) + Eigen::Vector3d(0, 0, t.bin->floor_top_z + 0.005);
          double clear = 1e9;
          for (const auto& cloth : t.cloth_nodes)
            for (const auto& q : cloth) clear = std::min(clear, (q - p).head<2>().norm());
          if (clear > 0.04) free.push_back({p, clear});
        }
      std::sort(free.begin(), free.end(), [](const Free& a, const Free& b) { return a.clear > b.clear; });
      const auto f = spread_pick(free, which, 0.08, [](const Free& q) { return Eigen::Vector3d(q.x); });
      if (!f) return std::nullopt;
      std::snprintf(where, sizeof where, "bare floor, %.3f m from the nearest cloth", f->clear);
      return ScriptedGrasp{kind, down(f->x, R_WB.col(0)), 0, where};
    }
  }
  return std::nullopt;
}

}  // namespace crease::sim
