// Which kernel path runs (kernels.h): cpuid, then SSC_KERNELS.
#include "common/nn/kernels.h"

#include <atomic>
#include <cstdlib>
#include <string>

#include "common/base/check.h"

namespace ssc::nn::kernels {
namespace {

bool CpuSupports(Isa isa) {
  __builtin_cpu_init();
  switch (isa) {
    case Isa::kPlain: return true;
    case Isa::kAvx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case Isa::kAvx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
             __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }
  return false;
}

const Table* Entry(Isa isa) {
  switch (isa) {
    case Isa::kPlain: return SscNnKernelsPlain();
    case Isa::kAvx2: return SscNnKernelsAvx2();
    case Isa::kAvx512: return SscNnKernelsAvx512();
  }
  return nullptr;
}

struct Choice {
  const Table* table;
  std::string why;
};

Choice Choose() {
  const Isa best = Best();
  const char* env = std::getenv("SSC_KERNELS");
  if (env == nullptr || *env == '\0') return {Entry(best), "the widest this CPU supports"};
  const std::string want = env;
  for (int i = 0; i < kNumIsas; ++i) {
    const Isa isa = static_cast<Isa>(i);
    if (want != IsaName(isa)) continue;
    // A path the CPU lacks would die with SIGILL at its first instruction: say so now.
    SSC_CHECK_MSG(CpuSupports(isa), "SSC_KERNELS=" + want + ": this CPU cannot run the " + want + " kernels (best: " +
                                        std::string(IsaName(best)) + ")");
    return {Entry(isa), "SSC_KERNELS=" + want + "; the CPU supports " + std::string(IsaName(best))};
  }
  SSC_CHECK_MSG(false, "SSC_KERNELS=" + want + " is not a kernel path (avx512, avx2, plain)");
  return {nullptr, ""};
}

std::atomic<const Table*> g_testing{nullptr};

const Choice& Chosen() {
  static const Choice kChoice = Choose();
  return kChoice;
}

}  // namespace

std::string_view IsaName(Isa isa) {
  switch (isa) {
    case Isa::kPlain: return "plain";
    case Isa::kAvx2: return "avx2";
    case Isa::kAvx512: return "avx512";
  }
  return "?";
}

Isa Best() {
  if (CpuSupports(Isa::kAvx512)) return Isa::kAvx512;
  if (CpuSupports(Isa::kAvx2)) return Isa::kAvx2;
  return Isa::kPlain;
}

const Table* ForIsa(Isa isa) { return CpuSupports(isa) ? Entry(isa) : nullptr; }

const Table& Active() {
  if (const Table* t = g_testing.load(std::memory_order_relaxed)) return *t;
  return *Chosen().table;
}

void SetActiveForTesting(Isa isa) {
  const Table* t = ForIsa(isa);
  SSC_CHECK_MSG(t != nullptr, "this CPU cannot run the " + std::string(IsaName(isa)) + " kernels");
  g_testing.store(t, std::memory_order_relaxed);
}

std::string Describe() {
  return "nn kernels: " + std::string(IsaName(Active().isa)) + " (" + Chosen().why + ")";
}

}  // namespace ssc::nn::kernels
