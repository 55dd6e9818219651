// One Google Benchmark per stage of the bin-picking pipeline, at 224x171 and at 640x480 (the
// descriptors pipelines/bench/bin_224x171.yaml and bin_640x480.yaml, the same procedural scene
// and field of view). Each stage runs alone, again and again, on a frame whose inputs the stages
// before it produced once, so that a regression in one stage shows up alone. The plugins are the
// real ones, loaded by the registry. Speed is reported here, never asserted in a test.
//
//   build/bin/crease_stage_benchmarks                          # every stage, both sizes
//   build/bin/crease_stage_benchmarks --benchmark_filter=640x480/normals
#include <crease/pipeline.hpp>
#include <crease/registry.hpp>

#include <benchmark/benchmark.h>

#include <iostream>
#include <memory>

using namespace crease;

namespace {

struct Prepared {
  PipelineSpec spec;
  Frame frame;  // every stage's outputs, from one full run
};

std::shared_ptr<Prepared> prepare(const std::string& descriptor) {
  auto p = std::make_shared<Prepared>();
  p->spec = load_pipeline(descriptor, Registry::instance());
  Pipeline pipeline(p->spec);
  if (!pipeline.next(p->frame)) throw Error(descriptor + ": the source gave no frame");
  pipeline.process(p->frame, "");
  if (p->frame.ended) throw Error(descriptor + ": the frame ended at " + p->frame.ended_by + " (" + p->frame.reason + "); every stage must run");
  return p;
}

void register_stages(const std::string& label, const std::shared_ptr<Prepared>& prepared) {
  for (const auto& st : prepared->spec.stages) {
    if (!st.fallback_for.empty()) continue;  // runs only when its target found nothing
    std::shared_ptr<Stage> stage = st.loaded->create_stage();
    stage->configure(st.params);
    const StageSpec* spec = &st;
    benchmark::RegisterBenchmark((label + "/" + st.id).c_str(), [prepared, stage, spec](benchmark::State& state) {
      for (auto _ : state) {
        StageContext ctx(prepared->frame, spec->binding, "");
        stage->process(ctx);  // overwrites its own outputs in the frame
        prepared->frame.ended = false;
      }
    })->Unit(benchmark::kMillisecond);
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  try {
    for (const std::string size : {"224x171", "640x480"})
      register_stages(size, prepare(std::string(CREASE_SOURCE_DIR) + "/pipelines/bench/bin_" + size + ".yaml"));
  } catch (const std::exception& e) {
    std::cerr << "crease_stage_benchmarks: " << e.what() << "\n";
    return 3;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
