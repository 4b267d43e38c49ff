#include "scene/environment.h"

#include <ImfArray.h>
#include <ImfRgbaFile.h>
#include <stb_image.h>

#include <cmath>
#include <filesystem>

#include "scene/scene.h"

namespace manylight {
namespace {

double luminance(glm::vec3 c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(tolower(c));
  return ext;
}

struct RawImage {
  uint32_t width = 0, height = 0;
  std::vector<glm::vec3> radiance;
};

RawImage readExrRgb(const std::string& path) {
  try {
    Imf::RgbaInputFile file(path.c_str());
    const Imath::Box2i window = file.dataWindow();
    const int width = window.max.x - window.min.x + 1, height = window.max.y - window.min.y + 1;
    Imf::Array2D<Imf::Rgba> pixels(height, width);
    file.setFrameBuffer(&pixels[0][0] - window.min.x - window.min.y * width, 1, width);
    file.readPixels(window.min.y, window.max.y);
    RawImage image{uint32_t(width), uint32_t(height), {}};
    image.radiance.reserve(size_t(width) * height);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) image.radiance.push_back({pixels[y][x].r, pixels[y][x].g, pixels[y][x].b});
    return image;
  } catch (const std::exception& e) {
    throw SceneError(path + ": not a readable EXR image (" + e.what() + ")");
  }
}

RawImage readHdrRgb(const std::string& path) {
  int width = 0, height = 0, channels = 0;
  float* data = stbi_loadf(path.c_str(), &width, &height, &channels, 3);
  if (!data) throw SceneError(path + ": not a readable Radiance .hdr image (" + stbi_failure_reason() + ")");
  RawImage image{uint32_t(width), uint32_t(height), {}};
  image.radiance.resize(size_t(width) * height);
  for (size_t i = 0; i < image.radiance.size(); ++i) image.radiance[i] = {data[3 * i], data[3 * i + 1], data[3 * i + 2]};
  stbi_image_free(data);
  return image;
}

// Normalises `values` in place into an inclusive cdf; returns their sum.
double toInclusiveCdf(float* values, size_t count) {
  double sum = 0;
  for (size_t i = 0; i < count; ++i) sum += values[i];
  double running = 0;
  for (size_t i = 0; i < count; ++i) {
    running += values[i];
    values[i] = sum > 0 ? float(running / sum) : float(i + 1) / float(count);
  }
  if (count) values[count - 1] = 1.0f;  // the shaders' search must always land on an entry
  return sum;
}

}  // namespace

Environment makeEnvironment(std::string source, uint32_t width, uint32_t height, std::vector<glm::vec3> radiance,
                            float strength, float rotationDegrees) {
  Environment env;
  env.source = std::move(source);
  env.width = width;
  env.height = height;
  env.strength = strength;
  env.rotationDegrees = rotationDegrees;
  env.rotationRadians = float(rotationDegrees * M_PI / 180);
  env.texels.resize(size_t(width) * height);
  env.columnCdf.resize(env.texels.size());
  env.rowCdf.resize(height);
  std::vector<double> weight(env.texels.size());
  double total = 0;
  const double texelSolidAngle = 2 * M_PI * M_PI / (double(width) * height);  // times sin(theta)
  for (uint32_t y = 0; y < height; ++y) {
    const double sinTheta = std::sin(M_PI * (y + 0.5) / height);
    for (uint32_t x = 0; x < width; ++x) {
      const size_t i = size_t(y) * width + x;
      const glm::vec3 L = radiance[i] * strength;
      weight[i] = luminance(L) * sinTheta;
      env.texels[i] = glm::vec4(L, 0);
      total += weight[i];
    }
  }
  env.luminanceIntegral = total * texelSolidAngle;  // each texel's weight is its share of the integral
  for (uint32_t y = 0; y < height; ++y) {
    float* row = &env.columnCdf[size_t(y) * width];
    for (uint32_t x = 0; x < width; ++x) row[x] = float(weight[size_t(y) * width + x]);
    env.rowCdf[y] = float(toInclusiveCdf(row, width));
  }
  toInclusiveCdf(env.rowCdf.data(), height);
  for (size_t i = 0; i < env.texels.size(); ++i) env.texels[i].w = total > 0 ? float(weight[i] / total) : 0.0f;
  return env;
}

std::string describeEnvironment(const Environment& env) {
  char text[64];
  snprintf(text, sizeof text, "strength %g, turned %g degrees about +Y", env.strength, env.rotationDegrees);
  const std::string size = std::to_string(env.width) + "x" + std::to_string(env.height);
  return env.source + (env.source.rfind("constant", 0) == 0 ? "" : " (" + size + ")") + ", " + text;
}

Environment loadEnvironment(const EnvironmentOptions& options) {
  if (!(options.strength >= 0) || !std::isfinite(options.strength))
    throw SceneError("--environment-strength must be finite and >= 0");
  if (options.color) {
    const glm::vec3 c = *options.color;
    char source[96];
    snprintf(source, sizeof source, "constant %g,%g,%g", c.x, c.y, c.z);
    // Rows, so that sampling follows sin(theta) and draws directions about uniformly over the sphere.
    const uint32_t rows = 32;
    return makeEnvironment(source, 1, rows, std::vector<glm::vec3>(rows, c), options.strength, options.rotationDegrees);
  }
  const std::string& path = *options.file;
  if (!std::filesystem::is_regular_file(path)) throw SceneError(path + ": no such environment image");
  const std::string ext = lowerExtension(path);
  RawImage image;
  if (ext == ".exr") image = readExrRgb(path);
  else if (ext == ".hdr") image = readHdrRgb(path);
  else throw SceneError(path + ": an environment image must be .exr or .hdr");
  if (image.width == 0 || image.height == 0) throw SceneError(path + ": the environment image is empty");
  for (size_t i = 0; i < image.radiance.size(); ++i) {
    const glm::vec3 c = image.radiance[i];
    if (!(std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z)) || c.x < 0 || c.y < 0 || c.z < 0)
      throw SceneError(path + ": texel (" + std::to_string(i % image.width) + ", " + std::to_string(i / image.width) +
                       ") is negative or not finite");
  }
  return makeEnvironment(path, image.width, image.height, std::move(image.radiance), options.strength,
                         options.rotationDegrees);
}

}  // namespace manylight
