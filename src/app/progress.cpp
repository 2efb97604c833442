#include "src/app/progress.h"

#include <unistd.h>

#include <cstdio>

namespace dermis {

std::string format_duration(double s) {
  char buf[32];
  if (!(s >= 0)) s = 0;
  if (s < 60)
    std::snprintf(buf, sizeof buf, "%.1fs", s);
  else if (s < 3600)
    std::snprintf(buf, sizeof buf, "%dm%02ds", int(s) / 60, int(s) % 60);
  else
    std::snprintf(buf, sizeof buf, "%dh%02dm", int(s) / 3600, (int(s) / 60) % 60);
  return buf;
}

Progress::Progress(std::string label, bool quiet, const ShotClock* shot)
    : label_(std::move(label)),
      quiet_(quiet),
      tty_(isatty(STDOUT_FILENO) != 0),
      shot_(shot),
      start_(std::chrono::steady_clock::now()) {}

std::string Progress::shot_eta(double el, double frac) const {
  if (!shot_ || shot_->total <= 1) return "";
  // This frame's projected total, then the frames after it at the mean time per frame so
  // far (this frame's projection when none has finished yet).
  const double this_frame = frac > 0 ? shot_->frame_overhead + el / frac : 0;
  const double per_frame = shot_->done > 0 ? shot_->done_seconds / shot_->done : this_frame;
  const double left = (this_frame - shot_->frame_overhead - el) + per_frame * (shot_->total - shot_->index - 1);
  return ", shot ETA " + format_duration(left);
}

void Progress::update(int done, int total) {
  if (quiet_ || total <= 0) return;
  std::lock_guard<std::mutex> lock(mutex_);
  auto now = std::chrono::steady_clock::now();
  double el = std::chrono::duration<double>(now - start_).count();
  double frac = double(done) / double(total);
  double eta = frac > 0 ? el * (1 - frac) / frac : 0;
  if (tty_) {
    // Redraw at most ~10 times a second.
    if (done < total && now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    drawn_ = true;
    const int width = 30;
    int filled = int(frac * width);
    std::string bar(size_t(filled), '#');
    bar.resize(width, '.');
    std::printf("\r%s [%s] %3d%%  %s elapsed, ETA %s%s   ", label_.c_str(), bar.c_str(), int(frac * 100),
                format_duration(el).c_str(), format_duration(eta).c_str(), shot_eta(el, frac).c_str());
    std::fflush(stdout);
  } else {
    int decile = int(frac * 10);
    if (decile == last_decile_) return;
    last_decile_ = decile;
    std::printf("%s %3d%% (%s elapsed, ETA %s%s)\n", label_.c_str(), decile * 10, format_duration(el).c_str(),
                format_duration(eta).c_str(), shot_eta(el, frac).c_str());
    std::fflush(stdout);
  }
}

void Progress::finish(const std::string& summary) {
  if (quiet_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (tty_) std::printf("\r\033[K");
  std::printf("%s %s\n", label_.c_str(), summary.c_str());
  std::fflush(stdout);
  drawn_ = false;
}

void Progress::abandon() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (tty_ && drawn_) std::printf("\r\033[K");
  std::fflush(stdout);
  drawn_ = false;
}

}  // namespace dermis
