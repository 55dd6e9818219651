#pragma once
// Benchmark suites: named experiments (the paper's) that run every variant descriptor on the
// same simulated trials and report judged success with Wilson intervals (docs/06-benchmark-suites.md).
#include <ostream>
#include <string>
#include <vector>

namespace crease {

struct SuiteOptions {
  std::string suite;          // a name (pipelines/bench/suites/NAME.yaml) or a path to a suite file
  int trials = 0;             // trials per cloth kind and task; 0 = the suite's own
  std::string task;           // run only this task ("" = all)
  std::vector<std::string> clothes;  // only these of each task's cloth kinds (empty = all)
  int jobs = 1;               // worker processes
  int shard_index = 0, shard_count = 1;  // run only trials with index % count == index
  std::string output_dir;     // default: bench/<suite name>
  bool progress = true;       // a progress bar with an ETA on stderr
};

/// Runs the suite's trials (this shard's), writes OUTPUT/records/*.json (one per trial),
/// OUTPUT/summary.json, OUTPUT/summary.md and OUTPUT/success.png, OUTPUT/stages.png; prints the
/// Markdown table.
void run_suite(const SuiteOptions& options, std::ostream& out);

/// Combines shard outputs of one suite into `output_dir` (records copied, summary remade);
/// refuses shards of different suites or settings, and overlapping or missing trials.
void merge_suite(const std::vector<std::string>& shard_dirs, const std::string& output_dir, std::ostream& out);

/// Parses "I/N" (0 <= I < N). Throws Error on anything else.
void parse_shard(const std::string& text, int& index, int& count);

}  // namespace crease
