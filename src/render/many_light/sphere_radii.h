// Virtual spherical lights' radii (Hasan et al. 2009): each light's sphere reaches its k-th nearest
// light, so spheres overlap their neighbours (no holes between them) and shrink as the light count grows
// (the blur converges). Found on the host with the k-d tree of nearest_lights.h over the whole resident
// light set, and written into the lights' records.
#pragma once
#include "render/many_light/light_set.h"

namespace manylight {

struct SphereRadiiStats {
  double milliseconds = 0;     // download, k-d tree, upload: all of it
  double medianRadius = 0;     // in scene units
  double medianRadiusRelative = 0;  // over the scene's bounding-box diagonal
};

// Every light of a resident light set gets radius = the distance to its k-th nearest other light.
SphereRadiiStats assignSphereRadii(StageContext& stage, LightSet& lights, uint32_t k);

}  // namespace manylight
