// Ops the models need that common/nn does not have (yet). Same contract as nn's ops: forward
// now, backward recorded next to it; each has a gradient check in tests/unit/models.
#pragma once

#include "common/nn/nn.h"

namespace ssc::models {

// Element-wise tan(x); d/dx = 1 + tan(x)^2. For the inverse of the atan goal squashing.
nn::Tensor Tan(nn::Tensor x);

}  // namespace ssc::models
