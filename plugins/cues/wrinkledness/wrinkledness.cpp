// Cue `wrinkledness` (Ramisa et al.; the entropy-map method): Shannon entropy of the 2D
// histogram of normal orientations (inclination x azimuth, relative to the reference plane)
// over a neighbourhood of about `neighbours` points.
//
// The method's neighbourhood is the 500 nearest points of a 5 mm voxel grid. On an organised
// cloud that is a square image window of the same metric area (sqrt(500) x 5 mm ~ 11 cm at
// the scene's median depth), which lets the histogram slide along each row: each step removes
// one window column and adds one, and the entropy is kept up to date in O(1) per change
// (H = -(1/M) (sum c log2 c - N log2 M) with max-bin normalisation M, or log2 N - S/N with
// sum normalisation), instead of one kd-tree query and one histogram per point. No library
// offers this sliding-window entropy, hence the hand-written loop.
#include <crease/perception/debug_image.hpp>
#include <crease/perception/organized.hpp>
#include <crease/perception/surface.hpp>
#include <crease/param_struct.hpp>
#include <crease/plugin.hpp>

using namespace crease;

namespace {

class SlidingHistogram {
 public:
  SlidingHistogram(int bins, int max_count, bool track_max)
      : count_(bins, 0), count_of_count_(max_count + 2, 0), clog_(max_count + 2), track_max_(track_max) {
    for (int c = 0; c <= max_count + 1; ++c) clog_[c] = c > 0 ? c * std::log2(static_cast<double>(c)) : 0.0;
    count_of_count_[0] = bins;
  }
  // track_max: keep the largest bin (max normalisation); the sum normalisation needs only S and N.
  void add(int b) {
    int c = count_[b]++;
    s_ += clog_[c + 1] - clog_[c];
    if (track_max_) {
      --count_of_count_[c];
      ++count_of_count_[c + 1];
      if (c + 1 > max_) max_ = c + 1;
    }
    ++n_;
  }
  void remove(int b) {
    int c = count_[b]--;
    s_ += clog_[c - 1] - clog_[c];
    if (track_max_) {
      --count_of_count_[c];
      ++count_of_count_[c - 1];
      while (max_ > 0 && count_of_count_[max_] == 0) --max_;
    }
    --n_;
  }
  int size() const { return n_; }
  double entropy(bool max_normalised) const {
    if (n_ == 0) return 0.0;
    if (max_normalised) return -(s_ - n_ * std::log2(static_cast<double>(max_))) / max_;
    return std::log2(static_cast<double>(n_)) - s_ / n_;
  }
  void clear() {
    std::fill(count_.begin(), count_.end(), 0);
    std::fill(count_of_count_.begin(), count_of_count_.end(), 0);
    count_of_count_[0] = static_cast<int>(count_.size());
    s_ = 0;
    max_ = 0;
    n_ = 0;
  }

 private:
  std::vector<int> count_, count_of_count_;
  std::vector<double> clog_;
  double s_ = 0;
  int max_ = 0, n_ = 0;
  bool track_max_ = true;
};

}  // namespace

namespace {
// The plugin's parameters, declared once (crease/param_struct.hpp).
struct Params {
  long long inclination_bins = 64;
  long long azimuth_bins = 64;
  long long neighbours = 500;
  double voxel_size = 0.005;
  long long sample_stride = 0;
  std::string normalisation = "sum";

  template <class A>
  void describe(A& a) {
    a.integer("inclination_bins", inclination_bins, 2, 256, "histogram bins over inclination [0, pi/2] (method: 64)");
    a.integer("azimuth_bins", azimuth_bins, 2, 256, "histogram bins over azimuth [-pi, pi) (method: 64)");
    a.integer("neighbours", neighbours, 9, 20000, "neighbourhood size in points of a voxel_size grid (method: 500)");
    a.real("voxel_size", voxel_size, "m", 0.001, 0.05, "grid spacing the neighbourhood size refers to (method: 5 mm)");
    a.integer("sample_stride", sample_stride, 0, 64,
              "window sampled every N pixels of both axes; 0 = as densely as the PicoFlexx samples the view (1 at 224x171, 3 at "
              "640x480)");
    a.text("normalisation", normalisation, {"sum", "max"},
           "histogram normalisation: by its sum (Shannon entropy, as the method states) or by its largest bin (as the authors' "
           "2019 code does)");
  }
};
}  // namespace

class Wrinkledness final : public Stage {
 public:
  static PluginInfo info() {
    return {"wrinkledness",
            PluginKind::cue,
            "Entropy of the local histogram of normal orientations (inclination x azimuth) over a sliding window",
            {port<Cloud>("cloud", "organised cloud"), port<NormalField>("normals", "normals facing the camera"),
             port<Plane>("plane", "reference plane: orientations are measured from its normal"),
             port<PointMask>("inside", "neighbourhoods and output only here (optional)", true)},
            {port<ScalarField>("wrinkledness", "entropy (bits) per point; NaN outside the mask")},
            crease::param_specs<Params>()};
  }
  void configure(const ParamValues& p) override {
    const Params params = crease::read_params<Params>(p);
    p_ = crease::read_params<Params>(p);
    stride_ = static_cast<int>(params.sample_stride);
  }
  void process(StageContext& ctx) override {
    const Cloud& c = ctx.input<Cloud>("cloud");
    const auto& nf = ctx.input<NormalField>("normals").normals;
    const Plane& pl = ctx.input<Plane>("plane");
    const PointMask* mask = ctx.optional_input<PointMask>("inside");
    const int W = static_cast<int>(c.width), H = static_cast<int>(c.height);
    const int bi = static_cast<int>(p_.inclination_bins), ba = static_cast<int>(p_.azimuth_bins);
    const double side_m = std::sqrt(static_cast<double>(p_.neighbours)) * p_.voxel_size;
    const double median = organized::median_depth(c, mask ? mask->values : std::vector<std::uint8_t>{});
    const double focal = organized::focal_px(c);
    const int r = organized::pixel_radius(0.5 * side_m, median, focal);
    const bool by_max = p_.normalisation == "max";

    // The window is sampled on a pixel lattice as dense as the PicoFlexx's view (every pixel at
    // 224x171, every 3rd at 640x480), so that it holds about as many samples at any resolution.
    const int s = stride_ > 0 ? stride_ : organized::resolution_lattice(focal);
    // Bin index of every usable lattice pixel (-1 = not counted); `out` marks where an entropy is due.
    Eigen::Vector3d u, v;
    pl.basis(u, v);
    const Eigen::Vector3f up = pl.normal.cast<float>(), uf = u.cast<float>(), vf = v.cast<float>();
    std::vector<std::uint8_t> out(c.size(), 0);
    for (std::size_t i = 0; i < c.size(); ++i) out[i] = std::isfinite(nf[i].x()) && (!mask || mask->values[i]);
    const int LW = (W + s - 1) / s, LH = (H + s - 1) / s;  // lattice size
    // Column-major lattice bins, so that a window column is contiguous in memory, and per lattice
    // column a prefix count of counted pixels, so that empty column slices cost O(1).
    std::vector<std::int32_t> by_column(static_cast<std::size_t>(LW) * LH, -1);
    std::vector<int> prefix(static_cast<std::size_t>(LW) * (LH + 1), 0);
    for (int lc = 0; lc < LW; ++lc) {
      int* pc = &prefix[static_cast<std::size_t>(lc) * (LH + 1)];
      for (int lr = 0; lr < LH; ++lr) {
        const std::size_t i = static_cast<std::size_t>(lr * s) * W + lc * s;
        int b = -1;
        if (out[i]) {
          float inc, az;
          surface::spherical(nf[i], up, uf, vf, inc, az);
          const int a = std::clamp(static_cast<int>(inc / (0.5 * M_PI) * bi), 0, bi - 1);
          const int z = std::clamp(static_cast<int>((az + M_PI) / (2 * M_PI) * ba), 0, ba - 1);
          b = a * ba + z;
        }
        by_column[static_cast<std::size_t>(lc) * LH + lr] = b;
        pc[lr + 1] = pc[lr] + (b >= 0);
      }
    }
    ScalarField f;
    f.unit = "bit";
    f.values.assign(c.size(), std::numeric_limits<float>::quiet_NaN());
    SlidingHistogram hist(bi * ba, (2 * r / s + 1) * (2 * r / s + 1), by_max);
    auto column = [&](int row, int col, bool add) {
      if (col < 0 || col >= W || col % s) return;
      const int lo = (std::max(0, row - r) + s - 1) / s, hi = std::min(H - 1, row + r) / s;
      if (hi < lo) return;
      const int lc = col / s;
      const int* pc = &prefix[static_cast<std::size_t>(lc) * (LH + 1)];
      if (pc[hi + 1] == pc[lo]) return;
      const std::int32_t* b = &by_column[static_cast<std::size_t>(lc) * LH];
      for (int lr = lo; lr <= hi; ++lr)
        if (b[lr] >= 0) add ? hist.add(b[lr]) : hist.remove(b[lr]);
    };
    for (int row = 0; row < H; ++row) {
      bool any = false;  // a row without output pixels is skipped
      for (int col = 0; col < W && !any; ++col) any = out[static_cast<std::size_t>(row) * W + col];
      if (!any) continue;
      hist.clear();
      for (int col = -r; col < r; ++col) column(row, col, true);
      for (int col = 0; col < W; ++col) {
        column(row, col + r, true);
        const std::size_t i = static_cast<std::size_t>(row) * W + col;
        if (out[i] && hist.size() > 0) f.values[i] = static_cast<float>(hist.entropy(by_max));
        column(row, col - r, false);
      }
    }
    if (ctx.debug()) vis::save_png(ctx.debug_path("wrinkledness.png"), vis::field_image(c, f.values));
    ctx.output("wrinkledness", std::move(f));
  }

 private:
  Params p_;
  int stride_ = 0;
};
CREASE_PLUGIN(Wrinkledness)
