#include "app/command_line.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <memory>

namespace manylight {

OptionTable<OutputFiles> OutputFiles::options(const std::string& exrHelp, bool withStats) {
  OptionTable<OutputFiles> table = {
      textOption("--output", &OutputFiles::exr, "OUT.exr", exrHelp, "-o"),
      textOption("--png", &OutputFiles::png, "PREVIEW.png", "also write an sRGB tone-mapped preview"),
  };
  if (withStats)
    table.push_back(textOption("--stats", &OutputFiles::stats, "STATS.json", "write timings, device and scene details as JSON"));
  return table;
}

OptionTable<DeviceSettings> DeviceSettings::options(bool choice, bool shaderDir) {
  OptionTable<DeviceSettings> table;
  if (choice)
    table.push_back(textOption("--device", &DeviceSettings::device, "D",
                               "device index or name substring (default: discrete, integrated, then CPU)"));
  table.push_back(
      flagOption("--validate", &DeviceSettings::validate, "enable the Khronos validation layer; exit 4 on any validation error"));
  if (shaderDir)
    table.push_back(textOption("--shader-dir", &DeviceSettings::shaderDir, "DIR",
                               "compile the passes at run time from this shader folder (laid out as shaders/) "
                               "instead of using the SPIR-V built in"));
  return table;
}

const OptionTable<SceneFileSettings>& SceneFileSettings::options() {
  static const OptionTable<SceneFileSettings> table = {
      integerOption("--camera", &SceneFileSettings::camera, 0, 1u << 20, "N",
                    "index of the glTF camera to render through (default: the first in the scene; without "
                    "one, the scene's bounding sphere framed from +Z)"),
      vectorOption("--look-from", &SceneFileSettings::lookFrom, -1e30, 1e30, "X,Y,Z",
                   "the camera's position in the file's world space (with --look-at; overrides its camera)"),
      vectorOption("--look-at", &SceneFileSettings::lookAt, -1e30, 1e30, "X,Y,Z", "the point the camera looks at"),
      vectorOption("--up", &SceneFileSettings::up, -1e30, 1e30, "X,Y,Z",
                   "the camera's up direction with --look-from (default 0,1,0)"),
      numberOption("--fov", &SceneFileSettings::fovDegrees, 0.01, 179, "DEGREES",
                   "the camera's vertical field of view (default: the file camera's, or 45.8)"),
      flagOption("--allow-outside-files", &SceneFileSettings::allowOutsideFiles,
                 "let buffer and image URIs name files outside the scene's folder"),
      textOption("--environment", &SceneFileSettings::environment, "FILE.exr|FILE.hdr",
                 "light the scene with an equirectangular environment (Mitsuba's convention: +Y up, row 0 the "
                 "zenith, -Z the left edge's centre)"),
      vectorOption("--environment-color", &SceneFileSettings::environmentColor, 0, 1e30, "R,G,B",
                   "light the scene with a constant environment of this radiance"),
      numberOption("--environment-strength", &SceneFileSettings::environmentStrength, 0, 1e30, "S",
                   "scales the environment's radiance (default 1)"),
      numberOption("--environment-rotation", &SceneFileSettings::environmentRotation, -36000, 36000, "DEGREES",
                   "turns the environment about +Y (right-handed; default 0)"),
  };
  return table;
}

SceneLoadOptions SceneFileSettings::load() const {
  SceneLoadOptions load;
  if (camera) load.camera = int(*camera);
  load.allowOutsideFiles = allowOutsideFiles;
  load.environment.file = environment;
  load.environment.color = environmentColor;
  if (environment && environmentColor)
    throw UsageError("--environment and --environment-color: give one of them");
  if (!load.environment.given() && (environmentStrength || environmentRotation))
    throw UsageError(std::string(environmentStrength ? "--environment-strength" : "--environment-rotation") +
                     " without an environment (--environment or --environment-color)");
  if (lookFrom.has_value() != lookAt.has_value()) throw UsageError("--look-from and --look-at: give both");
  if (up && !lookFrom) throw UsageError("--up: only with --look-from and --look-at");
  load.view.lookFrom = lookFrom;
  load.view.lookAt = lookAt;
  load.view.up = up;
  load.view.fovDegrees = fovDegrees;
  load.environment.strength = environmentStrength.value_or(1);
  load.environment.rotationDegrees = environmentRotation.value_or(0);
  return load;
}

const OptionTable<HelpFlag>& HelpFlag::options() {
  static const OptionTable<HelpFlag> table = {flagOption("--help", &HelpFlag::help, "show this help", "-h")};
  return table;
}

void checkOutputFile(const std::string& path, const std::string& extension, const std::string& option) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(tolower(c));
  if (ext != extension) throw UsageError(option + " " + path + ": the file name must end in " + extension);
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) dir = ".";
  if (!std::filesystem::is_directory(dir)) throw UsageError(option + " " + path + ": folder " + dir.string() + " does not exist");
  if (access(dir.c_str(), W_OK) != 0) throw UsageError(option + " " + path + ": folder " + dir.string() + " is not writable");
}

void checkOutputFiles(const OutputFiles& files, const std::string& command) {
  if (files.exr.empty()) throw UsageError(command + " needs -o OUT.exr");
  checkOutputFile(files.exr, ".exr", "-o");
  if (files.png) checkOutputFile(*files.png, ".png", "--png");
  if (files.stats) checkOutputFile(*files.stats, ".json", "--stats");
}

std::unique_ptr<VulkanContext> openDevice(const DeviceSettings& device) {
  ContextOptions co;
  co.validation = device.validate;
  co.device = device.device.value_or("");
  return createContext(co);
}

int validationExit(const VulkanContext& ctx, int code) {
  if (ctx.validationErrors > 0) {
    fprintf(stderr, "error: the validation layer reported %u error(s)\n", ctx.validationErrors.load());
    return 4;
  }
  return code;
}

void printSceneNotes(const Scene& scene) {
  if (scene.environment) fprintf(stderr, "environment: %s\n", describeEnvironment(*scene.environment).c_str());
  for (const auto& w : scene.warnings) fprintf(stderr, "warning: %s: %s\n", scene.name.c_str(), w.c_str());
}

namespace {

std::string formatSeconds(double s) {
  char text[32];
  if (s < 60) snprintf(text, sizeof text, "%.1f s", s);
  else if (s < 3600) snprintf(text, sizeof text, "%d min %02d s", int(s) / 60, int(s) % 60);
  else snprintf(text, sizeof text, "%d h %02d min", int(s) / 3600, int(s) / 60 % 60);
  return text;
}

}  // namespace

ProgressFn progressBar() {
  if (!isatty(STDERR_FILENO)) return {};
  const auto start = std::chrono::steady_clock::now();
  auto ended = std::make_shared<bool>(false);  // the bar's last line is written: 100 % once, not again
  return [start, ended](double fraction, const std::string& stage) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    fraction = std::clamp(fraction, 0.0, 1.0);
    if (fraction >= 1 && *ended) return;
    *ended = fraction >= 1;
    const int filled = int(fraction * 30);
    // The time left as the fraction done so far extrapolates it: only once there is a fraction to go by.
    const std::string left = fraction > 0.02 && fraction < 1 ? ", ~" + formatSeconds(elapsed * (1 - fraction) / fraction) + " left" : "";
    fprintf(stderr, "\r\033[K[%s%s] %5.1f%%  %s  %s%s", std::string(filled, '#').c_str(),
            std::string(30 - filled, ' ').c_str(), fraction * 100, stage.c_str(), formatSeconds(elapsed).c_str(), left.c_str());
    if (fraction >= 1) fprintf(stderr, "\n");
    fflush(stderr);
  };
}

}  // namespace manylight
