// The oracle executor: the same Model run op by op on libtorch's ATen
// operators, an implementation independent of XNNPACK's kernels, for tests.
#pragma once

#include <memory>
#include <string>

#include "vision/executor.h"

namespace wc::vision {

bool CreateAtenExecutor(std::shared_ptr<const Model> model, std::unique_ptr<Executor>* out,
                        std::string* error);

}  // namespace wc::vision
