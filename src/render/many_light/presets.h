// The many-light methods as presets of the pipeline's settings: vpl (point lights, every light, clamped
// automatically), vsl (spherical lights, unclamped), mrcs (point lights, row-column sampling), lightcuts
// (point lights, a cut of the light tree per pixel), stochastic-lightcuts (a light drawn in each of its
// clusters). Options
// given override a preset field by field: `--method mrcs --light-model vsl` clusters spherical lights.
#pragma once
#include "render/many_light/settings.h"

namespace manylight {

enum class ManyLightPreset { Vpl, Vsl, RowColumn, Lightcuts, StochasticLightcuts };

void applyPreset(ManyLightPreset preset, ManyLightSettings& settings);

}  // namespace manylight
