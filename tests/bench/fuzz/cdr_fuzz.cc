// libFuzzer target over the CDR view and the validators (cdr_fuzz_entry.h); built only with
// SSC_FUZZ (the `fuzz` preset, clang). tests/bench/fuzz/run_fuzz.sh runs it.
#include <cstddef>
#include <cstdint>

#include "tests/bench/fuzz/cdr_fuzz_entry.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return ssc::dds::fuzz::RunCdrInput(data, size);
}
