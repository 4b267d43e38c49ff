// Which files each pass of a shader folder reads: its .comp and, transitively, every header it includes,
// so that a changed header rebuilds exactly the passes that use it (`manylight watch`). Found by reading
// the sources' `#include "..."` lines, resolved as glslang resolves them for the build: relative to the
// including file, then in <folder> (the -I folder: includes name their folder, "lib/common.glsl"). No device.
#pragma once
#include <filesystem>
#include <map>
#include <set>
#include <string>

namespace manylight {

struct ShaderIncludeGraph {
  std::map<std::string, std::set<std::filesystem::path>> filesOfPass;  // pass name (file stem) -> files
};

// Every <folder>/**/*.comp. A missing include is left out (the compile reports it).
ShaderIncludeGraph scanShaderFolder(const std::filesystem::path& folder);

// The passes that read `file` (any path to it; compared after weakly_canonical).
std::set<std::string> passesReading(const ShaderIncludeGraph& graph, const std::filesystem::path& file);

}  // namespace manylight
