// Typed options. A settings struct declares each of its options once: its name, the field it sets, the
// field's range or choices, and its help; its default is the field's initialiser. That one declaration
// parses the command line, writes `--help`, the settings JSON and a canonical argument string, so that
// what the program prints is what it runs. Nothing reads an option by its name anywhere else.
//
// A group is a settings struct with `static constexpr const char* kGroup` (its heading in --help and its
// name when a method reads it: settings_view.h). Its options are declared on the struct and lifted into
// the struct that holds it (lift), so one table covers a whole command.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <glm/glm.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <string>
#include <utility>
#include <vector>

namespace manylight {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

template <class S>
struct Option {
  std::string name;       // "--lights"
  std::string valueName;  // "N"; empty for a flag
  std::string help;
  std::string group;      // the kGroup of the struct that declares it
  std::string shortName;  // "-o"
  // Sets the field from its text: a UsageError naming the option for a bad value (never clamped).
  std::function<void(S&, const std::string&)> parse;
  // The field as parse reads it; nullopt where it is unset (an optional field) or off (a flag).
  std::function<std::optional<std::string>(const S&)> format;
  // The field in the settings JSON.
  std::function<nlohmann::json(const S&)> json;

  bool isFlag() const { return valueName.empty(); }
  // "--near-mirrors" -> "near_mirrors": the option's key in the settings JSON.
  std::string jsonKey() const {
    std::string key = name.substr(2);
    for (char& c : key)
      if (c == '-') c = '_';
    return key;
  }
};

template <class S>
using OptionTable = std::vector<Option<S>>;

// ---- declaring a group's options --------------------------------------------------------------------

namespace option_detail {
std::string integerRange(uint64_t lo, uint64_t hi);
uint64_t parseInteger(const std::string& option, const std::string& text, uint64_t lo, uint64_t hi);
double parseNumber(const std::string& option, const std::string& text, double lo, double hi);
// The `count` fields of a comma-separated value; UsageError "OPTION: expected EXPECTED, got ..." for
// another number of them.
std::vector<std::string> splitFields(const std::string& option, const std::string& text, size_t count,
                                     const std::string& expected);
// Three numbers separated by commas, each in [lo, hi].
glm::vec3 parseVector(const std::string& option, const std::string& text, double lo, double hi);
// The shortest text that parses back to the same T.
template <class T>
std::string formatNumber(T value) {
  if constexpr (std::is_integral_v<T>) return std::to_string(value);
  char text[40];
  const double number = double(value);
  // The range test comes first: converting a float outside int64's range is undefined.
  if (std::abs(number) < 1e15 && number == double(int64_t(number))) {  // 60, not 6e+01
    snprintf(text, sizeof text, "%lld", (long long)value);
    return text;
  }
  for (int digits = 1;; ++digits) {
    snprintf(text, sizeof text, "%.*g", digits, number);
    if (T(strtod(text, nullptr)) == value || digits >= 17) return text;
  }
}
std::string choiceList(const std::vector<std::string>& names, const char* separator);
// An option's help lines: its names, then its help wrapped at 110 columns beside them (below them where
// they are long).
std::string helpLines(const std::string& names, const std::string& help);
[[noreturn]] void unknownChoice(const std::string& option, const std::string& text, const std::vector<std::string>& names);

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <class T>
auto valueOf(const T& v) {
  if constexpr (IsOptional<T>::value) return v;
  else return std::optional<T>(v);
}
template <class T>
using ValueType = typename decltype(valueOf(std::declval<T>()))::value_type;
}  // namespace option_detail

// A field holding one value (or an optional one: unset until given), read by `parse` and written by
// `format`: what integerOption and numberOption share.
template <class G, class F, class Parse, class Format>
Option<G> valueOption(std::string name, F G::*field, std::string valueName, std::string help, Parse parse, Format format) {
  using T = option_detail::ValueType<F>;
  Option<G> o{std::move(name), std::move(valueName), std::move(help), G::kGroup};
  o.parse = [field, parse, n = o.name](G& g, const std::string& text) { g.*field = T(parse(n, text)); };
  o.format = [field, format](const G& g) -> std::optional<std::string> {
    auto v = option_detail::valueOf(g.*field);
    return v ? std::optional<std::string>(format(*v)) : std::nullopt;
  };
  o.json = [field](const G& g) {
    auto v = option_detail::valueOf(g.*field);
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  return o;
}

// An integer field (uint32_t, or std::optional<uint32_t>: unset until given) in [lo, hi].
template <class G, class F>
Option<G> integerOption(std::string name, F G::*field, uint64_t lo, uint64_t hi, std::string valueName,
                        std::string help) {
  return valueOption(
      std::move(name), field, std::move(valueName), std::move(help) + " " + option_detail::integerRange(lo, hi),
      [lo, hi](const std::string& n, const std::string& text) { return option_detail::parseInteger(n, text, lo, hi); },
      [](auto v) { return std::to_string(v); });
}

// A number field (float or double, or an optional one) in [lo, hi].
template <class G, class F>
Option<G> numberOption(std::string name, F G::*field, double lo, double hi, std::string valueName, std::string help) {
  return valueOption(
      std::move(name), field, std::move(valueName), std::move(help),
      [lo, hi](const std::string& n, const std::string& text) { return option_detail::parseNumber(n, text, lo, hi); },
      [](auto v) { return option_detail::formatNumber(v); });
}

// A field of a few named values (an enum, or bool for on|off); valueName lists them.
template <class G, class T>
Option<G> choiceOption(std::string name, T G::*field, std::vector<std::pair<std::string, T>> choices, std::string help) {
  std::vector<std::string> names;
  for (const auto& c : choices) names.push_back(c.first);
  Option<G> o{std::move(name), option_detail::choiceList(names, "|"), std::move(help), G::kGroup};
  o.parse = [field, choices, names, n = o.name](G& g, const std::string& text) {
    for (const auto& [word, value] : choices)
      if (word == text) {
        g.*field = value;
        return;
      }
    option_detail::unknownChoice(n, text, names);
  };
  o.format = [field, choices](const G& g) -> std::optional<std::string> {
    for (const auto& [word, value] : choices)
      if (value == g.*field) return word;
    throw std::logic_error("a choice field holds a value no choice names");
  };
  o.json = [format = o.format](const G& g) { return nlohmann::json(*format(g)); };
  return o;
}

// A flag: given, the field is true.
template <class G>
Option<G> flagOption(std::string name, bool G::*field, std::string help, std::string shortName = {}) {
  Option<G> o{std::move(name), "", std::move(help), G::kGroup, std::move(shortName)};
  o.parse = [field](G& g, const std::string&) { g.*field = true; };
  o.format = [field](const G& g) -> std::optional<std::string> {
    return g.*field ? std::optional<std::string>("") : std::nullopt;
  };
  o.json = [field](const G& g) { return nlohmann::json(g.*field); };
  return o;
}

// A text field (a path, a list): std::string, or std::optional<std::string> (unset until given).
template <class G, class F>
Option<G> textOption(std::string name, F G::*field, std::string valueName, std::string help, std::string shortName = {}) {
  Option<G> o{std::move(name), std::move(valueName), std::move(help), G::kGroup, std::move(shortName)};
  o.parse = [field](G& g, const std::string& text) { g.*field = text; };
  o.format = [field](const G& g) -> std::optional<std::string> {
    auto v = option_detail::valueOf(g.*field);
    if (v && !v->empty()) return *v;
    return std::nullopt;
  };
  o.json = [field](const G& g) {
    auto v = option_detail::valueOf(g.*field);
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  return o;
}

// A field of three numbers (std::optional<glm::vec3>: a colour R,G,B, a point X,Y,Z), each in [lo, hi].
template <class G>
Option<G> vectorOption(std::string name, std::optional<glm::vec3> G::*field, double lo, double hi, std::string valueName,
                       std::string help) {
  Option<G> o{std::move(name), std::move(valueName), std::move(help), G::kGroup};
  o.parse = [field, lo, hi, n = o.name](G& g, const std::string& text) { g.*field = option_detail::parseVector(n, text, lo, hi); };
  o.format = [field](const G& g) -> std::optional<std::string> {
    if (!(g.*field)) return std::nullopt;
    const glm::vec3 c = *(g.*field);
    return option_detail::formatNumber(c.x) + "," + option_detail::formatNumber(c.y) + "," + option_detail::formatNumber(c.z);
  };
  o.json = [field](const G& g) {
    if (!(g.*field)) return nlohmann::json(nullptr);
    const glm::vec3 c = *(g.*field);
    return nlohmann::json::array({c.x, c.y, c.z});
  };
  return o;
}

// The options of the group at `member` of S, as options of S.
template <class S, class G>
OptionTable<S> lift(G S::*member, const OptionTable<G>& options) {
  OptionTable<S> out;
  for (const Option<G>& o : options) {
    Option<S> l{o.name, o.valueName, o.help, o.group, o.shortName};
    l.parse = [member, parse = o.parse](S& s, const std::string& text) { parse(s.*member, text); };
    l.format = [member, format = o.format](const S& s) { return format(s.*member); };
    l.json = [member, json = o.json](const S& s) { return json(s.*member); };
    out.push_back(std::move(l));
  }
  return out;
}

template <class S>
void append(OptionTable<S>& table, const OptionTable<S>& more) {
  table.insert(table.end(), more.begin(), more.end());
}

// ---- using a table ------------------------------------------------------------------------------

// A command line split against a table's names: the options given, in the order given, each with its
// text ("" for a flag), and the words that are no option.
struct ArgumentList {
  std::vector<std::pair<std::string, std::string>> given;
  std::vector<std::string> positional;
  bool has(const std::string& option) const;
};

namespace option_detail {
struct OptionShape {
  std::string name, shortName;
  bool flag;
};
ArgumentList splitArguments(const std::vector<OptionShape>& shapes, const std::vector<std::string>& words);
std::vector<std::string> splitWords(const std::string& text);
}  // namespace option_detail

// "--name value" and "--name=value" both work; an unknown option, a value missing, a value for a flag
// and an option given twice are UsageErrors. Order does not matter.
template <class S>
ArgumentList splitArguments(const OptionTable<S>& table, const std::vector<std::string>& words) {
  std::vector<option_detail::OptionShape> shapes;
  for (const Option<S>& o : table) shapes.push_back({o.name, o.shortName, o.isFlag()});
  return option_detail::splitArguments(shapes, words);
}

// Sets every option given on `settings`, in the table's order (so that an option that sets others'
// defaults, a method's preset, comes before them whatever the order on the command line).
template <class S>
void applyArguments(const OptionTable<S>& table, const ArgumentList& args, S& settings) {
  for (const Option<S>& o : table)
    for (const auto& [name, text] : args.given)
      if (name == o.name) o.parse(settings, text);
}

// The options of `settings` as a command line, in the table's order: every option whose group is in
// `groups` (all where empty) and whose value differs from `relativeTo`'s (all where null). Parsing it
// onto `relativeTo` (or the defaults) gives the same settings again.
template <class S>
std::string formatArguments(const OptionTable<S>& table, const S& settings, const S* relativeTo = nullptr,
                            const std::vector<std::string>& groups = {}) {
  std::string out;
  for (const Option<S>& o : table) {
    if (!groups.empty() && std::find(groups.begin(), groups.end(), o.group) == groups.end()) continue;
    const std::optional<std::string> value = o.format(settings);
    if (relativeTo && value == o.format(*relativeTo)) continue;
    if (!value) continue;
    out += (out.empty() ? "" : " ") + o.name + (o.isFlag() ? "" : " " + *value);
  }
  return out;
}

// {"lights": 4096, "clamp": "auto", ...}: every option of the groups named (all where empty).
template <class S>
nlohmann::json settingsJson(const OptionTable<S>& table, const S& settings, const std::vector<std::string>& groups = {}) {
  nlohmann::json out = nlohmann::json::object();
  for (const Option<S>& o : table)
    if (groups.empty() || std::find(groups.begin(), groups.end(), o.group) != groups.end())
      out[o.jsonKey()] = o.json(settings);
  return out;
}

// One line per option, under a heading per group: its names, its help and its default (the value in
// `defaults`, where it has one).
template <class S>
std::string formatHelp(const OptionTable<S>& table, const S& defaults) {
  std::string out, group;
  for (const Option<S>& o : table) {
    if (o.group != group) {
      group = o.group;
      out += group + ":\n";
    }
    std::string left = "  " + (o.shortName.empty() ? "" : o.shortName + ", ") + o.name +
                       (o.isFlag() ? "" : " " + o.valueName);
    std::string help = o.help;
    const std::optional<std::string> d = o.format(defaults);
    if (d && !o.isFlag()) help += " (default: " + *d + ")";
    out += option_detail::helpLines(left, help);
  }
  return out;
}

// Parses a command line written as one string ("--method vpl --lights 256") onto `settings` (tests,
// bench cases). Words are split at spaces: no value may hold one.
template <class S>
ArgumentList parseArgumentString(const OptionTable<S>& table, const std::string& text, S& settings) {
  ArgumentList args = splitArguments(table, option_detail::splitWords(text));
  applyArguments(table, args, settings);
  return args;
}

}  // namespace manylight
