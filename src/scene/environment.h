// The environment light: radiance arriving from infinitely far away, from an equirectangular image (EXR
// or Radiance .hdr) or one colour. Mitsuba 3's convention: a direction d leaving the scene looks up
// u = atan2(d.x, -d.z) / 2pi (mod 1), v = acos(d.y) / pi, +Y up, row 0 the zenith. The rotation turns
// the environment about +Y (counter-clockwise seen from above): d looks up the map at R_y(-angle) d.
// Texels are piecewise constant (nearest lookup), so the light's sampling density matches its
// radiance exactly where the luminance does.
#pragma once
#include <glm/glm.hpp>

#include <optional>
#include <string>
#include <vector>

namespace manylight {

struct EnvironmentOptions {
  std::optional<std::string> file;   // .exr or .hdr
  std::optional<glm::vec3> color;    // a constant environment (with no file)
  float strength = 1;                // scales the radiance
  float rotationDegrees = 0;         // about +Y
  bool given() const { return file || color; }
};

struct Environment {
  std::string source;                // the file, or "constant R,G,B": for messages and the plan
  uint32_t width = 0, height = 0;
  // Per texel: rgb the radiance (strength applied), a the probability that sampling picks the texel
  // (luminance x sin(theta) of its row's centre, normalised): the density a direction is drawn with is
  // a x width x height / (2 pi^2 sin theta).
  std::vector<glm::vec4> texels;
  std::vector<float> rowCdf;         // height: inclusive cdf of the rows
  std::vector<float> columnCdf;      // width x height: each row's inclusive cdf of its columns
  float strength = 1, rotationDegrees = 0;  // as given (the texels hold the strength applied)
  float rotationRadians = 0;
  // The integral of the luminance over the sphere of directions (sr): its power through the scene's
  // cross-section is pi R^2 times this, the basis of its selection among the scene's lights.
  double luminanceIntegral = 0;
};

// The environment of `radiance` (width x height, row 0 the zenith), its sampling tables built. Every
// value must be finite and non-negative (the caller names the texel).
Environment makeEnvironment(std::string source, uint32_t width, uint32_t height, std::vector<glm::vec3> radiance,
                            float strength, float rotationDegrees);

// "sky.exr (2048x1024), strength 1, turned 0 degrees about +Y": what renders print and the stats hold.
std::string describeEnvironment(const Environment& environment);

// Reads the file or, where none is given, takes the colour; throws SceneError naming the file (missing, unreadable, not
// .exr/.hdr, a texel negative or not finite) or the option.
Environment loadEnvironment(const EnvironmentOptions& options);

}  // namespace manylight
