#include "common/process/heap_trim.h"

#include <malloc.h>
#include <unistd.h>

#include <cstdio>

#include "common/base/run_dir.h"

namespace ssc::process {

int64_t ResidentBytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return 0;
  long long size = 0, resident = 0;
  const int n = std::fscanf(f, "%lld %lld", &size, &resident);
  std::fclose(f);
  return n == 2 ? resident * static_cast<int64_t>(sysconf(_SC_PAGESIZE)) : 0;
}

double TrimHeap() {
  const double t0 = MonotonicSeconds();
  malloc_trim(0);
  return MonotonicSeconds() - t0;
}

bool HeapTrimmer::MaybeTrim(double now_s) {
  if (!(interval_s_ > 0.0) || now_s - last_s_ < interval_s_) return false;
  last_s_ = now_s;
  seconds_ += TrimHeap();
  ++trims_;
  return true;
}

}  // namespace ssc::process
