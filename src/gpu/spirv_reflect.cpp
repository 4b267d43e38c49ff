#include "gpu/spirv_reflect.h"

#include <algorithm>
#include <functional>
#include <map>
#include <vector>

namespace manylight {
namespace {

// Opcodes and enums from the SPIR-V specification, section 3.
enum : uint32_t {
  OpExecutionMode = 16, OpTypeInt = 21, OpTypeFloat = 22, OpTypeVector = 23, OpTypeMatrix = 24,
  OpTypeArray = 28, OpTypeStruct = 30, OpTypePointer = 32, OpConstant = 43, OpVariable = 59,
  OpMemberDecorate = 72, OpExecutionModeId = 331,
  ExecutionModeLocalSize = 17, ExecutionModeLocalSizeId = 38, DecorationOffset = 35, StorageClassPushConstant = 9,
  StorageClassPhysicalStorageBuffer = 5349,
};

struct Type {
  uint32_t opcode = 0;
  std::vector<uint32_t> operands;  // words after the result id
};

}  // namespace

ShaderReflection reflectSpirv(std::span<const uint32_t> words) {
  if (words.size() < 5 || words[0] != 0x07230203u) throw std::runtime_error("not a SPIR-V module");
  ShaderReflection reflection;
  std::map<uint32_t, Type> types;
  std::map<uint32_t, uint32_t> constants;
  std::map<uint32_t, std::map<uint32_t, uint32_t>> memberOffsets;
  uint32_t pushPointerType = 0;
  std::vector<uint32_t> localSizeIds;  // SPIR-V 1.6 modules name the local size by constant ids

  for (size_t i = 5; i < words.size();) {
    uint32_t count = words[i] >> 16, opcode = words[i] & 0xffff;
    if (count == 0 || i + count > words.size()) throw std::runtime_error("truncated SPIR-V instruction");
    const uint32_t* op = &words[i + 1];
    switch (opcode) {
      case OpExecutionMode:
        if (op[1] == ExecutionModeLocalSize) std::copy(op + 2, op + 5, reflection.localSize);
        break;
      case OpExecutionModeId:
        if (op[1] == ExecutionModeLocalSizeId) localSizeIds.assign(op + 2, op + 5);
        break;
      case OpTypeInt: case OpTypeFloat: case OpTypeVector: case OpTypeMatrix: case OpTypeArray:
      case OpTypeStruct: case OpTypePointer:
        types[op[0]] = Type{opcode, std::vector<uint32_t>(op + 1, op + count - 1)};
        break;
      case OpConstant:
        constants[op[1]] = op[2];
        break;
      case OpMemberDecorate:
        if (op[2] == DecorationOffset) memberOffsets[op[0]][op[1]] = op[3];
        break;
      case OpVariable:
        if (op[2] == StorageClassPushConstant) pushPointerType = op[0];
        break;
    }
    i += count;
  }

  std::function<uint32_t(uint32_t)> sizeOf = [&](uint32_t id) -> uint32_t {
    const Type& t = types.at(id);
    switch (t.opcode) {
      case OpTypeInt: case OpTypeFloat: return t.operands[0] / 8;
      case OpTypeVector: case OpTypeMatrix: return sizeOf(t.operands[0]) * t.operands[1];
      case OpTypeArray: return sizeOf(t.operands[0]) * constants.at(t.operands[1]);
      case OpTypePointer:
        if (t.operands[0] == StorageClassPhysicalStorageBuffer) return 8;
        throw std::runtime_error("unsupported pointer inside a push-constant block");
      case OpTypeStruct: {
        uint32_t end = 0;
        for (uint32_t m = 0; m < t.operands.size(); ++m) end = std::max(end, memberOffsets[id][m] + sizeOf(t.operands[m]));
        return end;
      }
    }
    throw std::runtime_error("unsupported type in a push-constant block");
  };
  for (size_t i = 0; i < localSizeIds.size(); ++i) reflection.localSize[i] = constants.at(localSizeIds[i]);
  if (pushPointerType) reflection.pushConstantBytes = sizeOf(types.at(pushPointerType).operands[1]);
  return reflection;
}

}  // namespace manylight
