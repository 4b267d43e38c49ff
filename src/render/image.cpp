#include "render/image.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <stb_image_write.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <stdexcept>

namespace manylight {
void writeThroughTemporary(const std::string& path, const std::function<void(const std::string&)>& write) {
  const std::string partial = path + ".partial-" + std::to_string(getpid());
  try {
    write(partial);
    std::filesystem::rename(partial, path);  // within one folder: the name is replaced at once
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    throw;
  }
}

void writeExr(const std::string& path, const Image& image, const std::map<std::string, std::string>& attributes,
              const std::map<std::string, Image>& layers) {
  try {
    Imf::Header header(int(image.width), int(image.height));
    Imf::FrameBuffer fb;
    auto addChannels = [&](const std::string& prefix, const Image& source) {
      if (source.width != image.width || source.height != image.height)
        throw std::runtime_error("layer '" + prefix + "' differs in size from the image");
      char* base = reinterpret_cast<char*>(const_cast<glm::vec4*>(source.pixels.data()));
      const size_t xStride = sizeof(glm::vec4), yStride = xStride * image.width;
      const char* names[] = {"R", "G", "B"};
      for (int c = 0; c < 3; ++c) {
        std::string name = prefix + names[c];
        header.channels().insert(name, Imf::Channel(Imf::FLOAT));
        fb.insert(name, Imf::Slice(Imf::FLOAT, base + 4 * c, xStride, yStride));
      }
    };
    addChannels("", image);
    for (const auto& [name, layer] : layers) addChannels(name + ".", layer);
    for (const auto& [key, value] : attributes) header.insert(key, Imf::StringAttribute(value));
    writeThroughTemporary(path, [&](const std::string& partial) {
      Imf::OutputFile file(partial.c_str(), header);
      file.setFrameBuffer(fb);
      file.writePixels(int(image.height));
    });
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot write EXR: " + e.what());
  }
}

Image readExr(const std::string& path, std::map<std::string, std::string>* attributes,
              std::map<std::string, Image>* layers) {
  try {
    Imf::InputFile file(path.c_str());
    Imath::Box2i window = file.header().dataWindow();
    const uint32_t width = uint32_t(window.max.x - window.min.x + 1), height = uint32_t(window.max.y - window.min.y + 1);
    Imf::FrameBuffer fb;
    auto addChannels = [&](const std::string& prefix, Image& target) {
      target = Image{width, height, std::vector<glm::vec4>(size_t(width) * height, glm::vec4(0, 0, 0, 1))};
      const size_t xStride = sizeof(glm::vec4), yStride = xStride * width;
      char* base = reinterpret_cast<char*>(target.pixels.data()) -
                   (ptrdiff_t(window.min.x) * xStride + ptrdiff_t(window.min.y) * yStride);
      const char* names[] = {"R", "G", "B"};
      for (int c = 0; c < 3; ++c) fb.insert(prefix + names[c], Imf::Slice(Imf::FLOAT, base + 4 * c, xStride, yStride));
    };
    Image image;
    addChannels("", image);
    if (layers) {
      const Imf::ChannelList& channels = file.header().channels();
      std::set<std::string> names;
      channels.layers(names);
      for (const std::string& name : names)
        if (channels.findChannel(name + ".R") && channels.findChannel(name + ".G") && channels.findChannel(name + ".B"))
          addChannels(name + ".", (*layers)[name]);
    }
    file.setFrameBuffer(fb);
    file.readPixels(window.min.y, window.max.y);
    if (attributes)
      for (auto it = file.header().begin(); it != file.header().end(); ++it)
        if (auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) (*attributes)[it.name()] = s->value();
    return image;
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot read EXR: " + e.what());
  }
}

float previewToneMap(float x) {
  constexpr float white = 4.0f;
  x = std::max(x, 0.0f);
  return std::min(1.0f, x * (1 + x / (white * white)) / (1 + x));
}

namespace {
float srgbEncode(float x) { return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1 / 2.4f) - 0.055f; }
}  // namespace

void writePng(const std::string& path, const Image& image, bool applyToneMap) {
  std::vector<uint8_t> rgb(size_t(image.width) * image.height * 3);
  for (size_t i = 0; i < image.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      float v = image.pixels[i][c];
      v = std::isfinite(v) ? v : 0;
      v = applyToneMap ? srgbEncode(previewToneMap(v)) : std::clamp(v, 0.0f, 1.0f);
      rgb[i * 3 + c] = uint8_t(std::lround(255 * v));
    }
  writeThroughTemporary(path, [&](const std::string& partial) {
    if (!stbi_write_png(partial.c_str(), int(image.width), int(image.height), 3, rgb.data(), int(image.width * 3)))
      throw std::runtime_error(path + ": cannot write PNG");
  });
}

double sumRgb(const std::vector<glm::vec4>& pixels) {
  double sum = 0;
  for (const auto& p : pixels) sum += double(p.x) + p.y + p.z;
  return sum;
}

Image blackImage(uint32_t width, uint32_t height) {
  return {width, height, std::vector<glm::vec4>(size_t(width) * height, glm::vec4(0))};
}

void addScaled(Image& sum, const Image& image, double weight) {
  if (image.width != sum.width || image.height != sum.height)
    throw std::logic_error("addScaled: images of different sizes");
  const float w = float(weight);
  for (size_t i = 0; i < sum.pixels.size(); ++i) sum.pixels[i] += w * image.pixels[i];
}

}  // namespace manylight
