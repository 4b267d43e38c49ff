// The settings every method reads: the image, its samples and seed, progressive budgets, and which
// shader variants compile; each declares its options beside its fields (options.h).
#pragma once
#include <cstdint>
#include <optional>

#include "render/options.h"
#include "scene/scene.h"

namespace manylight {

// A window of the frame, in its pixels from the top-left: columns [x0, x1), rows [y0, y1).
struct PixelWindow {
  uint32_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool operator==(const PixelWindow&) const = default;
};

struct FrameSettings {
  static constexpr const char* kGroup = "image";
  uint32_t width = 512, height = 512;
  uint32_t seed = 1;  // of the per-pixel random sequences (and of the light paths, for the many-light methods)
  // Samples per pixel: the path tracer's (64 where unset), or a many-light render's primary hits, each
  // gathering every light (1 where unset).
  std::optional<uint32_t> samplesPerPixel;
  // The window of the frame the image holds (--crop); unset: the whole frame. Its pixels are the whole
  // frame's render's, so renders of windows that tile the frame merge into that render's image.
  std::optional<PixelWindow> crop;
  // What the image holds of the width x height frame: UsageError where the crop leaves it.
  Film film() const;
  static const OptionTable<FrameSettings>& options();      // all of them
  static const OptionTable<FrameSettings>& sizeOptions();  // --width, --height: commands that size an image
  static const OptionTable<FrameSettings>& seedOptions();  // --seed
};

// What a method's plan renders of the frame: its image's size, and the frame that image is a window of
// where it is not all of it (--crop).
struct PlannedImage {
  uint32_t width = 0, height = 0;  // the image's
  std::optional<Film> crop;        // unset: the image is the frame
  Film film() const { return crop.value_or(Film::whole(width, height)); }
  void place(const Film& film) {
    width = film.width;
    height = film.height;
    crop = film.isWhole() ? std::nullopt : std::optional<Film>(film);
  }
};

// Progressive rendering (progressive.h): a method's render repeated with new seeds, averaged.
struct ProgressiveSettings {
  static constexpr const char* kGroup = "progressive";
  std::optional<uint32_t> iterations;  // at most; unset: 1, or as many as a time or error budget takes
  std::optional<double> seconds;       // stop after the iteration that crosses this wall time
  std::optional<double> targetRelMse;  // stop once the estimated relMSE is below this
  // Not an option: iterations run whatever the time (a reference's trials need an error estimate).
  uint32_t minimumIterations = 1;
  static const OptionTable<ProgressiveSettings>& options();
};

struct ShaderSettings {
  static constexpr const char* kGroup = "shaders";
  bool specialised = true;  // pipelines compiled for the scene's features only, or with every feature
  static const OptionTable<ShaderSettings>& options();
};

// Which iteration of a progressive render this is: its state, set by the iterations (never an option).
struct ProgressiveIteration {
  uint32_t index = 0;
  uint32_t pixelSeed = 1;  // the first iteration's seed, whose pixel sequence every iteration continues
};

}  // namespace manylight
