#pragma once
// Every operation plugin built into this program (the list is generated from ops/CMakeLists.txt).
#include "engine/op/operation.hpp"

namespace plushie::ops {

void register_all(OperationRegistry& registry);
OperationRegistry default_registry();

}  // namespace plushie::ops
