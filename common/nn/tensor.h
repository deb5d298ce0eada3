// Shapes and tensor handles of the autodiff graph (see nn.h for the overview).
// Note for op writers: Tensor::shape()/data() look the node up; a reference to a node or its
// shape is invalidated by the next node created (copy a Shape before calling NewNode).
//
// Layout: every tensor is float32, row-major and contiguous. Images are NHWC. A tensor of
// rank r is also seen as a matrix [rows = product of all dims but the last, cols = last dim]
// (Tensor::Matrix()); this is the view the ops broadcast over.
#pragma once

#include "common/nn/eigen.h"

#include <array>
#include <cstdint>
#include <initializer_list>
#include <string>

#include "common/base/check.h"

namespace ssc::nn {

using MatrixRM = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MatrixMap = Eigen::Map<MatrixRM>;
using ConstMatrixMap = Eigen::Map<const MatrixRM>;

// Up to 4 dimensions (NHWC is the largest we need).
class Shape {
 public:
  static constexpr int kMaxRank = 4;
  Shape() = default;
  Shape(std::initializer_list<int64_t> dims) {
    SSC_CHECK_LE(static_cast<int>(dims.size()), kMaxRank);
    for (int64_t d : dims) {
      SSC_CHECK_GE(d, 0);
      dims_[rank_++] = d;
    }
  }
  int rank() const { return rank_; }
  // Negative indices count from the end: dim(-1) is the last dimension.
  int64_t dim(int i) const {
    if (i < 0) i += rank_;
    SSC_CHECK(i >= 0 && i < rank_);
    return dims_[i];
  }
  int64_t operator[](int i) const { return dim(i); }
  int64_t size() const {
    int64_t n = 1;
    for (int i = 0; i < rank_; ++i) n *= dims_[i];
    return n;
  }
  int64_t last() const { return rank_ == 0 ? 1 : dims_[rank_ - 1]; }
  // Rows of the [rows, last] matrix view.
  int64_t rows() const { return rank_ == 0 ? 1 : size() / (last() == 0 ? 1 : last()); }
  Shape WithDim(int i, int64_t d) const {
    if (i < 0) i += rank_;
    SSC_CHECK(i >= 0 && i < rank_);
    Shape s = *this;
    s.dims_[i] = d;
    return s;
  }
  bool operator==(const Shape& o) const {
    if (rank_ != o.rank_) return false;
    for (int i = 0; i < rank_; ++i)
      if (dims_[i] != o.dims_[i]) return false;
    return true;
  }
  bool operator!=(const Shape& o) const { return !(*this == o); }
  std::string ToString() const;  // "[16,72,96,3]"

 private:
  std::array<int64_t, kMaxRank> dims_{};
  int rank_ = 0;
};

std::ostream& operator<<(std::ostream& os, const Shape& s);

class Graph;

// A handle to one node of a Graph: cheap to copy, valid until the graph's next Reset().
class Tensor {
 public:
  Tensor() = default;
  Tensor(Graph* graph, int32_t id) : graph_(graph), id_(id) {}

  bool valid() const { return graph_ != nullptr; }
  Graph* graph() const { return graph_; }
  int32_t id() const { return id_; }

  const Shape& shape() const;
  int64_t size() const { return shape().size(); }
  int64_t dim(int i) const { return shape().dim(i); }
  bool requires_grad() const;

  // The forward value. Writable: fill an Input() this way.
  float* data() const;
  // The gradient d(loss)/d(this) after Graph::Backward(); nullptr if the tensor does not
  // require a gradient or no backward pass has run.
  float* grad() const;
  // [rows, last dim] views of value and gradient.
  MatrixMap Matrix() const { return MatrixMap(data(), shape().rows(), shape().last()); }
  MatrixMap GradMatrix() const;
  // Value of a single-element tensor (e.g. a loss).
  float item() const {
    SSC_CHECK_EQ(size(), 1);
    return *data();
  }

 private:
  Graph* graph_ = nullptr;
  int32_t id_ = -1;
};

}  // namespace ssc::nn
