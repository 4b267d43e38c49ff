// FLIP (Andersson, Nilsson, Akenine-Möller, Oskarsson, Åström & Fairchild 2020, "FLIP: A Difference
// Evaluator for Alternating Images", the LDR variant): the difference a viewer sees when flipping between
// two images on a monitor, per pixel in [0, 1]. Both of manylight's HDR images are first tone-mapped as
// the PNG preview is (previewToneMap: linear display values in [0, 1]), so FLIP judges the previews.
//
// A colour term and a feature term. Colour: both images in the opponent space YCxCz, each channel
// filtered by its contrast sensitivity (sums of Gaussians over visual degrees), back to clamped linear
// RGB, then Hunt-adjusted L*a*b* (a, b scaled by L / 100) and the HyAB distance (|dL| + |dab|), raised to
// 0.7 and mapped to [0, 1] against the distance between green and blue (linear up to 0.4 of it, to 0.95;
// the rest compressed above). Features: edges and points of the lightness, found by the first and second
// derivatives of a Gaussian of 0.5 x 0.082 degrees; their largest difference over sqrt 2, square-rooted.
// A pixel's FLIP is colour^(1 - feature): a difference at an edge or a point counts more.
#pragma once
#include <vector>

#include "render/image.h"

namespace manylight {

// Pixels per degree of a 3840-pixel-wide, 0.7-m-wide monitor seen from 0.7 m: the paper's default.
constexpr double kFlipPixelsPerDegree = 0.7 * 3840 / 0.7 * 3.14159265358979323846 / 180;

struct FlipMaps {
  std::vector<float> color;    // the colour term, [0, 1]
  std::vector<float> feature;  // the feature term, [0, 1]
  std::vector<float> flip;     // color^(1 - feature)
  double mean() const;
};

// Throws std::runtime_error when the sizes differ.
FlipMaps flipMaps(const Image& test, const Image& reference, double pixelsPerDegree = kFlipPixelsPerDegree);

}  // namespace manylight
