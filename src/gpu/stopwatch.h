// Wall time since a moment, in milliseconds: what every pass, stage and command reports its time in.
#pragma once
#include <chrono>

namespace manylight {

inline double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace manylight
