#include "eval/merge.h"

#include <nlohmann/json.hpp>
#include <algorithm>
#include <set>

#include "render/options.h"
#include "eval/reference.h"

namespace manylight {
namespace {

// What must agree between the inputs: the settings without what differs from one independent render
// to the next (the seeds; the sample and iteration counts, which make each input's weight, and differ
// between progressive renders under a time budget; a reference's trial figures; and the automatic plan's
// exact options, which its timing pilot may round differently), and the window of the frame each holds.
nlohmann::json comparableSettings(const RenderFile& file) {
  auto it = file.attributes.find("manylight.settings");
  if (it == file.attributes.end()) throw UsageError(file.path + ": no manylight.settings in its header: not a manylight render");
  nlohmann::json settings = nlohmann::json::parse(it->second, nullptr, false);
  if (settings.is_discarded() || !settings.is_object())
    throw UsageError(file.path + ": manylight.settings in its header is not a JSON object");
  for (const char* varying : {"seed", "choice_seed", "spp", "iterations", "candidates", "auto", "crop"}) settings.erase(varying);
  return settings;
}

std::string attribute(const RenderFile& file, const std::string& name) {
  auto it = file.attributes.find(name);
  return it == file.attributes.end() ? "" : it->second;
}

uint64_t samplesOf(const RenderFile& file) {
  const std::string spp = attribute(file, "manylight.spp");
  try {
    size_t used = 0;
    const unsigned long long n = std::stoull(spp, &used);
    if (used == spp.size() && n > 0) return n;
  } catch (const std::exception&) {
  }
  throw UsageError(file.path + ": manylight.spp '" + spp + "' in its header is not a positive sample count");
}

std::string seedOf(const RenderFile& file) {
  nlohmann::json settings = nlohmann::json::parse(attribute(file, "manylight.settings"), nullptr, false);
  return settings.is_object() && settings.contains("seed") ? settings["seed"].dump() : "";
}

// The frame a render is of (its settings' width and height) and the window of it its image holds.
struct Placement {
  uint32_t frameWidth = 0, frameHeight = 0, x0 = 0, y0 = 0;
};

uint32_t settingsCount(const RenderFile& file, const nlohmann::json& settings, const char* key) {
  if (!settings.contains(key) || !settings[key].is_number_unsigned())
    throw UsageError(file.path + ": manylight.settings has no " + key + ": not a manylight render");
  return settings[key].get<uint32_t>();
}

Placement placementOf(const RenderFile& file) {
  const nlohmann::json settings = nlohmann::json::parse(attribute(file, "manylight.settings"), nullptr, false);
  Placement p{settingsCount(file, settings, "width"), settingsCount(file, settings, "height")};
  uint32_t x1 = p.frameWidth, y1 = p.frameHeight;
  if (settings.contains("crop") && !settings["crop"].is_null()) {
    const nlohmann::json& crop = settings["crop"];
    if (!crop.is_array() || crop.size() != 4 || !std::all_of(crop.begin(), crop.end(), [](auto& v) { return v.is_number_unsigned(); }))
      throw UsageError(file.path + ": manylight.settings has a crop " + crop.dump() + " that is not X0,Y0,X1,Y1");
    p.x0 = crop[0];
    p.y0 = crop[1];
    x1 = crop[2];
    y1 = crop[3];
  }
  if (x1 > p.frameWidth || y1 > p.frameHeight || x1 <= p.x0 || y1 <= p.y0 || file.image.width != x1 - p.x0 ||
      file.image.height != y1 - p.y0)
    throw UsageError(file.path + ": its image is " + std::to_string(file.image.width) + "x" +
                     std::to_string(file.image.height) + ", not the window its header names of its " +
                     std::to_string(p.frameWidth) + "x" + std::to_string(p.frameHeight) + " frame: a damaged render");
  return p;
}

// fn(index in the input's image, index in the frame) for every pixel of the input's window.
template <class Fn>
void forEachWindowPixel(const RenderFile& input, const Placement& p, uint32_t frameWidth, Fn&& fn) {
  for (uint32_t y = 0; y < input.image.height; ++y)
    for (uint32_t x = 0; x < input.image.width; ++x)
      fn(size_t(y) * input.image.width + x, size_t(p.y0 + y) * frameWidth + p.x0 + x);
}

std::string pixelName(uint32_t x, uint32_t y) { return "pixel " + std::to_string(x) + "," + std::to_string(y); }

void checkAgrees(const RenderFile& first, const Placement& a, const RenderFile& other, const Placement& b) {
  auto refuse = [&](const std::string& what) {
    throw UsageError("merge: " + other.path + " " + what + " " + first.path + ": not estimates of the same image");
  };
  if (a.frameWidth != b.frameWidth || a.frameHeight != b.frameHeight)
    refuse("is of a " + std::to_string(b.frameWidth) + "x" + std::to_string(b.frameHeight) + " frame, not the size of");
  for (const char* name : {"manylight.scene", "manylight.method"})
    if (attribute(other, name) != attribute(first, name))
      refuse(std::string("has ") + name + " '" + attribute(other, name) + "', not that of");
  for (const auto& [name, layer] : first.layers)
    if (!other.layers.count(name)) refuse("has no layer '" + name + "', unlike");
  for (const auto& [name, layer] : other.layers)
    if (!first.layers.count(name)) refuse("has a layer '" + name + "', unlike");
  const nlohmann::json sa = comparableSettings(first), sb = comparableSettings(other);
  if (sa != sb) {
    for (auto it = sa.begin(); it != sa.end(); ++it)
      if (!sb.contains(it.key()) || sb[it.key()] != it.value())
        refuse("has " + it.key() + " " + (sb.contains(it.key()) ? sb[it.key()].dump() : "unset") + ", not the " +
               it.value().dump() + " of");
    refuse("has settings other than those of");
  }
}

// Which input covers each frame pixel, per seed: every seed's inputs must tile the frame, each pixel
// once, so that every pixel of the merge is the mean of the same independent renders.
class Coverage {
 public:
  Coverage(uint32_t width, uint32_t height) : width_(width), height_(height) {}

  void add(const RenderFile& input, const Placement& p, size_t index, const std::string& seed,
           const std::vector<RenderFile>& inputs) {
    std::vector<int64_t>& owner = owners_.try_emplace(seed, std::vector<int64_t>(size_t(width_) * height_, -1)).first->second;
    if (std::find(seedOrder_.begin(), seedOrder_.end(), seed) == seedOrder_.end()) seedOrder_.push_back(seed);
    for (uint32_t y = p.y0; y < p.y0 + input.image.height; ++y)
      for (uint32_t x = p.x0; x < p.x0 + input.image.width; ++x) {
        int64_t& o = owner[size_t(y) * width_ + x];
        if (o >= 0)
          throw UsageError("merge: " + input.path + " has seed " + seed + " at " + pixelName(x, y) + ", as an earlier input (" +
                           inputs[size_t(o)].path + "): not independent");
        o = int64_t(index);
      }
  }

  // UsageError naming a seed's uncovered pixels: the box around them and the first of them.
  void checkComplete() const {
    for (const std::string& seed : seedOrder_) {
      const std::vector<int64_t>& owner = owners_.at(seed);
      uint64_t missing = 0;
      uint32_t x0 = width_, y0 = height_, x1 = 0, y1 = 0, firstX = 0, firstY = 0;
      for (uint32_t y = 0; y < height_; ++y)
        for (uint32_t x = 0; x < width_; ++x)
          if (owner[size_t(y) * width_ + x] < 0) {
            if (missing++ == 0) firstX = x, firstY = y;
            x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x + 1), y1 = std::max(y1, y + 1);
          }
      if (missing)
        throw UsageError("merge: the renders of seed " + seed + " leave " + std::to_string(missing) + " of the frame's pixels uncovered, within --crop " +
                         std::to_string(x0) + "," + std::to_string(y0) + "," + std::to_string(x1) + "," + std::to_string(y1) +
                         " (the first: " + pixelName(firstX, firstY) + "): a part is missing");
    }
  }

  const std::vector<std::string>& seeds() const { return seedOrder_; }

 private:
  uint32_t width_, height_;
  std::map<std::string, std::vector<int64_t>> owners_;  // per seed: the input covering each pixel, -1 for none
  std::vector<std::string> seedOrder_;
};

}  // namespace

RenderFile readRenderFile(const std::string& path) {
  RenderFile file;
  file.path = path;
  file.image = readExr(path, &file.attributes, &file.layers);
  return file;
}

RenderFile mergeRenders(const std::vector<RenderFile>& inputs) {
  if (inputs.size() < 2) throw UsageError("merge takes at least two renders");
  const RenderFile& first = inputs.front();
  const Placement frame = placementOf(first);
  const uint32_t width = frame.frameWidth, height = frame.frameHeight;
  const size_t pixels = size_t(width) * height;
  Coverage coverage(width, height);
  std::vector<uint64_t> inputSamples;
  std::vector<Placement> placements;
  std::vector<uint64_t> pixelSamples(pixels, 0);  // the samples of every input covering the pixel
  double renderMs = 0;
  for (size_t i = 0; i < inputs.size(); ++i) {
    const RenderFile& input = inputs[i];
    placements.push_back(i == 0 ? frame : placementOf(input));
    checkAgrees(first, frame, input, placements.back());
    coverage.add(input, placements.back(), i, seedOf(input), inputs);
    inputSamples.push_back(samplesOf(input));
    renderMs += std::atof(attribute(input, "manylight.renderTimeMs").c_str());
    forEachWindowPixel(input, placements.back(), width, [&](size_t, size_t framePixel) { pixelSamples[framePixel] += inputSamples.back(); });
  }
  coverage.checkComplete();

  // Each pixel the mean of the inputs covering it, weighted by their samples. Their relMSE estimates
  // (each the mean over its window's pixels) combine as for independent estimates, sum w^2 e per pixel,
  // averaged over the frame.
  RenderFile merged;
  merged.path = "merged";
  merged.image = blackImage(width, height);
  for (const auto& [name, layer] : first.layers) merged.layers[name] = blackImage(width, height);
  double estimate = 0;
  bool estimated = true;
  for (size_t i = 0; i < inputs.size(); ++i) {
    const std::optional<double> own = estimatedRelMseOf(inputs[i].attributes);
    estimated = estimated && own;
    forEachWindowPixel(inputs[i], placements[i], width, [&](size_t imagePixel, size_t framePixel) {
      const double w = double(inputSamples[i]) / double(pixelSamples[framePixel]);
      merged.image.pixels[framePixel] += glm::vec4(w * glm::dvec4(inputs[i].image.pixels[imagePixel]));
      for (auto& [name, layer] : merged.layers)
        layer.pixels[framePixel] += glm::vec4(w * glm::dvec4(inputs[i].layers.at(name).pixels[imagePixel]));
      estimate += w * w * own.value_or(0) / double(pixels);
    });
  }
  const auto [fewest, most] = std::minmax_element(pixelSamples.begin(), pixelSamples.end());
  nlohmann::json seedList = nlohmann::json::array();
  for (const std::string& seed : coverage.seeds()) seedList.push_back(nlohmann::json::parse(seed.empty() ? "null" : seed));
  nlohmann::json settings = nlohmann::json::parse(attribute(first, "manylight.settings"));
  settings["seed"] = seedList;
  settings["crop"] = nullptr;  // the merge is the whole frame
  if (settings.contains("spp")) settings["spp"] = *fewest;
  merged.attributes = first.attributes;
  // Where windows under a time budget ran other sample counts, pixels carry from the fewest to the most.
  merged.attributes["manylight.spp"] = std::to_string(*fewest);
  if (*most != *fewest) merged.attributes["manylight.sppMost"] = std::to_string(*most);
  merged.attributes["manylight.renderTimeMs"] = std::to_string(renderMs);
  merged.attributes["manylight.merged"] = std::to_string(inputs.size());
  merged.attributes["manylight.settings"] = settings.dump();
  if (estimated) {
    merged.attributes[kEstimatedRelMseAttribute] = formatEstimatedRelMse(estimate);
  } else {
    merged.attributes.erase(kEstimatedRelMseAttribute);
  }
  return merged;
}

}  // namespace manylight
