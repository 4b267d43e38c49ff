#include "render/settings/render_settings.h"

#include <algorithm>
#include <stdexcept>

#include "render/many_light/presets.h"

namespace manylight {

const std::vector<MethodName>& methodNames() {
  static const std::vector<MethodName> names = {
      {Method::Auto, "auto", "the scene's analysis and a pilot choose the method and its settings, printed with their reasons"},
      {Method::PathTracer, "pt", "reference path tracer"},
      {Method::Vpl, "vpl", "instant radiosity with clamping (many-light preset: point lights, every light)"},
      {Method::Vsl, "vsl", "virtual spherical lights, Hasan et al. 2009 (many-light preset: --light-model vsl)"},
      {Method::RowColumn, "mrcs",
       "matrix row-column sampling, Hasan et al. 2007 (many-light preset: --light-selection row-column)"},
      {Method::Lightcuts, "lightcuts",
       "lightcuts, Walter et al. 2005: each pixel's cut of a light tree (many-light preset: --light-selection lightcuts)"},
      {Method::StochasticLightcuts, "stochastic-lightcuts",
       "stochastic lightcuts, Yuksel 2019: a light drawn in each cluster of a pixel's cut, unbiased (many-light preset: "
       "--light-selection stochastic-lightcuts)"},
  };
  return names;
}

const char* methodName(Method method) {
  for (const MethodName& m : methodNames())
    if (m.method == method) return m.name;
  throw std::logic_error("a method without a name");
}

bool isManyLight(Method method) {
  return method == Method::Vpl || method == Method::Vsl || method == Method::RowColumn || method == Method::Lightcuts ||
         method == Method::StochasticLightcuts;
}

const OptionTable<AutoPlanSettings>& AutoPlanSettings::options() {
  static const OptionTable<AutoPlanSettings> table = {
      integerOption("--pilot-lights", &AutoPlanSettings::pilotLights, 0, 1u << 20, "N",
                    "light-path vertices of the pilot (and VPLs of its clamping image); 0 = decide from the scene file alone"),
      numberOption("--compensation-share", &AutoPlanSettings::compensationShare, 0, 1, "S",
                   "compensate clamped VPLs when the pilot says clamping removes more than this share of the energy"),
  };
  return table;
}

namespace {

void applyPreset(Method method, RenderSettings& s) {
  s.method = method;
  switch (method) {
    case Method::Vpl: applyPreset(ManyLightPreset::Vpl, s.manyLight); break;
    case Method::Vsl: applyPreset(ManyLightPreset::Vsl, s.manyLight); break;
    case Method::RowColumn: applyPreset(ManyLightPreset::RowColumn, s.manyLight); break;
    case Method::Lightcuts: applyPreset(ManyLightPreset::Lightcuts, s.manyLight); break;
    case Method::StochasticLightcuts: applyPreset(ManyLightPreset::StochasticLightcuts, s.manyLight); break;
    case Method::Auto:
    case Method::PathTracer: break;
  }
}

// --method: first in the table, so that its preset is set before any other option given (options.h).
Option<RenderSettings> methodOption() {
  std::vector<std::string> names;
  std::string help;
  for (const MethodName& m : methodNames()) {
    names.push_back(m.name);
    help += std::string(help.empty() ? "" : "; ") + m.name + ": " + m.summary;
  }
  Option<RenderSettings> o{RenderSettings::kMethodOption, "NAME", help, RenderSettings::kMethodGroup};
  o.parse = [names](RenderSettings& s, const std::string& text) {
    for (const MethodName& m : methodNames())
      if (text == m.name) return applyPreset(m.method, s);
    option_detail::unknownChoice(RenderSettings::kMethodOption, text, names);
  };
  o.format = [](const RenderSettings& s) -> std::optional<std::string> { return methodName(s.method); };
  o.json = [](const RenderSettings& s) { return nlohmann::json(methodName(s.method)); };
  return o;
}

}  // namespace

const OptionTable<RenderSettings>& RenderSettings::options() {
  static const OptionTable<RenderSettings> table = [] {
    OptionTable<RenderSettings> all = {methodOption()};
    append(all, lift(&RenderSettings::frame, FrameSettings::options()));
    append(all, lift(&RenderSettings::progressive, ProgressiveSettings::options()));
    append(all, lift(&RenderSettings::pathTracer, PathTracerSettings::options()));
    append(all, lift(&RenderSettings::manyLight, ManyLightSettings::options()));
    append(all, lift(&RenderSettings::autoPlan, AutoPlanSettings::options()));
    append(all, lift(&RenderSettings::shaders, ShaderSettings::options()));
    return all;
  }();
  return table;
}

RenderSettings presetSettings(Method method) {
  RenderSettings s;
  applyPreset(method, s);
  return s;
}

RenderSettings parseRenderSettings(const ArgumentList& args, const RenderSettings& defaults) {
  RenderSettings s = defaults;
  applyArguments(RenderSettings::options(), args, s);
  recordGivenOptions(args, s);
  return s;
}

void recordGivenOptions(const ArgumentList& args, RenderSettings& settings) {
  settings.given.clear();
  for (const Option<RenderSettings>& o : RenderSettings::options())
    if (args.has(o.name)) settings.given.insert(o.name);
}

RenderSettings parseRenderSettings(const std::string& args) {
  const OptionTable<RenderSettings>& table = RenderSettings::options();
  ArgumentList list = splitArguments(table, option_detail::splitWords(args));
  if (!list.positional.empty()) throw UsageError("unexpected '" + list.positional.front() + "' among render options");
  return parseRenderSettings(list);
}

GroupsRead groupsEveryMethodReads() {
  return {RenderSettings::kMethodGroup, FrameSettings::kGroup, ProgressiveSettings::kGroup, ShaderSettings::kGroup};
}

namespace {

std::vector<std::string> groupList(const GroupsRead& read) { return {read.begin(), read.end()}; }

}  // namespace

std::string formatRenderArguments(const RenderSettings& settings, const GroupsRead& read) {
  const OptionTable<RenderSettings>& table = RenderSettings::options();
  OptionTable<RenderSettings> rest(table.begin() + 1, table.end());  // all but --method, always written
  const RenderSettings preset = presetSettings(settings.method);
  const std::string others = formatArguments(rest, settings, &preset, groupList(read));
  return std::string(RenderSettings::kMethodOption) + " " + methodName(settings.method) + (others.empty() ? "" : " " + others);
}

nlohmann::json renderSettingsJson(const RenderSettings& settings, const GroupsRead& read) {
  return settingsJson(RenderSettings::options(), settings, groupList(read));
}

std::vector<std::string> unusedOptionWarnings(const RenderSettings& settings, const GroupsRead& read,
                                              const std::string& what) {
  std::vector<std::string> warnings;
  for (const Option<RenderSettings>& o : RenderSettings::options())
    if (settings.given.count(o.name) && !read.count(o.group))
      warnings.push_back(o.name + " does not apply to " + what + "; ignored");
  return warnings;
}

}  // namespace manylight
