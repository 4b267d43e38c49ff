// Running a program without a shell between (a quote or a space in a path is just a character). In the
// lowest layer because the shader folder (programs.cpp) needs it; the sweep's plot uses it too.
#pragma once
#include <string>
#include <vector>

namespace manylight {

// Runs args[0] (looked up on PATH when it has no '/') with args[1..], and returns its exit status, or
// -1 if it could not be started or did not exit. With `outputPath`, its stdout and stderr go there.
int runProgram(const std::vector<std::string>& args, const std::string& outputPath = "");

}  // namespace manylight
