#include "cli/progress_bar.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace hrisk::cli {

ProgressBar::ProgressBar() : ProgressBar(isatty(STDERR_FILENO) != 0) {}

ProgressBar::ProgressBar(bool enabled) : enabled_(enabled) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(std::string_view stage, std::size_t done, std::size_t total) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  draw(stage, done, total);
}

void ProgressBar::add(std::string_view stage, std::size_t n, std::size_t total) {
  if (!enabled_) return;
  const std::size_t done = added_ += n;
  std::lock_guard<std::mutex> lock(mutex_);
  draw(stage, done, total);
}

void ProgressBar::finish() {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (open_) std::fputc('\n', stderr);
  open_ = false;
  shown_ = -1;
}

base::StageProgress ProgressBar::callback() {
  return [this](std::string_view stage, std::size_t done, std::size_t total) {
    update(stage, done, total);
  };
}

void ProgressBar::draw(std::string_view stage, std::size_t done, std::size_t total) {
  if (stage != stage_) {
    if (open_) std::fputc('\n', stderr);
    stage_ = stage;
    shown_ = -1;
  }
  const int pct = total ? static_cast<int>(100 * std::min(done, total) / total) : 100;
  if (pct == shown_) return;
  shown_ = pct;
  open_ = true;
  constexpr int kWidth = 40;
  const int fill = pct * kWidth / 100;
  std::fprintf(stderr, "\r%.*s [%.*s%*s] %3d%% (%zu/%zu)", static_cast<int>(stage_.size()),
               stage_.data(), fill, "========================================", kWidth - fill, "",
               pct, done, total);
  std::fflush(stderr);
}

}  // namespace hrisk::cli
