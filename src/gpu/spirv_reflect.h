// The little SPIR-V reflection the host needs to check a dispatch: local size and push-constant size.
#pragma once
#include <cstdint>
#include <span>
#include <stdexcept>

namespace manylight {

struct ShaderReflection {
  uint32_t localSize[3] = {1, 1, 1};
  uint32_t pushConstantBytes = 0;  // 0 when the shader declares no push constants
};

// Throws std::runtime_error on a malformed module.
ShaderReflection reflectSpirv(std::span<const uint32_t> words);

}  // namespace manylight
