#pragma once
#include <ostream>
#include <string>
#include <vector>

namespace crease {
struct BenchOptions {
  std::vector<std::string> pipelines;  // the first is the baseline
  std::string input;  // "" = each descriptor's own source
  int repeat = 5;
  std::string output_dir;  // "" = no bench.json / bench.png
};
/// Times every stage of every pipeline on every frame of the input, `repeat` times; prints the
/// per-stage medians and the ratio of each pipeline's median total to the baseline's.
void run_bench(const BenchOptions& options, std::ostream& out);
}  // namespace crease
