#include "render/frame_settings.h"

namespace manylight {

const OptionTable<FrameSettings>& FrameSettings::sizeOptions() {
  static const OptionTable<FrameSettings> table = {
      integerOption("--width", &FrameSettings::width, 1, 16384, "W", "image width in pixels"),
      integerOption("--height", &FrameSettings::height, 1, 16384, "H", "image height in pixels"),
  };
  return table;
}

const OptionTable<FrameSettings>& FrameSettings::seedOptions() {
  static const OptionTable<FrameSettings> table = {
      integerOption("--seed", &FrameSettings::seed, 0, UINT32_MAX, "S", "seed of the per-pixel random sequences"),
  };
  return table;
}

const OptionTable<FrameSettings>& FrameSettings::options() {
  static const OptionTable<FrameSettings> table = [] {
    OptionTable<FrameSettings> all = sizeOptions();
    all.push_back(integerOption("--spp", &FrameSettings::samplesPerPixel, 1, 1u << 20, "N",
                                "samples per pixel (default: 64 for pt; for the many-light methods primary hits per "
                                "pixel, each gathering every light: 1, at most 1024)"));
    append(all, seedOptions());
    return all;
  }();
  return table;
}

const OptionTable<ProgressiveSettings>& ProgressiveSettings::options() {
  static const OptionTable<ProgressiveSettings> table = {
      integerOption("--iterations", &ProgressiveSettings::iterations, 1, 1u << 20, "N",
                    "renders of their own seeds, averaged (default: 1, or what --time or --target-error takes)"),
      numberOption("--time", &ProgressiveSettings::seconds, 1e-3, 1e7, "SECONDS",
                   "stop after the iteration that crosses this wall time (--method auto: the pilot's included)"),
      numberOption("--target-error", &ProgressiveSettings::targetRelMse, 1e-12, 1e6, "E",
                   "stop once the relMSE estimated from two halves of the iterations is below E (--method auto: "
                   "runs the candidate predicted to reach E soonest, its predicted bias counted in E)"),
  };
  return table;
}

const OptionTable<ShaderSettings>& ShaderSettings::options() {
  static const OptionTable<ShaderSettings> table = {
      choiceOption("--shader-variants", &ShaderSettings::specialised, {{"specialised", true}, {"general", false}},
                   "pipelines compiled for the scene's features only, or with every feature (textures, anisotropy, ...)"),
  };
  return table;
}

}  // namespace manylight
