// Eigen's core, included through this one header (before anything else that pulls in the x86
// intrinsics headers), so that a GCC 12 false positive is silenced in one place: with
// -march=native on AVX-512, Eigen's row-major GEMM packing inlines _mm512_undefined_ps(), whose
// self-initialisation in avx512fintrin.h reads as -Wmaybe-uninitialized (-O3, the release
// preset: 133 warnings in common/models/extra_ops.cc, 117 in tests/bench/nn/bench_nn.cc) or
// -Wuninitialized (-O2, the ci preset: 16 in extra_ops.cc); later GCC releases fixed the
// header. The pragmas cover only the lines of the headers included here.
#pragma once

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <Eigen/Core>
#pragma GCC diagnostic pop
