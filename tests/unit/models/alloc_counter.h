// Counts heap allocations (operator new and malloc) of the test binary that includes
// alloc_counter.cc, for the "no allocation per step after warm-up" tests.
#pragma once

#include <cstdint>

namespace ssc::models::testing {
int64_t AllocationCount();
}  // namespace ssc::models::testing
