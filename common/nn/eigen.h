// Eigen's core, included through this one header (before anything else that pulls in the x86
// intrinsics headers), so that a GCC 12 false positive is silenced in one place: with
// -march=native on AVX-512, Eigen's row-major GEMM packing inlines _mm512_undefined_ps(), whose
// self-initialisation in avx512fintrin.h reads as -Wmaybe-uninitialized (133 warnings in
// common/models/extra_ops.cc, 117 in tests/bench/nn/bench_nn.cc; later GCC releases fixed the
// header). The pragma covers only the lines of the headers included here.
#pragma once

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Core>
#pragma GCC diagnostic pop
