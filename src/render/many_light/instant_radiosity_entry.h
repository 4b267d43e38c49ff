// The method-table functions that instant radiosity's methods (vpl, vsl) share: they differ only in
// how the options become settings.
#pragma once
#include "render/many_light/instant_radiosity.h"
#include "render/methods.h"

namespace manylight {

using InstantRadiositySettingsFn = InstantRadiositySettings (*)(const ParsedOptions&);

// MethodEntry::settings and MethodEntry::run for settings made by `toSettings`.
std::function<nlohmann::json(const ParsedOptions&)> instantRadiositySettingsJsonFn(InstantRadiositySettingsFn toSettings);
MethodRunner instantRadiosityRunner(InstantRadiositySettingsFn toSettings);

}  // namespace manylight
