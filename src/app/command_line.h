// What the commands share: their options' groups beyond the render settings (output files, the device,
// the scene file), parsing a command's words into its typed settings (with --help), the checks made
// before any work, the device, and the progress bar.
#pragma once
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gpu/vulkan_context.h"
#include "render/options.h"
#include "render/render_output.h"
#include "scene/gltf_loader.h"

namespace manylight {

struct OutputFiles {
  static constexpr const char* kGroup = "output";
  std::string exr;  // required where a command writes an image
  std::optional<std::string> png, stats;
  static OptionTable<OutputFiles> options(const std::string& exrHelp, bool withStats);
};

struct DeviceSettings {
  static constexpr const char* kGroup = "device";
  std::optional<std::string> device;  // index or name substring
  bool validate = false;
  std::optional<std::string> shaderDir;
  // --validate; with `choice` also --device, with `shaderDir` also --shader-dir.
  static OptionTable<DeviceSettings> options(bool choice, bool shaderDir);
};

struct SceneFileSettings {
  static constexpr const char* kGroup = "scene file";
  std::optional<uint32_t> camera;
  std::optional<glm::vec3> lookFrom, lookAt, up;
  std::optional<float> fovDegrees;
  bool allowOutsideFiles = false;
  std::optional<std::string> environment;
  std::optional<glm::vec3> environmentColor;
  std::optional<float> environmentStrength, environmentRotation;
  static const OptionTable<SceneFileSettings>& options();
  SceneLoadOptions load() const;
};

struct HelpFlag {
  static constexpr const char* kGroup = "help";
  bool help = false;
  static const OptionTable<HelpFlag>& options();
};

// A command's words (argv[2..]) against its table: the settings start as `defaults`; --help (every command
// has it, in its HelpFlag member `help`) prints the usage and the table's help, and parseCommand returns
// nothing. The words that are no option are returned in `positional`.
template <class C>
std::optional<C> parseCommand(const OptionTable<C>& table, const C& defaults, const char* usage, int argc, char** argv,
                              ArgumentList* arguments = nullptr) {
  ArgumentList args = splitArguments(table, std::vector<std::string>(argv + 2, argv + argc));
  C command = defaults;
  applyArguments(table, args, command);
  if (command.help.help) {
    printf("usage: %s\n%s", usage, formatHelp(table, defaults).c_str());
    return std::nullopt;
  }
  if (arguments) *arguments = std::move(args);
  return command;
}

// An output is checked before any work: the file type its name says, and a folder that exists and can be
// written, so that a render of many minutes does not end in a failed write.
void checkOutputFile(const std::string& path, const std::string& extension, const std::string& option);
// -o (required, .exr), --png and --stats where given.
void checkOutputFiles(const OutputFiles& files, const std::string& command);

std::unique_ptr<VulkanContext> openDevice(const DeviceSettings& device);
// 4 where the validation layer reported errors, else `code`.
int validationExit(const VulkanContext& ctx, int code);
// The environment light, if any, and the loader's warnings, on stderr.
void printSceneNotes(const Scene& scene);

// A progress bar on a terminal, naming the stage, the time elapsed and an estimate of the time left;
// nothing when stderr is a file or a pipe.
ProgressFn progressBar();

}  // namespace manylight
