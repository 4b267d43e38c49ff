#include "render/many_light/presets.h"

namespace manylight {

void applyPreset(ManyLightPreset preset, ManyLightSettings& settings) {
  switch (preset) {
    case ManyLightPreset::Vpl: break;  // the settings' own defaults
    case ManyLightPreset::Vsl: settings.model.model = LightModel::Spheres; break;
    case ManyLightPreset::RowColumn: settings.selection.selection = LightSelection::RowColumn; break;
    case ManyLightPreset::Lightcuts: settings.selection.selection = LightSelection::Lightcuts; break;
    case ManyLightPreset::StochasticLightcuts: settings.selection.selection = LightSelection::StochasticLightcuts; break;
  }
}

}  // namespace manylight
