#include "render/cli_options.h"

#include <cmath>
#include <sstream>

namespace manylight {

std::string ParsedOptions::text(const std::string& name) const {
  if (auto it = values_.find(name); it != values_.end()) return it->second;
  auto d = defaults_.find(name);
  return d == defaults_.end() ? "" : d->second;
}

uint32_t ParsedOptions::integer(const std::string& name, uint32_t lo, uint32_t hi) const {
  std::string value = text(name);
  std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  size_t used = 0;
  unsigned long long parsed = 0;
  try {
    if (value.empty() || value[0] == '-') throw std::invalid_argument("sign");
    parsed = std::stoull(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != value.size())
    throw UsageError(name + ": expected an integer in " + range + ", got '" + value + "'");
  if (parsed < lo || parsed > hi) throw UsageError(name + ": " + value + " is outside " + range);
  return uint32_t(parsed);
}

double ParsedOptions::number(const std::string& name, double lo, double hi) const {
  std::string value = text(name);
  std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  size_t used = 0;
  double parsed = 0;
  try {
    parsed = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != value.size() || !std::isfinite(parsed))
    throw UsageError(name + ": expected a number in " + range + ", got '" + value + "'");
  if (parsed < lo || parsed > hi) throw UsageError(name + ": " + value + " is outside " + range);
  return parsed;
}

std::string ParsedOptions::choice(const std::string& name, const std::vector<std::string>& choices) const {
  std::string value = text(name), list;
  for (const auto& c : choices) {
    if (c == value) return value;
    list += (list.empty() ? "" : ", ") + c;
  }
  throw UsageError(name + ": unknown value '" + value + "' (choose from: " + list + ")");
}

ParsedOptions parseOptions(const std::vector<OptionSpec>& specs, int argc, char** argv, int first) {
  ParsedOptions parsed;
  for (const auto& s : specs)
    if (!s.defaultValue.empty()) parsed.defaults_[s.name] = s.defaultValue;
  for (int i = first; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.size() < 2 || arg[0] != '-') {
      parsed.positional.push_back(arg);
      continue;
    }
    std::string value;
    bool inlineValue = false;
    if (auto eq = arg.find('='); eq != std::string::npos && arg.rfind("--", 0) == 0) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      inlineValue = true;
    }
    const OptionSpec* spec = nullptr;
    for (const auto& s : specs)
      if (s.name == arg || (!s.shortName.empty() && s.shortName == arg)) spec = &s;
    if (!spec) throw UsageError("unknown option " + arg + " (see --help)");
    if (spec->valueName.empty()) {
      if (inlineValue) throw UsageError(spec->name + " takes no value");
      parsed.values_[spec->name] = "1";
      continue;
    }
    if (!inlineValue) {
      if (i + 1 >= argc) throw UsageError(spec->name + " needs a value (" + spec->valueName + ")");
      value = argv[++i];
    }
    if (parsed.values_.count(spec->name)) throw UsageError(spec->name + " given twice");
    parsed.values_[spec->name] = value;
  }
  return parsed;
}

std::string formatHelp(const std::vector<OptionSpec>& specs) {
  std::ostringstream out;
  for (const auto& s : specs) {
    std::string left = "  " + (s.shortName.empty() ? "" : s.shortName + ", ") + s.name +
                       (s.valueName.empty() ? "" : " " + s.valueName);
    out << left << std::string(left.size() < 30 ? 30 - left.size() : 1, ' ') << s.help;
    if (!s.defaultValue.empty()) out << " (default: " << s.defaultValue << ")";
    out << "\n";
  }
  return out.str();
}

}  // namespace manylight
