// --method vsl: instant radiosity with virtual spherical lights (Hasan, Krivanek, Walter & Bala 2009), and
// the options that turn any many-light method's point lights into spheres (mrcs --light-model vsl).
#pragma once
#include "render/many_light/instant_radiosity.h"

namespace manylight {

// --vsl-k and --vsl-samples into `settings`, with spherical lights on and compensation off. Clamping stays
// off unless --clamp is given: the spheres remove the spikes clamping was for (README, "virtual spherical
// lights").
void applySphericalLightOptions(const ParsedOptions& options, InstantRadiositySettings& settings);

}  // namespace manylight
