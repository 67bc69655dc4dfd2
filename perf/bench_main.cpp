// main() of the perf benchmarks: Google Benchmark's console output, then a table of every benchmark's
// throughput relative to the scalar reference measured in the same run.
//
// Benchmark names are <kernel>/<skeleton>/<impl>, e.g. fk/smpl24/scalar and fk/smpl24/avx2, with
// Google Benchmark's own suffixes (/real_time, /threads:2) after them. For each <kernel>/<skeleton>
// the table divides every impl's items/s (frames/s) by the `scalar` impl's. With
// --benchmark_repetitions=R the median of the R runs is used, which keeps the ratio stable on a
// machine that other jobs share. The instruction set each batched variant ran with is recorded in the
// context block (batched_isa, cpu_*), and again under the table.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "engine/batch_engine.hpp"

namespace declash::perf {
namespace {

// <kernel>/<skeleton> and <impl> of a benchmark name, threads folded into the impl ("avx2 x2")
struct NameParts {
  std::string group;
  std::string impl;
  bool ok = false;
};

NameParts split_name(const benchmark::BenchmarkReporter::Run& run) {
  NameParts parts;
  const std::string& name = run.run_name.function_name;
  const std::size_t last = name.rfind('/');
  if (last == std::string::npos || last == 0) return parts;
  parts.group = name.substr(0, last);
  parts.impl = name.substr(last + 1);
  if (!run.run_name.time_type.empty()) parts.impl += " wall x" + std::to_string(run.threads);
  else if (run.threads > 1) parts.impl += " x" + std::to_string(run.threads);
  parts.ok = true;
  return parts;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// the console reporter, plus the items/s of every run kept for the ratio table
class RatioReporter final : public benchmark::ConsoleReporter {
 public:
  // plain text: the output is usually piped into a log
  RatioReporter() : ConsoleReporter(OO_None) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.error_occurred) continue;
      const NameParts parts = split_name(run);
      if (!parts.ok) continue;
      const auto items = run.counters.find("items_per_second");
      if (items == run.counters.end()) continue;
      Entry& entry = groups_[parts.group][parts.impl];
      if (run.run_type == Run::RT_Iteration) entry.samples.push_back(items->second.value);
      else if (run.aggregate_name == "median") entry.median = items->second.value;
      for (const auto& [key, counter] : run.counters)
        if (key != "items_per_second" && run.run_type == Run::RT_Iteration) entry.extra[key].push_back(counter.value);
    }
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    std::FILE* out = stdout;
    std::fprintf(out, "\n## ratio to the scalar reference (same run, median of repetitions)\n\n");
    std::fprintf(out, "| kernel / skeleton | impl | frames/s | x scalar | other rates |\n");
    std::fprintf(out, "| --- | --- | ---: | ---: | --- |\n");
    for (const auto& [group, impls] : groups_) {
      const auto scalar = impls.find("scalar");
      const double base = scalar != impls.end() ? scalar->second.value() : 0.0;
      for (const auto& [impl, entry] : impls) {
        const double rate = entry.value();
        char ratio[32] = "-";
        if (base > 0.0 && impl != "scalar") std::snprintf(ratio, sizeof ratio, "%.1f", rate / base);
        std::string extra;
        // the 1 -> 2 thread speedup of a wall-time sweep
        const std::size_t sweep = impl.rfind(" wall x2");
        if (sweep != std::string::npos) {
          const auto one = impls.find(impl.substr(0, sweep) + " wall x1");
          if (one != impls.end() && one->second.value() > 0.0) {
            char text[64];
            std::snprintf(text, sizeof text, "speedup 1->2 threads %.2f", rate / one->second.value());
            extra = text;
          }
        }
        for (const auto& [key, values] : entry.extra) {
          char text[96];
          std::snprintf(text, sizeof text, "%s%s %.4g", extra.empty() ? "" : ", ", key.c_str(), median(values));
          extra += text;
        }
        std::fprintf(out, "| %s | %s | %.4g | %s | %s |\n", group.c_str(), impl.c_str(), rate, ratio, extra.c_str());
      }
    }
    std::fflush(out);
  }

 private:
  struct Entry {
    std::vector<double> samples;  // items/s of each repetition
    double median = -1.0;         // Google Benchmark's median aggregate, when it computed one
    std::map<std::string, std::vector<double>> extra;  // other user counters, per repetition
    double value() const { return median >= 0.0 ? median : (samples.empty() ? 0.0 : declash::perf::median(samples)); }
  };
  std::map<std::string, std::map<std::string, Entry>> groups_;
};

void add_isa_context() {
  __builtin_cpu_init();
  const engine::Params params;
  const engine::BatchEngine automatic(params, 24, 256);
  benchmark::AddCustomContext("batched_isa", automatic.isa_name());
  benchmark::AddCustomContext("cpu_sse4_2", __builtin_cpu_supports("sse4.2") ? "yes" : "no");
  benchmark::AddCustomContext("cpu_avx2", __builtin_cpu_supports("avx2") ? "yes" : "no");
  benchmark::AddCustomContext("cpu_fma", __builtin_cpu_supports("fma") ? "yes" : "no");
  benchmark::AddCustomContext("cpu_avx512f", __builtin_cpu_supports("avx512f") ? "yes" : "no");
  std::printf("batched path ISA (BatchEngine::isa_name, automatic choice): %s; cpu avx2=%d fma=%d avx512f=%d\n",
              automatic.isa_name(), __builtin_cpu_supports("avx2") ? 1 : 0, __builtin_cpu_supports("fma") ? 1 : 0,
              __builtin_cpu_supports("avx512f") ? 1 : 0);
}

}  // namespace
}  // namespace declash::perf

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  declash::perf::add_isa_context();
  declash::perf::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
