// `manylight merge`: independent renders of one scene with the same settings and different seeds are
// independent estimates of the same image, so their mean, weighted by the samples per pixel each header
// records, is one estimate with their samples together (how a render farm spreads an image over many
// machines: N jobs with --seed 1..N, then merge). Renders of windows of the frame (--crop) are placed
// where they belong: the renders of each seed must tile the frame, every pixel once. Inputs whose scene,
// method, settings (but the seeds, the sample count and the window) or frame differ, that share a seed
// at a pixel, or whose seeds leave a pixel uncovered, are refused, naming the file or the pixels.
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

// The weighted mean of the images and of each layer over the whole frame, with a header that records
// the samples a pixel carries (the fewest, and manylight.sppMost where windows ran other counts), the
// sum of the render times, every seed and the count of inputs. UsageError naming the file and what
// differs from the first input, or the pixels a seed leaves uncovered.
RenderFile mergeRenders(const std::vector<RenderFile>& inputs);

}  // namespace manylight
