// `manylight merge`: independent renders of one scene with the same settings and different seeds are
// independent estimates of the same image, so their mean, weighted by the samples per pixel each header
// records, is one estimate with their samples together (how a render farm spreads an image over many
// machines: N jobs with --seed 1..N, then merge). Inputs whose scene, method, settings (but the seeds and
// the sample count) or size differ, or that share a seed, are refused.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "render/image.h"

namespace manylight {

struct RenderFile {
  std::string path;
  Image image;
  std::map<std::string, std::string> attributes;  // the EXR header (manylight.*)
  std::map<std::string, Image> layers;            // the named parts of the image (compensation)
};

RenderFile readRenderFile(const std::string& path);

// The weighted mean of the images and of each layer, with a header that records the sum of the samples and of the render times, every
// input's seed and their count. UsageError naming the file and what differs from the first input.
RenderFile mergeRenders(const std::vector<RenderFile>& inputs);

}  // namespace manylight
