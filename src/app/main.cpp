// manylight: the command line. Exit codes: 0 done, 2 usage, scene or shader error, 3 device or Vulkan
// error (work too big for the device included), 4 the validation layer reported errors (with
// --validate), 1 anything else.
#include <cstdio>
#include <map>
#include <string>

#include "app/commands.h"
#include "gpu/programs.h"
#include "gpu/vk_check.h"
#include "render/options.h"
#include "scene/gltf_loader.h"

using namespace manylight;

namespace {

void printUsage(FILE* out) {
  fprintf(out,
          "usage: manylight render SCENE.gltf -o OUT.exr [options]   render an image\n"
          "       manylight watch SCENE.gltf -o OUT.exr [options]    re-render when a shader or the scene changes\n"
          "       manylight explain SCENE.gltf [options]              the scene's facts, the plan and its stages\n"
          "       manylight compare A.exr B.exr [--json] [--heatmap OUT.png] [--top N]  error of A against reference B\n"
          "       manylight compare --bias-variance A1.exr ... REF.exr  squared bias and variance of renders of other seeds\n"
          "       manylight sweep SCENE.gltf --out DIR [options]      error against time for every method\n"
          "       manylight reference SCENE.gltf -o REF.exr --time S   the best reference in S seconds, its error in its header\n"
          "       manylight merge A.exr B.exr ... -o OUT.exr           one image from renders of other seeds and windows\n"
          "       manylight bench [--suite NAME] [--list] [options]   the GPU-vendor benchmark\n"
          "       manylight raybench SCENE.gltf [options]             measure BVH rays per second\n"
          "       manylight devices                                   list Vulkan devices\n"
          "       manylight COMMAND --help                            options of a command\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    printUsage(stderr);
    return 2;
  }
  const std::map<std::string, int (*)(int, char**)> commands = {
      {"render", renderCommand},   {"watch", watchCommand},         {"explain", explainCommand},
      {"raybench", rayBenchCommand}, {"devices", devicesCommand},   {"compare", compareCommand},
      {"merge", mergeCommand},     {"reference", referenceCommand}, {"bench", benchCommand},
      {"sweep", sweepCommand}};
  const std::string command = argv[1];
  try {
    if (auto it = commands.find(command); it != commands.end()) return it->second(argc, argv);
    if (command == "--help" || command == "-h" || command == "help") {
      printUsage(stdout);
      return 0;
    }
    throw UsageError("unknown command '" + command + "'");
  } catch (const UsageError& e) {
    fprintf(stderr, "manylight: %s\n", e.what());
    return 2;
  } catch (const SceneError& e) {
    fprintf(stderr, "manylight: scene error: %s\n", e.what());
    return 2;
  } catch (const ShaderError& e) {
    fprintf(stderr, "manylight: shader error: %s\n", e.what());
    return 2;
  } catch (const VulkanError& e) {
    fprintf(stderr, "manylight: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    fprintf(stderr, "manylight: error: %s\n", e.what());
    return 1;
  }
}
