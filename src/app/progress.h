#pragma once
/// Progress of long work: a bar with an ETA redrawn in place on a terminal, plain lines
/// (at most one per ~10 %) when stdout is not a terminal (a log file, a farm's output).
/// In a batch render each frame's line also carries the shot's position and ETA.

#include <chrono>
#include <mutex>
#include <string>

namespace dermis {

/// Where a frame stands in its shot: for the shot's ETA.
struct ShotClock {
  int index = 0;              ///< 0-based position of this frame among those rendered
  int total = 1;              ///< frames to render in this run
  int done = 0;               ///< frames finished before this one
  double done_seconds = 0;    ///< their wall-clock time (build, render, write)
  double frame_overhead = 0;  ///< seconds this frame spent before rendering (build)
};

class Progress {
 public:
  /// `shot` (may be null) must outlive the Progress.
  Progress(std::string label, bool quiet, const ShotClock* shot = nullptr);
  /// Thread-safe; `done` of `total` units finished.
  void update(int done, int total);
  /// Final line with the summary.
  void finish(const std::string& summary);
  /// Ends a half-drawn bar (before an error message or on interruption).
  void abandon();

 private:
  std::string shot_eta(double frame_elapsed, double frame_fraction) const;
  std::string label_;
  bool quiet_, tty_;
  const ShotClock* shot_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  int last_decile_ = -1;
  bool drawn_ = false;
  std::mutex mutex_;
};

/// "1m05s", "3.2s".
std::string format_duration(double seconds);

}  // namespace dermis
