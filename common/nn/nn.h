// ssc::nn: a small reverse-mode autodiff over Eigen float32 tensors.
//
// Layout: float32, row-major, contiguous; images NHWC; a tensor is also a [rows, last dim]
// matrix (Tensor::Matrix()). Linear weights are [in, out] (y = x W + b); conv weights are
// [9*C, Cout] with rows in (ky, kx, c) order. Gradients accumulate (+=) into parameters.
//
// Usage (a training step and an inference step):
//
//   ssc::nn::ParamStore store;                 // all parameters in one flat buffer
//   const int w = store.Add("fc/w", {4, 8});   // default Init::UniformFanIn()
//   const int b = store.Add("fc/b", {8}, ssc::nn::Init::Zeros());
//   store.Initialize(/*seed=*/42);
//   ssc::nn::RmsProp opt(store, {/*learning_rate=*/2e-4f, /*decay=*/0.99f, /*epsilon=*/0.1f});
//
//   ssc::nn::Graph g;                          // keep one per loop: its arena is reused
//   for (int step = 0; step < n; ++step) {
//     g.Reset();                               // forget last step's nodes, rewind the arena
//     ssc::nn::Tensor x = g.Input({16, 4});    // fill x.data() / x.Matrix()
//     ssc::nn::Tensor y = Linear(x, g.Param(store, w), g.Param(store, b));
//     ssc::nn::Tensor loss = Mean(Square(Relu(y)));
//     store.ZeroGrad();
//     g.Backward(loss);                        // fills store.grads()
//     const float norm = ClipGradNorm(store.grads(), 40.f);
//     opt.Step(store);
//   }
//
//   // Inference (actors): no tape, no gradient buffers.
//   g.Reset();
//   ssc::nn::NoGradGuard no_grad(g);
//   ssc::nn::Tensor logits = Linear(g.Input({1, 4}), g.Param(store, w), g.Param(store, b));
//
//   // Snapshot / checkpoint.
//   std::vector<float> blob = store.Snapshot();   // + store.layout_hash()
//   ssc::Status s = store.LoadSnapshot(blob, store.layout_hash());
//   ssc::nn::CheckpointDir dir("runs/x/ckpt");
//   s = dir.Save(/*step=*/100, MakeCheckpoint(store, &opt));
//
// Conventions and facts:
// - Use ReluConv2d3x3(x, w, b) for Conv2d3x3(Relu(x), w, b): same result, faster, and the
//   ReLU output and its gradient are never stored.
// - Threads: SetNumThreads(n) (default 1 per process) splits large convs over the batch.
// - Kernels: the convs, matmuls and tanh/sigmoid run on the widest instruction set the CPU
//   has (AVX-512, AVX2+FMA or plain), or the one SSC_KERNELS names; the first
//   SetNumThreads logs which (kernels.h).
// - Memory: a Graph's arena holds every value, gradient and saved intermediate of one step;
//   with fixed shapes it stops growing after the first step (arena().allocated_bytes()).
// - Writing an op outside the library: NewNode(shape, {inputs}, &Backward) and a backward
//   that adds (+=) into input.grad (see Node in graph.h; the graph zeroes those buffers).
// - Errors: shape mismatches are programmer errors (SSC_CHECK, with the shapes printed);
//   snapshots and checkpoints return Status (InvalidArgument for a layout mismatch naming
//   both hashes and the first differing entry, DataLoss for a corrupt or truncated file).
#pragma once

#include "common/nn/checkpoint.h"
#include "common/nn/graph.h"
#include "common/nn/ops.h"
#include "common/nn/optim.h"
#include "common/nn/params.h"
#include "common/nn/tensor.h"
