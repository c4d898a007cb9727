#pragma once
/// Watching long calls: a progress counter that the kernels' loops tick and that reports, at most
/// every `interval`, to a sink (the Python bindings' sink calls a tqdm bar or the caller's
/// `progress(done, total)`).
///
/// Contract:
///  - advance() and addTotal() are cheap (one relaxed atomic add) and safe from any thread, TBB
///    workers included.
///  - The sink runs only on the thread that made the Progress (the calling thread: the one that
///    released the GIL), never on a TBB worker thread; like pollInterrupt(), the report is a poll
///    made when that thread's own share of the loop ticks. The sink may throw (the caller's
///    callback raised): the exception unwinds the call like core::Interrupted.
///  - Reports are monotone: `done` never decreases and never exceeds `total`; finish() makes the
///    last report (done == total) once the work is complete.
///
/// The kernels find the call's Progress through currentProgress() (set by a ProgressScope on the
/// calling thread); a loop reads it once before going parallel and ticks it from every block:
///
///     core::Progress* progress = core::currentProgress();
///     tbb::parallel_for(range, [&](auto& r) { ...; if (progress) progress->advance(r.size()); });
///
/// Without a scope currentProgress() is null and the ticks cost one thread-local load per loop.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <thread>
#include <utility>

namespace lisse::core {

class Progress {
 public:
  using Sink = std::function<void(int64_t done, int64_t total)>;
  using Clock = std::chrono::steady_clock;

  explicit Progress(Sink sink, Clock::duration interval = std::chrono::milliseconds(100))
      : sink_(std::move(sink)), owner_(std::this_thread::get_id()), interval_(interval),
        last_(Clock::now()) {}
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Announces more work (a loop about to start); any thread.
  void addTotal(int64_t n) noexcept { total_.fetch_add(n, std::memory_order_relaxed); }
  /// Sets the whole amount of work when it is known up front; any thread.
  void setTotal(int64_t n) noexcept { total_.store(n, std::memory_order_relaxed); }
  /// Records finished work; any thread. On the owner thread, reports when `interval` passed.
  void advance(int64_t n) {
    done_.fetch_add(n, std::memory_order_relaxed);
    if (std::this_thread::get_id() == owner_ && Clock::now() - last_ >= interval_) report(false);
  }
  /// The work is complete: the last report, done == total (owner thread, once).
  void finish() {
    if (finished_) return;
    finished_ = true;
    const int64_t t = std::max({total_.load(std::memory_order_relaxed),
                                done_.load(std::memory_order_relaxed), lastTotal_, int64_t(1)});
    done_.store(t, std::memory_order_relaxed);
    total_.store(t, std::memory_order_relaxed);
    report(true);
  }
  int64_t done() const noexcept { return done_.load(std::memory_order_relaxed); }
  int64_t total() const noexcept { return total_.load(std::memory_order_relaxed); }

 private:
  void report(bool force) {
    if (std::this_thread::get_id() != owner_ || !sink_) return;
    // The total only grows (loops announce themselves) and done is clamped to it.
    const int64_t total = std::max(total_.load(std::memory_order_relaxed), lastTotal_);
    const int64_t done =
        std::max(std::min(done_.load(std::memory_order_relaxed), total), lastDone_);
    last_ = Clock::now();
    if (!force && done == lastDone_ && total == lastTotal_) return;
    lastDone_ = done, lastTotal_ = total;
    sink_(done, total);
    last_ = Clock::now();  // the sink's own time (drawing a bar) does not count
  }

  Sink sink_;
  std::thread::id owner_;
  Clock::duration interval_;
  Clock::time_point last_;
  std::atomic<int64_t> done_{0}, total_{0};
  int64_t lastDone_ = 0, lastTotal_ = 0;  // owner thread only
  bool finished_ = false;
};

namespace detail {
inline Progress*& currentProgressSlot() noexcept {
  thread_local Progress* current = nullptr;
  return current;
}
}  // namespace detail

/// The Progress of the call running on this thread, or null.
inline Progress* currentProgress() noexcept { return detail::currentProgressSlot(); }

/// Makes `progress` the current one on this thread for the scope's life (nestable; null allowed).
class ProgressScope {
 public:
  explicit ProgressScope(Progress* progress) : previous_(detail::currentProgressSlot()) {
    detail::currentProgressSlot() = progress;
  }
  ~ProgressScope() { detail::currentProgressSlot() = previous_; }
  ProgressScope(const ProgressScope&) = delete;
  ProgressScope& operator=(const ProgressScope&) = delete;

 private:
  Progress* previous_;
};

/// Shorthands for serial code on the calling thread (no-ops without a current Progress).
inline void progressAddTotal(int64_t n) noexcept {
  if (Progress* p = currentProgress()) p->addTotal(n);
}
inline void progressAdvance(int64_t n) {
  if (Progress* p = currentProgress()) p->advance(n);
}

}  // namespace lisse::core
