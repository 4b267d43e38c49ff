#include "gpu/shader_includes.h"

#include <fstream>
#include <regex>

namespace manylight {
namespace fs = std::filesystem;
namespace {

std::vector<std::string> includesOf(const fs::path& file) {
  static const std::regex include(R"re(^\s*#\s*include\s*"([^"]+)")re");
  std::vector<std::string> names;
  std::ifstream in(file);
  std::string line;
  std::smatch m;
  while (std::getline(in, line))
    if (std::regex_search(line, m, include)) names.push_back(m[1]);
  return names;
}

void collect(const fs::path& file, const fs::path& folder, std::set<fs::path>& files) {
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(file, ec);
  if (!files.insert(canonical).second) return;  // seen: include guards, or a cycle
  for (const std::string& name : includesOf(canonical)) {
    for (const fs::path& candidate : {canonical.parent_path() / name, folder / name}) {
      if (fs::is_regular_file(candidate, ec)) {
        collect(candidate, folder, files);
        break;
      }
    }
  }
}

}  // namespace

ShaderIncludeGraph scanShaderFolder(const fs::path& folder) {
  ShaderIncludeGraph graph;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(folder, ec); !ec && it != fs::recursive_directory_iterator(); ++it)
    if (it->path().extension() == ".comp")
      collect(it->path(), folder, graph.filesOfPass[it->path().stem().string()]);
  return graph;
}

std::set<std::string> passesReading(const ShaderIncludeGraph& graph, const fs::path& file) {
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(file, ec);
  std::set<std::string> passes;
  for (const auto& [pass, files] : graph.filesOfPass)
    if (files.count(canonical)) passes.insert(pass);
  return passes;
}

}  // namespace manylight
