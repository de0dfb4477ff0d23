// Generation time of the paper's two data sets (cart-pole 10,000 rows, IB 100,000
// rows), CSV formatting included, written to a discarding stream so the disk does
// not enter the figure. Arg = worker threads (1 = one core).
#include <benchmark/benchmark.h>

#include <ostream>
#include <streambuf>

#include "plants/dataset/dataset.hpp"

namespace {

// Counts the bytes and drops them.
class CountingBuffer final : public std::streambuf {
 public:
  std::size_t bytes = 0;

 protected:
  std::streamsize xsputn(const char*, std::streamsize n) override {
    bytes += static_cast<std::size_t>(n);
    return n;
  }
  int_type overflow(int_type c) override {
    ++bytes;
    return c;
  }
};

void run_paper_dataset(benchmark::State& bench, const char* plant) {
  fuzzyrl::plants::DatasetConfig config = fuzzyrl::plants::paper_dataset_config(plant);
  config.threads = static_cast<int>(bench.range(0));
  std::size_t bytes = 0;
  for (auto _ : bench) {
    CountingBuffer buffer;
    std::ostream out(&buffer);
    fuzzyrl::plants::generate_dataset(config, out);
    bytes = buffer.bytes;
  }
  bench.counters["rows"] = static_cast<double>(config.trajectories) * config.steps;
  bench.counters["MB"] = static_cast<double>(bytes) / 1e6;
}

void BM_PaperDatasetCartpole(benchmark::State& bench) { run_paper_dataset(bench, "cartpole"); }
void BM_PaperDatasetIb(benchmark::State& bench) { run_paper_dataset(bench, "ib"); }

BENCHMARK(BM_PaperDatasetCartpole)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PaperDatasetIb)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
