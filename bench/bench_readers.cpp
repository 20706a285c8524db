// bench/bench_readers.cpp — parse time of the largest bundled motion files (io/asf_amc.h,
// io/bvh.h), moved here from the unit tests, where a wall-clock limit failed on loaded machines
// and said nothing about correctness:
//
//   BM_ParseAmc   cmu/49/49_18.amc (~900 KB, 1102 frames) against 49.asf
//   BM_ParseBvh   cmu-bvh-iclone/05/005_01.bvh (299 frames)
//
// Each run reports bytes/s. Data: $PRIORTRACK_DATA (core/data_path.h); without the files the
// benchmark is skipped with a message.
#include <benchmark/benchmark.h>

#include "priortrack/core/atomic_file.h"
#include "priortrack/core/data_path.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/io/bvh.h"

namespace {

using namespace priortrack;

void BM_ParseAmc(benchmark::State& state) {
  const auto asf = find_data("cmu/49/49.asf"), amc = find_data("cmu/49/49_18.amc");
  if (!asf || !amc) {
    state.SkipWithError("cmu/49/49.asf or 49_18.amc not found: set PRIORTRACK_DATA");
    return;
  }
  const Skeleton skeleton = read_asf(*asf);
  const std::string text = read_file(*amc);
  for (auto _ : state) benchmark::DoNotOptimize(parse_amc(text, skeleton, amc->string()));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(text.size()));
}
BENCHMARK(BM_ParseAmc)->Unit(benchmark::kMillisecond);

void BM_ParseBvh(benchmark::State& state) {
  const auto bvh = find_data("cmu-bvh-iclone/05/005_01.bvh");
  if (!bvh) {
    state.SkipWithError("cmu-bvh-iclone/05/005_01.bvh not found: set PRIORTRACK_DATA");
    return;
  }
  const std::string text = read_file(*bvh);
  for (auto _ : state) benchmark::DoNotOptimize(parse_bvh(text, bvh->string()));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(text.size()));
}
BENCHMARK(BM_ParseBvh)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
