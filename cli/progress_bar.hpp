#pragma once
// The command line's one progress bar: what the library reports through a progress callback
// (base::StageProgress, sim's study progress), drawn on stderr when it is a terminal.

#include <atomic>
#include <cstddef>
#include <mutex>
#include <string>
#include <string_view>

#include "base/parallel_for.hpp"

namespace hrisk::cli {

/// A bar on stderr, one line per stage, redrawn at most once per percent; nothing at all when
/// stderr is not a terminal (a log file gets no carriage returns). Thread-safe.
class ProgressBar {
 public:
  ProgressBar();  ///< enabled when stderr is a terminal
  explicit ProgressBar(bool enabled);
  ~ProgressBar();  ///< finish()
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// `done` of `total` items of `stage` are done; a new stage ends the previous one's line.
  void update(std::string_view stage, std::size_t done, std::size_t total);
  /// `n` more items of `stage` are done (for callers that report increments).
  void add(std::string_view stage, std::size_t n, std::size_t total);
  /// Ends the current line, if one was drawn.
  void finish();
  /// update() as a library progress callback; the bar must outlive it.
  base::StageProgress callback();

 private:
  void draw(std::string_view stage, std::size_t done, std::size_t total);  // mutex held

  bool enabled_;
  std::mutex mutex_;
  std::string stage_;
  int shown_ = -1;
  bool open_ = false;
  std::atomic<std::size_t> added_{0};
};

}  // namespace hrisk::cli
