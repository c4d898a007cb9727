#pragma once
// progress= on long calls: the Python side (lisse/_progress.py) hands the binding None or a
// callable(done, total) (a tqdm bar's updater, or the caller's own function). A ProgressBinding,
// made with the GIL held, owns the call's core::Progress and makes it current on this thread; its
// sink takes the GIL back only on the calling thread (core::Progress never reports elsewhere), so
// no Python code runs on a TBB worker. A callback that raises unwinds the call with its error.
#include <nanobind/nanobind.h>

#include <memory>
#include <optional>

#include "lisse/core/progress.hpp"

namespace lisse::py {

class ProgressBinding {
 public:
  explicit ProgressBinding(nanobind::handle callback) {
    if (callback.is_none()) return;
    nanobind::object fn = nanobind::borrow(callback);
    progress_ = std::make_unique<core::Progress>([fn](int64_t done, int64_t total) {
      nanobind::gil_scoped_acquire acquire;
      fn(done, total);
    });
    scope_.emplace(progress_.get());
  }
  /// The last report (done == total); call once the work succeeded.
  void finish() {
    if (progress_) progress_->finish();
  }
  ~ProgressBinding() {
    scope_.reset();
    if (progress_) {
      nanobind::gil_scoped_acquire acquire;  // the sink holds a Python reference
      progress_.reset();
    }
  }
  ProgressBinding(const ProgressBinding&) = delete;
  ProgressBinding& operator=(const ProgressBinding&) = delete;

 private:
  std::unique_ptr<core::Progress> progress_;
  std::optional<core::ProgressScope> scope_;
};

}  // namespace lisse::py
