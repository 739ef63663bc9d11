// Controller cost of the PH-LDR star without its plant (README "Performance", requirement 2):
// the shipped diagrams/seeds/ph_ldr_star.yaml (trajectory, inverse kinematics, three fuzzy-PID +
// NNPC axes, forward kinematics) with emulator.ph_ldr replaced by the inputs it produced.
//   1. One normal closed-loop run of the whole 13 s diagram, the plant behind a Tap module that
//      records, every scan, the plant's input channels right after its read() (exactly what the
//      executor copies into the arena) and the valve commands the diagram wrote.
//   2. The same compiled diagram runs with the Tap in playback: read() hands out the recorded
//      images in order, write() only checks the commands against the recording (the replay is
//      the closed loop's controller, bit for bit, or the benchmark stops with an error).
// Counters: median_us = median over all scans of the wall time of one scan (one clock read per
// scan); the breakdown benchmark sums the executor's per-block profile by block family.
//   ./build/bench/bench_controller --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "plcrt/blocks/standard.hpp"
#include "plcrt/diagrams/loader.hpp"
#include "plcrt/io/standard.hpp"
#include "plcrt/runtime/clock.hpp"
#include "plcrt/runtime/executor.hpp"
#include "plcrt/runtime/io_host.hpp"

using namespace plcrt;

namespace {

// Stands in for one module of a diagram with the same channels. Recording: forwards read() and
// write() to the real module and keeps a copy of every scan's images. Playback: the module is
// gone and the copies are handed out again.
class Tap final : public IoModule {
 public:
  explicit Tap(IoModule& real) : IoModule(real.name()), real_(&real) {
    for (const auto& c : real.channels()) {
      add_channel(c);
      (c.dir == Direction::Input ? in_ : out_).push_back(static_cast<int>(channels().size()) - 1);
    }
  }
  void playback() {
    real_ = nullptr;
    k_ = 0;
    mismatch_ = false;
  }
  bool mismatch() const { return mismatch_; }
  std::size_t scans() const { return recorded_in_.size() / in_width(); }

  IoStatus read(const ScanInfo& si) override {
    if (real_) {
      const IoStatus s = real_->read(si);
      for (int c : in_) {
        const auto src = real_->image(c);
        std::copy(src.begin(), src.end(), image(c).begin());
        recorded_in_.insert(recorded_in_.end(), src.begin(), src.end());
      }
      return s;
    }
    const double* src = recorded_in_.data() + (k_ % scans()) * in_width();
    for (int c : in_) {
      auto dst = image(c);
      std::copy(src, src + dst.size(), dst.begin());
      src += dst.size();
    }
    return IoStatus::Ok;
  }
  IoStatus write(const ScanInfo& si) override {
    if (real_) {
      for (int c : out_) {
        const auto src = image(c);
        std::copy(src.begin(), src.end(), real_->image(c).begin());
        recorded_out_.insert(recorded_out_.end(), src.begin(), src.end());
      }
      return real_->write(si);
    }
    if (k_ < scans()) {
      const double* want = recorded_out_.data() + k_ * out_width();
      for (int c : out_) {
        const auto got = image(c);
        if (std::memcmp(got.data(), want, got.size() * sizeof(double)) != 0) mismatch_ = true;
        want += got.size();
      }
    }
    ++k_;
    return IoStatus::Ok;
  }
  IoStatus write_safe(const ScanInfo& si) override { return real_ ? real_->write_safe(si) : IoStatus::Ok; }
  void reset() override {
    if (real_) real_->reset();
    k_ = 0;
  }

 private:
  std::size_t width(const std::vector<int>& chans) const {
    std::size_t n = 0;
    for (int c : chans) n += static_cast<std::size_t>(channels()[static_cast<std::size_t>(c)].size);
    return n;
  }
  std::size_t in_width() const { return width(in_); }
  std::size_t out_width() const { return width(out_); }

  IoModule* real_;
  std::vector<int> in_, out_;
  std::vector<double> recorded_in_, recorded_out_;
  std::size_t k_ = 0;
  bool mismatch_ = false;
};

// The diagram, compiled once, with its plant recorded over the diagram's own duration.
struct Replay {
  std::string error;
  Registry reg;
  IoRegistry io;
  DiagramDoc doc;
  std::unique_ptr<Diagram> d;
  IoHost host;
  std::unique_ptr<Tap> tap;
  std::unique_ptr<Executor> ex;
  std::int64_t scans = 0;

  Replay() {
    register_standard_blocks(reg);
    register_standard_io(io);
    Diagnostics diag;
    const std::string path = std::string(PLCRT_BENCH_SOURCE_DIR) + "/diagrams/seeds/ph_ldr_star.yaml";
    if (!load_diagram(path, reg, doc, diag) || !(d = build_diagram(doc, reg, &io, diag)) || !host.bring_up(*d, diag)) {
      error = diag.str();
      return;
    }
    const auto mods = host.bind(*d);
    if (mods.size() != 1) {
      error = "expected the plant as the diagram's only module";
      return;
    }
    tap = std::make_unique<Tap>(*mods[0]);
    ex = std::make_unique<Executor>(*d, std::vector<IoModule*>{tap.get()});
    scans = std::llround(doc.duration.value_or(1.0) / d->base_period());
    for (std::int64_t k = 0; k < scans; ++k)
      if (ex->scan() != ScanResult::Ok) {
        error = ex->fault_message();
        return;
      }
    tap->playback();
    ex->reset();
  }
};

Replay& replay() {
  static Replay r;
  return r;
}

double median(std::vector<double>& v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// One iteration = the whole 13 s replayed (13000 scans).
void BM_PhLdrStarController(benchmark::State& state) {
  Replay& r = replay();
  if (!r.error.empty()) {
    state.SkipWithError(r.error.c_str());
    return;
  }
  std::vector<double> us(static_cast<std::size_t>(r.scans));
  std::vector<double> all;
  for (auto _ : state) {
    r.ex->reset();
    auto t = std::chrono::steady_clock::now();
    for (std::int64_t k = 0; k < r.scans; ++k) {
      r.ex->scan();
      const auto t1 = std::chrono::steady_clock::now();
      us[static_cast<std::size_t>(k)] = std::chrono::duration<double, std::micro>(t1 - t).count();
      t = t1;
    }
    all.insert(all.end(), us.begin(), us.end());
  }
  if (r.tap->mismatch()) {
    state.SkipWithError("the replayed controller's commands differ from the closed loop's");
    return;
  }
  state.counters["scans"] = static_cast<double>(r.scans);
  double sum = 0.0;
  for (double v : all) sum += v;
  state.counters["mean_us"] = sum / static_cast<double>(all.size());
  state.counters["median_us"] = median(all);
}
BENCHMARK(BM_PhLdrStarController)->Unit(benchmark::kMillisecond);

// Where the scan goes: the executor's profile (one clock read per block, included in the
// figures) summed per block family, microseconds per scan (mean over the run).
void BM_PhLdrStarControllerBreakdown(benchmark::State& state) {
  Replay& r = replay();
  if (!r.error.empty()) {
    state.SkipWithError(r.error.c_str());
    return;
  }
  MonotonicClock clock;
  std::map<std::string, double> ns;
  double total_ns = 0.0, module_ns = 0.0;
  std::int64_t n = 0;
  r.ex->set_profile_clock(&clock);
  for (auto _ : state) {
    r.ex->reset();
    for (std::int64_t k = 0; k < r.scans; ++k) {
      const std::int64_t t0 = clock.now_ns();
      r.ex->scan();
      total_ns += static_cast<double>(clock.now_ns() - t0);
      const auto b = r.ex->block_ns();
      for (std::size_t i = 0; i < b.size(); ++i) {
        const std::string& type = r.d->blocks()[i].type;
        ns[type.substr(0, type.find('.'))] += static_cast<double>(b[i]);
      }
      module_ns += static_cast<double>(r.ex->module_ns()[0]);
      ++n;
    }
  }
  r.ex->set_profile_clock(nullptr);
  const double per = 1e-3 / static_cast<double>(n);
  double blocks = 0.0;
  for (const auto& [family, t] : ns) {
    state.counters[family + "_us"] = t * per;
    blocks += t;
  }
  state.counters["replay_io_us"] = module_ns * per;
  state.counters["executor_us"] = (total_ns - blocks - module_ns) * per;
  state.counters["scan_us"] = total_ns * per;
}
BENCHMARK(BM_PhLdrStarControllerBreakdown)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
