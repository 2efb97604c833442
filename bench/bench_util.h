#pragma once
/// Small pieces the benchmarks share.

#include <ctime>

namespace dermis::bench {

/// CPU time of the whole process (every thread), seconds: steadier than wall time on a
/// shared machine.
inline double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

}  // namespace dermis::bench
