// sensorimotor_bench: every benchmarks/*_bench.cpp in one binary, OpenCV on one thread, and
// at the end a table pairing each kernel with its OpenCV peer and its memcpy floor.
//
// Google Benchmark's flags work unchanged: --benchmark_format=json|csv prints that format on
// stdout (the table then goes to stderr), --benchmark_out=FILE --benchmark_out_format=… writes
// the file as usual.
//
// Defaults (each overridable on the command line): 5 repetitions reported as aggregates,
// 0.1 s minimum time per repetition. The table uses the median wall time of the repetitions.
#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace {

struct Entry {
  std::vector<double> samples_s;  // iteration runs
  double median_s = -1.0;         // the "median" aggregate, when reported
  std::string error;
};

double median(std::vector<double> v) {
  if (v.empty()) return -1.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The display reporter Google Benchmark would use for --benchmark_format (console, json or
// csv), wrapped so that every run is also collected for the ratio table. The table goes to
// stdout after the console output, or to stderr with json/csv so that stdout stays exactly
// the chosen format for the tools that parse it.
class RatioTableReporter final : public benchmark::BenchmarkReporter {
 public:
  RatioTableReporter(benchmark::BenchmarkReporter* display, std::ostream& table) : display_(display), table_(table) {}

  bool ReportContext(const Context& context) override { return display_->ReportContext(context); }

  void ReportRuns(const std::vector<Run>& runs) override {
    display_->ReportRuns(runs);
    for (const Run& run : runs) {
      const std::string& name = run.run_name.function_name;
      if (entries_.count(name) == 0) order_.push_back(name);
      Entry& e = entries_[name];
      if (run.error_occurred) {
        e.error = run.error_message;
        continue;
      }
      const double seconds = run.GetAdjustedRealTime() / benchmark::GetTimeUnitMultiplier(run.time_unit);
      if (run.run_type == Run::RT_Iteration) {
        e.samples_s.push_back(seconds);
      } else if (run.aggregate_name == "median") {
        e.median_s = seconds;
      }
    }
  }

  void Finalize() override {
    display_->Finalize();
    struct Row {
      const Entry* ours = nullptr;
      const Entry* peer = nullptr;
      const Entry* floor = nullptr;
    };
    // (kernel, size) in the order the benchmarks ran.
    std::vector<std::pair<std::pair<std::string, std::string>, Row>> rows;
    auto row_of = [&rows](const std::pair<std::string, std::string>& key) -> Row& {
      for (auto& r : rows) {
        if (r.first == key) return r.second;
      }
      return rows.emplace_back(key, Row{}).second;
    };
    for (const std::string& name : order_) {
      const Entry& entry = entries_.at(name);
      std::string kernel = name.rfind("BM_", 0) == 0 ? name.substr(3) : name;
      std::string size;
      if (const auto slash = kernel.find('/'); slash != std::string::npos) {
        size = kernel.substr(slash + 1);
        kernel.resize(slash);
      }
      const Entry** slot = nullptr;
      Row& row = row_of({strip(kernel, "_Peer", "_Floor"), size});
      if (ends_with(kernel, "_Peer")) {
        slot = &row.peer;
      } else if (ends_with(kernel, "_Floor")) {
        slot = &row.floor;
      } else {
        slot = &row.ours;
      }
      *slot = &entry;
    }
    print("\nsensorimotor ratio table (median wall time per call; peer = nearest OpenCV path, floor = memcpy of the input)\n");
    print("%-28s %-12s %12s %12s %10s %10s\n", "kernel", "size", "ours_us", "peer_us", "ours/peer", "ours/floor");
    for (const auto& [key, row] : rows) {
      if (row.ours == nullptr) continue;
      const double ours = value(row.ours);
      const double peer = value(row.peer);
      const double floor = value(row.floor);
      print("%-28s %-12s %12s %12s %10s %10s\n", key.first.c_str(), key.second.c_str(), micro(ours).c_str(),
                  micro(peer).c_str(), ratio(ours, peer).c_str(), ratio(ours, floor).c_str());
    }
    for (const auto& [name, entry] : entries_) {
      if (!entry.error.empty()) {
        print("ERROR %s: %s\n", name.c_str(), entry.error.c_str());
        failed_ = true;
      }
    }
    table_.flush();
  }

  [[nodiscard]] bool failed() const { return failed_; }

 private:
  template <typename... Args>
  void print(const char* format, Args... args) {
    char line[256];
    std::snprintf(line, sizeof line, format, args...);
    table_ << line;
  }
  static bool ends_with(const std::string& s, const char* suffix) {
    const std::size_t n = std::strlen(suffix);
    return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
  }
  static std::string strip(std::string s, const char* a, const char* b) {
    for (const char* suffix : {a, b}) {
      if (ends_with(s, suffix)) s.resize(s.size() - std::strlen(suffix));
    }
    return s;
  }
  static double value(const Entry* e) {
    if (e == nullptr || !e->error.empty()) return -1.0;
    return e->median_s >= 0.0 ? e->median_s : median(e->samples_s);
  }
  static std::string micro(double s) {
    if (s < 0.0) return "-";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", s * 1e6);
    return buf;
  }
  static std::string ratio(double a, double b) {
    if (a < 0.0 || b <= 0.0) return "-";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", a / b);
    return buf;
  }

  std::unique_ptr<benchmark::BenchmarkReporter> display_;
  std::ostream& table_;
  std::map<std::string, Entry> entries_;
  std::vector<std::string> order_;
  bool failed_ = false;
};

bool has_flag(int argc, char** argv, const char* flag) {
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], flag, std::strlen(flag)) == 0) return true;
  }
  return false;
}

// The display format asked for (the last --benchmark_format=…), "console" by default.
std::string display_format(int argc, char** argv) {
  std::string format = "console";
  const char* flag = "--benchmark_format=";
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], flag, std::strlen(flag)) == 0) format = argv[i] + std::strlen(flag);
  }
  return format;
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // OpenCV peers on one core, as ours

  std::vector<char*> args(argv, argv + argc);
  std::string repetitions = "--benchmark_repetitions=5";
  std::string aggregates = "--benchmark_report_aggregates_only=true";
  std::string min_time = "--benchmark_min_time=0.1";
  if (!has_flag(argc, argv, "--benchmark_repetitions")) args.push_back(repetitions.data());
  if (!has_flag(argc, argv, "--benchmark_report_aggregates_only") && !has_flag(argc, argv, "--benchmark_display_aggregates_only")) {
    args.push_back(aggregates.data());
  }
  if (!has_flag(argc, argv, "--benchmark_min_time")) args.push_back(min_time.data());
  int n = static_cast<int>(args.size());
  args.push_back(nullptr);

  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  // After Initialize(), which has read --benchmark_format and the colour flags.
  RatioTableReporter reporter(benchmark::CreateDefaultDisplayReporter(),
                              display_format(argc, argv) == "console" ? std::cout : std::cerr);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return reporter.failed() ? 1 : 0;
}
