// The layers, read from the sources: every include names its folder, and no file includes from a layer
// above its own. Sources: gpu <- scene <- render <- eval <- app, and inside render the path tracer and
// the many-light pipeline apart from each other, both below the automatic plan. Shaders: lib <- pt,
// many_light <- eval (a method's shaders never include another method's). C++ reaches the shader
// headers it shares with the shaders (shaders/<folder>/...) at or below its own layer.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>
#include <vector>

namespace manylight {
namespace {

namespace fs = std::filesystem;

struct Include {
  std::string file;  // relative to the repository
  int line;
  std::string target;
};

std::vector<Include> includesUnder(const std::string& folder) {
  std::vector<Include> found;
  const fs::path root = MANYLIGHT_SOURCE_DIR;
  const std::regex include(R"(^\s*#\s*include\s*"([^"]+)\")");
  for (const auto& entry : fs::recursive_directory_iterator(root / folder)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path());
    std::string text;
    std::smatch m;
    for (int line = 1; std::getline(in, text); ++line)
      if (std::regex_search(text, m, include)) found.push_back({fs::relative(entry.path(), root).string(), line, m[1]});
  }
  return found;
}

// The layer of a path ("render/many_light/gather.h" -> "render/many_light"); the deepest one known.
std::string layerOf(const std::string& path, const std::map<std::string, int>& ranks) {
  std::string best;
  for (const auto& [layer, rank] : ranks)
    if (path.rfind(layer + "/", 0) == 0 && layer.size() > best.size()) best = layer;
  return best;
}

// Source layers: a file may include from layers of its rank or below. Inside render: what every method
// shares (render/ itself), the path tracer and the many-light pipeline (one rank, apart: two layers of one
// rank under the same parent must not include each other), the settings of them all, the automatic plan
// that returns settings, and the methods, which run any of them.
const std::map<std::string, int> kSourceRanks = {
    {"gpu", 0},         {"scene", 1},          {"render", 2},         {"render/pt", 3},   {"render/many_light", 3},
    {"render/settings", 4}, {"render/auto", 5}, {"render/methods", 6}, {"eval", 7},       {"app", 8}};
// The shader folders, with the source rank that may include their headers.
const std::map<std::string, int> kShaderRanks = {{"lib", 0}, {"pt", 1}, {"many_light", 1}, {"eval", 2}};
const std::map<std::string, int> kShaderFolderSourceRank = {{"lib", 0}, {"pt", 3}, {"many_light", 3}, {"eval", 7}};

bool siblings(const std::string& a, const std::string& b) {
  return a != b && a.find('/') != std::string::npos && b.find('/') != std::string::npos &&
         a.substr(0, a.find('/')) == b.substr(0, b.find('/'));
}

std::string violation(const Include& i, const std::string& why) {
  return i.file + ":" + std::to_string(i.line) + ": #include \"" + i.target + "\": " + why;
}

// Whether `from` (a source layer) may include a header of source layer `to`.
std::string sourceRule(const std::string& from, const std::string& to) {
  const int a = kSourceRanks.at(from), b = kSourceRanks.at(to);
  if (b > a) return to + " is above " + from;
  if (b == a && siblings(from, to)) return to + " and " + from + " are apart";
  return "";
}

std::vector<std::string> sourceViolations() {
  std::vector<std::string> out;
  for (const Include& i : includesUnder("src")) {
    const std::string from = layerOf(i.file.substr(4), kSourceRanks);
    if (from.empty()) {
      out.push_back(violation(i, "the file is in no layer"));
      continue;
    }
    if (i.target.rfind("shaders/", 0) == 0) {
      const std::string folder = i.target.substr(8, i.target.find('/', 8) - 8);
      auto rank = kShaderFolderSourceRank.find(folder);
      if (rank == kShaderFolderSourceRank.end()) out.push_back(violation(i, "no such shader folder"));
      else if (rank->second > kSourceRanks.at(from)) out.push_back(violation(i, "shaders/" + folder + " is above " + from));
      continue;
    }
    const std::string to = layerOf(i.target, kSourceRanks);
    if (to.empty()) out.push_back(violation(i, "names no layer (include by path from src/)"));
    else if (std::string why = sourceRule(from, to); !why.empty()) out.push_back(violation(i, why));
  }
  return out;
}

std::vector<std::string> shaderViolations() {
  std::vector<std::string> out;
  for (const Include& i : includesUnder("shaders")) {
    const std::string from = layerOf(i.file.substr(8), kShaderRanks);
    const std::string to = layerOf(i.target, kShaderRanks);
    if (from.empty()) out.push_back(violation(i, "the file is in no shader folder"));
    else if (to.empty()) out.push_back(violation(i, "names no shader folder (include by path from shaders/)"));
    else if (kShaderRanks.at(to) > kShaderRanks.at(from)) out.push_back(violation(i, to + " is above " + from));
    else if (to != from && kShaderRanks.at(to) == kShaderRanks.at(from)) out.push_back(violation(i, to + " is another method's"));
  }
  return out;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

TEST(Layers, NoSourceIncludesFromALayerAboveItsOwn) {
  const std::vector<std::string> v = sourceViolations();
  EXPECT_TRUE(v.empty()) << joined(v);
  EXPECT_GT(includesUnder("src").size(), 200u);  // the scan found the sources
}

TEST(Layers, NoShaderIncludesFromAFolderAboveItsOwn) {
  const std::vector<std::string> v = shaderViolations();
  EXPECT_TRUE(v.empty()) << joined(v);
  EXPECT_GT(includesUnder("shaders").size(), 40u);
}

// The rules themselves, on made-up includes: each kind of violation is caught.
TEST(Layers, TheRulesCatchEachKindOfViolation) {
  EXPECT_NE(sourceRule("scene", "render"), "");
  EXPECT_NE(sourceRule("render/pt", "render/many_light"), "");
  EXPECT_NE(sourceRule("render/many_light", "render/auto"), "");
  EXPECT_NE(sourceRule("render/auto", "render/methods"), "");
  EXPECT_NE(sourceRule("render", "render/settings"), "");
  EXPECT_NE(sourceRule("render", "eval"), "");
  EXPECT_EQ(sourceRule("render/auto", "render/many_light"), "");
  EXPECT_EQ(sourceRule("render/many_light", "render"), "");
  EXPECT_EQ(sourceRule("app", "gpu"), "");
  EXPECT_EQ(layerOf("render/many_light/gather.h", kSourceRanks), "render/many_light");
  EXPECT_EQ(layerOf("renderer/x.h", kSourceRanks), "");
}

}  // namespace
}  // namespace manylight
