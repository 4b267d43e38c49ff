// Linear RGBA float images and their files: OpenEXR (float32, with metadata) and an sRGB PNG preview.
#pragma once
#include <glm/glm.hpp>

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace manylight {

struct Image {
  uint32_t width = 0;
  uint32_t height = 0;
  std::vector<glm::vec4> pixels;  // row-major, top row first, linear radiometric RGB
};

// Writes a file as write(a temporary name beside `path`), renamed to `path` once whole: a process
// killed while writing (a farm's cancelled task) leaves no part-written file at its output path. Every
// file the program writes goes through it.
void writeThroughTemporary(const std::string& path, const std::function<void(const std::string&)>& write);

// Header attributes are written as EXR string attributes (e.g. "manylight.method"). Each layer of the
// same size is written as the channels NAME.R, NAME.G, NAME.B beside R, G, B.
void writeExr(const std::string& path, const Image& image, const std::map<std::string, std::string>& attributes,
              const std::map<std::string, Image>& layers = {});
// `layers`, when given, receives every NAME whose NAME.R, NAME.G and NAME.B channels the file has.
Image readExr(const std::string& path, std::map<std::string, std::string>* attributes = nullptr,
              std::map<std::string, Image>* layers = nullptr);

// The preview's tone map: a linear value to a linear display value in [0, 1], extended Reinhard per
// channel with white point 4 (values >= 4 map to 1).
float previewToneMap(float x);

// Tone map for the preview: previewToneMap, then the sRGB transfer function. The EXR holds the real values. toneMap = false writes [0, 1] values
// as they are (false-colour images).
void writePng(const std::string& path, const Image& image, bool toneMap = true);

// The sum of r + g + b over the pixels, in double: an image's (or a per-pixel buffer's) energy.
double sumRgb(const std::vector<glm::vec4>& pixels);

// Weighted sums of images of one size (progressive iterations, merged renders): start from
// blackImage(width, height), add each image times its weight.
Image blackImage(uint32_t width, uint32_t height);
void addScaled(Image& sum, const Image& image, double weight = 1);

}  // namespace manylight
