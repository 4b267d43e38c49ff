#include "eval/merge.h"

#include <nlohmann/json.hpp>
#include <set>

#include "render/options.h"
#include "eval/reference.h"

namespace manylight {
namespace {

// What must agree between the inputs: the settings without what differs from one independent render
// to the next (the seeds; the sample and iteration counts, which make each input's weight, and differ
// between progressive renders under a time budget; a reference's trial figures; and the automatic plan's
// exact options, which its timing pilot may round differently).
nlohmann::json comparableSettings(const RenderFile& file) {
  auto it = file.attributes.find("manylight.settings");
  if (it == file.attributes.end()) throw UsageError(file.path + ": no manylight.settings in its header: not a manylight render");
  nlohmann::json settings = nlohmann::json::parse(it->second, nullptr, false);
  if (settings.is_discarded() || !settings.is_object())
    throw UsageError(file.path + ": manylight.settings in its header is not a JSON object");
  for (const char* varying : {"seed", "choice_seed", "spp", "iterations", "candidates", "auto"}) settings.erase(varying);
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

void checkAgrees(const RenderFile& first, const RenderFile& other) {
  auto refuse = [&](const std::string& what) {
    throw UsageError("merge: " + other.path + " " + what + " " + first.path + ": not estimates of the same image");
  };
  if (other.image.width != first.image.width || other.image.height != first.image.height)
    refuse("is " + std::to_string(other.image.width) + "x" + std::to_string(other.image.height) + ", not the size of");
  for (const char* name : {"manylight.scene", "manylight.method"})
    if (attribute(other, name) != attribute(first, name))
      refuse(std::string("has ") + name + " '" + attribute(other, name) + "', not that of");
  for (const auto& [name, layer] : first.layers)
    if (!other.layers.count(name)) refuse("has no layer '" + name + "', unlike");
  for (const auto& [name, layer] : other.layers)
    if (!first.layers.count(name)) refuse("has a layer '" + name + "', unlike");
  const nlohmann::json a = comparableSettings(first), b = comparableSettings(other);
  if (a != b) {
    for (auto it = a.begin(); it != a.end(); ++it)
      if (!b.contains(it.key()) || b[it.key()] != it.value())
        refuse("has " + it.key() + " " + (b.contains(it.key()) ? b[it.key()].dump() : "unset") + ", not the " +
               it.value().dump() + " of");
    refuse("has settings other than those of");
  }
}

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
  std::set<std::string> seeds;
  std::vector<uint64_t> inputSamples;
  uint64_t samples = 0;
  double renderMs = 0;
  nlohmann::json seedList = nlohmann::json::array();
  for (const RenderFile& input : inputs) {
    checkAgrees(first, input);
    const std::string seed = seedOf(input);
    if (!seeds.insert(seed).second)
      throw UsageError("merge: " + input.path + " has seed " + seed + ", as an earlier input: not independent");
    seedList.push_back(nlohmann::json::parse(seed.empty() ? "null" : seed));
    inputSamples.push_back(samplesOf(input));
    samples += inputSamples.back();
    renderMs += std::atof(attribute(input, "manylight.renderTimeMs").c_str());
  }
  RenderFile merged;
  merged.path = "merged";
  merged.image = blackImage(first.image.width, first.image.height);
  for (const auto& [name, layer] : first.layers) merged.layers[name] = blackImage(layer.width, layer.height);
  for (size_t i = 0; i < inputs.size(); ++i) {
    const double weight = double(inputSamples[i]) / double(samples);
    addScaled(merged.image, inputs[i].image, weight);
    for (auto& [name, layer] : merged.layers) addScaled(layer, inputs[i].layers.at(name), weight);
  }
  nlohmann::json settings = nlohmann::json::parse(attribute(first, "manylight.settings"));
  settings["seed"] = seedList;
  if (settings.contains("spp")) settings["spp"] = samples;
  merged.attributes = first.attributes;
  merged.attributes["manylight.spp"] = std::to_string(samples);
  merged.attributes["manylight.renderTimeMs"] = std::to_string(renderMs);
  merged.attributes["manylight.merged"] = std::to_string(inputs.size());
  merged.attributes["manylight.settings"] = settings.dump();
  // Independent estimates weighted by w_i: the mean's variance is the sum of w_i^2 times theirs.
  double estimate = 0;
  bool estimated = true;
  for (size_t i = 0; i < inputs.size(); ++i) {
    const std::optional<double> own = estimatedRelMseOf(inputs[i].attributes);
    const double w = double(inputSamples[i]) / double(samples);
    estimated = estimated && own;
    estimate += w * w * own.value_or(0);
  }
  if (estimated) {
    merged.attributes[kEstimatedRelMseAttribute] = formatEstimatedRelMse(estimate);
  } else {
    merged.attributes.erase(kEstimatedRelMseAttribute);
  }
  return merged;
}

}  // namespace manylight
