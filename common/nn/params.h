// All parameters of a model in one contiguous float buffer (and a parallel gradient buffer):
// optimizers run over one vector, a snapshot is one blob plus a layout hash.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/rng.h"
#include "common/base/status.h"
#include "common/nn/tensor.h"

namespace ssc::nn {

// How a parameter is initialised by ParamStore::Initialize. fan_in = size / last dim,
// fan_out = last dim (weights are [in, out]; a conv weight [9*C, Cout] has fan_in 9*C).
struct Init {
  enum class Kind { kZeros, kConstant, kUniformFanIn, kGlorotUniform, kNormal, kLstmBias };
  Kind kind = Kind::kZeros;
  float value = 0.f;  // kConstant: the value; kNormal: the std; kUniform*: a gain (1 = plain)

  static Init Zeros() { return {Kind::kZeros, 0.f}; }
  static Init Constant(float v) { return {Kind::kConstant, v}; }
  // U(-gain/sqrt(fan_in), gain/sqrt(fan_in)) (the PyTorch Linear/Conv default bound).
  static Init UniformFanIn(float gain = 1.f) { return {Kind::kUniformFanIn, gain}; }
  // U(-a, a), a = gain * sqrt(6 / (fan_in + fan_out)).
  static Init GlorotUniform(float gain = 1.f) { return {Kind::kGlorotUniform, gain}; }
  static Init Normal(float stddev) { return {Kind::kNormal, stddev}; }
  // LSTM bias [4H] with gates (i, f, g, o): 1 on the forget block, 0 elsewhere.
  static Init LstmBias() { return {Kind::kLstmBias, 1.f}; }
};

struct ParamEntry {
  std::string name;
  Shape shape;
  int64_t offset = 0;  // into the flat buffer
  Init init;
};

// Layout identity: FNV-1a 64 over (name, rank, dims) of every entry in order.
uint64_t LayoutHash(std::span<const ParamEntry> entries);

class ParamStore {
 public:
  ParamStore() = default;

  // Registers a parameter; returns its index. Names must be unique. Pointers from data()
  // or views taken earlier are invalidated (register everything first, then train).
  int Add(std::string name, const Shape& shape, Init init = Init::UniformFanIn());
  // Fills every parameter from its Init, in registration order, from `seed`.
  void Initialize(uint64_t seed);

  int size() const { return static_cast<int>(entries_.size()); }
  int64_t num_floats() const { return static_cast<int64_t>(values_.size()); }
  const ParamEntry& entry(int i) const { return entries_[static_cast<size_t>(i)]; }
  std::span<const ParamEntry> entries() const { return entries_; }
  // Index of `name`, or -1.
  int Find(std::string_view name) const;

  std::span<float> values() { return values_; }
  std::span<const float> values() const { return values_; }
  std::span<float> grads() { return grads_; }
  std::span<const float> grads() const { return grads_; }
  float* value(int i) { return values_.data() + entry(i).offset; }
  float* grad(int i) { return grads_.data() + entry(i).offset; }
  MatrixMap ValueMatrix(int i) { return MatrixMap(value(i), entry(i).shape.rows(), entry(i).shape.last()); }
  MatrixMap GradMatrix(int i) { return MatrixMap(grad(i), entry(i).shape.rows(), entry(i).shape.last()); }
  void ZeroGrad();

  uint64_t layout_hash() const { return LayoutHash(entries_); }
  // One line per entry: "name [shape]".
  std::string LayoutString() const;

  // Snapshot: the flat values; load checks size and layout hash and leaves the store
  // unchanged on error.
  std::vector<float> Snapshot() const { return values_; }
  Status LoadSnapshot(std::span<const float> values, uint64_t layout_hash);
  // Compares layouts entry by entry; the error names the first differing entry.
  Status CheckLayout(std::span<const ParamEntry> other) const;

 private:
  std::vector<ParamEntry> entries_;
  std::vector<float> values_;
  std::vector<float> grads_;
};

}  // namespace ssc::nn
