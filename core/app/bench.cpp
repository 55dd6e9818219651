#include "bench.hpp"

#include <crease/pipeline.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>

namespace crease {
namespace {
double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
struct Result {
  std::string name;
  std::vector<std::string> order;
  std::map<std::string, std::vector<double>> ms;
  std::vector<double> totals;
  int ok = 0, frames = 0;
  // Report numbers (e.g. a judge's success) of the first repeat, per "stage.port/key".
  std::vector<std::string> report_order;
  std::map<std::string, std::vector<double>> reports;
};
}  // namespace

void run_bench(const BenchOptions& o, std::ostream& out) {
  std::vector<Result> results;
  for (const auto& path : o.pipelines) {
    LoadOptions lo;
    if (!o.input.empty()) lo.input_override = o.input;  // else each descriptor's own source
    auto spec = load_pipeline(path, Registry::instance(), lo);
    Pipeline p(spec);
    std::vector<Frame> frames;
    Frame f;
    while (p.next(f)) frames.push_back(f);  // read once: file parsing is not what we time
    Result r;
    r.name = spec.name + " (" + path + ")";
    for (const auto& st : spec.stages) r.order.push_back(st.id);
    std::cerr << "bench " << path << ": " << frames.size() << " frames x " << o.repeat << " repeats\n";
    for (int rep = 0; rep < o.repeat; ++rep) {
      for (const auto& base : frames) {
        Frame fr = base;
        fr.timings.clear();
        p.process(fr, "");
        double total = 0;
        for (const auto& t : fr.timings) {
          r.ms[t.stage_id].push_back(t.ms);
          total += t.ms;
        }
        r.totals.push_back(total);
        if (rep == 0) {
          r.ok += fr.status == "ok";
          ++r.frames;
          for (const auto& key : fr.keys()) {
            if (fr.type_of(key) != PortType::report) continue;
            for (const auto& [k, v] : fr.get<Report>(key).numbers) {
              const std::string name = key + "/" + k;
              if (!r.reports.count(name)) r.report_order.push_back(name);
              r.reports[name].push_back(v);
            }
          }
        }
      }
      std::cerr << "  repeat " << rep + 1 << "/" << o.repeat << " done\n";
    }
    results.push_back(std::move(r));
  }
  const double base_total = median(results[0].totals);
  nlohmann::json j = nlohmann::json::array();
  for (const auto& r : results) {
    out << "\n" << r.name << "  (" << r.ok << "/" << r.frames << " frames with a grasp)\n";
    out << std::left << std::setw(22) << "stage" << std::right << std::setw(12) << "median ms" << std::setw(12)
        << "vs baseline" << std::setw(10) << "share" << "\n";
    double total = median(r.totals);
    nlohmann::json jr = {{"pipeline", r.name}, {"ok", r.ok}, {"frames", r.frames}};
    for (const auto& id : r.order) {
      if (!r.ms.count(id)) continue;  // never ran (frames ended earlier)
      double m = median(r.ms.at(id));
      std::string ratio = "-";
      if (&r != &results[0] && results[0].ms.count(id)) {
        std::ostringstream s;
        s << std::fixed << std::setprecision(2) << m / std::max(1e-9, median(results[0].ms.at(id))) << "x";
        ratio = s.str();
      }
      out << std::left << std::setw(22) << id << std::right << std::setw(12) << std::fixed << std::setprecision(3) << m
          << std::setw(12) << ratio << std::setw(9) << std::setprecision(1) << 100.0 * m / std::max(1e-9, total) << "%\n";
      jr["stages"][id] = m;
    }
    out << std::left << std::setw(22) << "total (per frame)" << std::right << std::setw(12) << std::setprecision(3)
        << total << std::setw(11) << std::setprecision(2) << total / std::max(1e-9, base_total) << "x\n";
    for (const auto& name : r.report_order) {
      const auto& v = r.reports.at(name);
      double sum = 0;
      for (double x : v) sum += x;
      out << std::left << std::setw(40) << ("mean " + name) << std::right << std::setw(10) << std::setprecision(3)
          << sum / static_cast<double>(v.size()) << "  over " << v.size() << " frames that reached it; "
          << sum << "/" << r.frames << " of all frames\n";
      jr["report_means"][name] = sum / static_cast<double>(v.size());
      jr["report_frames"][name] = v.size();
    }
    jr["total_ms"] = total;
    jr["ratio_to_baseline"] = total / std::max(1e-9, base_total);
    j.push_back(jr);
  }
  if (o.output_dir.empty()) return;
  std::filesystem::create_directories(o.output_dir);
  std::ofstream(std::filesystem::path(o.output_dir) / "bench.json") << j.dump(2) << "\n";
  // Bar chart: one group of bars per stage, one colour per pipeline.
  std::vector<std::string> stages;
  for (const auto& r : results)
    for (const auto& id : r.order)
      if (r.ms.count(id) && std::find(stages.begin(), stages.end(), id) == stages.end()) stages.push_back(id);
  double vmax = 1e-6;
  for (const auto& r : results)
    for (const auto& [id, v] : r.ms) vmax = std::max(vmax, median(v));
  const int row = 16 * static_cast<int>(results.size()) + 10, left = 170, width = 520;
  cv::Mat img(40 + row * static_cast<int>(stages.size()) + 20 * static_cast<int>(results.size()), left + width + 90, CV_8UC3,
              cv::Scalar(255, 255, 255));
  const cv::Scalar colours[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214}, {189, 103, 148}};
  cv::putText(img, "median ms per stage", {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  for (size_t s = 0; s < stages.size(); ++s) {
    int y0 = 40 + static_cast<int>(s) * row;
    cv::putText(img, stages[s], {10, y0 + 12}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
    for (size_t k = 0; k < results.size(); ++k) {
      if (!results[k].ms.count(stages[s])) continue;
      double m = median(results[k].ms.at(stages[s]));
      int w = std::max(1, static_cast<int>(width * m / vmax));
      int y = y0 + 16 * static_cast<int>(k);
      cv::rectangle(img, {left, y}, {left + w, y + 12}, colours[k % 5], cv::FILLED);
      std::ostringstream t;
      t << std::fixed << std::setprecision(2) << m;
      cv::putText(img, t.str(), {left + w + 4, y + 11}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
    }
  }
  int y = 40 + row * static_cast<int>(stages.size());
  for (size_t k = 0; k < results.size(); ++k) {
    cv::rectangle(img, {10, y + 20 * static_cast<int>(k)}, {22, y + 12 + 20 * static_cast<int>(k)}, colours[k % 5], cv::FILLED);
    cv::putText(img, results[k].name, {28, y + 11 + 20 * static_cast<int>(k)}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  }
  cv::imwrite((std::filesystem::path(o.output_dir) / "bench.png").string(), img);
  out << "\nwrote " << o.output_dir << "/bench.json and bench.png\n";
}

}  // namespace crease
