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

namespace {

// --crop X0,Y0,X1,Y1: four integers; that the window lies in the frame is film()'s check (the frame's
// size may be given after it).
Option<FrameSettings> cropOption() {
  Option<FrameSettings> o{"--crop", "X0,Y0,X1,Y1",
                          "render only the frame's pixels [X0,X1) x [Y0,Y1) (from the top-left), each traced as the whole "
                          "frame's render traces it (mrcs draws its rows among the window's pixels), so windows that "
                          "tile the frame merge into its image (manylight merge; not with --method auto)",
                          FrameSettings::kGroup};
  o.parse = [n = o.name](FrameSettings& f, const std::string& text) {
    const std::vector<std::string> fields = option_detail::splitFields(n, text, 4, "four integers X0,Y0,X1,Y1");
    uint32_t v[4];
    for (int i = 0; i < 4; ++i) v[i] = uint32_t(option_detail::parseInteger(n, fields[i], 0, 16384));
    if (v[2] <= v[0] || v[3] <= v[1])
      throw UsageError(n + " " + text + ": the window is empty (X1 must exceed X0 and Y1 exceed Y0)");
    f.crop = PixelWindow{v[0], v[1], v[2], v[3]};
  };
  o.format = [](const FrameSettings& f) -> std::optional<std::string> {
    if (!f.crop) return std::nullopt;
    const PixelWindow& w = *f.crop;
    return std::to_string(w.x0) + "," + std::to_string(w.y0) + "," + std::to_string(w.x1) + "," + std::to_string(w.y1);
  };
  o.json = [](const FrameSettings& f) {
    if (!f.crop) return nlohmann::json(nullptr);
    return nlohmann::json::array({f.crop->x0, f.crop->y0, f.crop->x1, f.crop->y1});
  };
  return o;
}

}  // namespace

Film FrameSettings::film() const {
  if (!crop) return Film::whole(width, height);
  const PixelWindow& w = *crop;
  if (w.x1 > width || w.y1 > height)
    throw UsageError("--crop " + std::to_string(w.x0) + "," + std::to_string(w.y0) + "," + std::to_string(w.x1) + "," +
                     std::to_string(w.y1) + " reaches outside the " + std::to_string(width) + "x" + std::to_string(height) +
                     " frame");
  return Film{width, height, w.x0, w.y0, w.x1 - w.x0, w.y1 - w.y0};
}

const OptionTable<FrameSettings>& FrameSettings::options() {
  static const OptionTable<FrameSettings> table = [] {
    OptionTable<FrameSettings> all = sizeOptions();
    all.push_back(integerOption("--spp", &FrameSettings::samplesPerPixel, 1, 1u << 20, "N",
                                "samples per pixel (default: 64 for pt; for the many-light methods primary hits per "
                                "pixel, each gathering every light: 1, at most 1024)"));
    append(all, seedOptions());
    all.push_back(cropOption());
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
