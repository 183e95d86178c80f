#pragma once
// The benchmarks' memory figure: the process's peak resident set so far, in MB.

#include <sys/resource.h>

namespace scanstation::bench {

inline double peakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;
}

}  // namespace scanstation::bench
