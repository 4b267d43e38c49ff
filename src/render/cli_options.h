// Order-independent command-line options: every option is declared once with its default and help,
// values are range-checked (never silently clamped), and any mistake is a UsageError (exit code 2).
#pragma once
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace manylight {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct OptionSpec {
  std::string name;          // "--spp"
  std::string valueName;     // "N"; empty for a flag
  std::string defaultValue;  // shown in --help; "" = none
  std::string help;
  std::string shortName = {};  // "-o"
};

class ParsedOptions {
 public:
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::string text(const std::string& name) const;  // the value or the declared default
  uint32_t integer(const std::string& name, uint32_t lo, uint32_t hi) const;
  double number(const std::string& name, double lo, double hi) const;
  // The value, which must be one of `choices`.
  std::string choice(const std::string& name, const std::vector<std::string>& choices) const;
  // A copy with these options unset (their defaults apply).
  ParsedOptions without(const std::vector<std::string>& names) const {
    ParsedOptions copy = *this;
    for (const std::string& n : names) copy.values_.erase(n);
    return copy;
  }
  void set(const std::string& name, const std::string& value) { values_[name] = value; }
  // A copy with every option given in `other` set to its value there (the automatic plan's options,
  // overridden by the user's).
  ParsedOptions overriddenBy(const ParsedOptions& other) const {
    ParsedOptions copy = *this;
    for (const auto& [name, value] : other.values_) copy.values_[name] = value;
    return copy;
  }
  std::vector<std::string> positional;

 private:
  friend ParsedOptions parseOptions(const std::vector<OptionSpec>&, int, char**, int);
  std::map<std::string, std::string> values_;
  std::map<std::string, std::string> defaults_;
};

// Parses argv[first..argc). "--name value" and "--name=value" both work.
ParsedOptions parseOptions(const std::vector<OptionSpec>& specs, int argc, char** argv, int first);
std::string formatHelp(const std::vector<OptionSpec>& specs);

}  // namespace manylight
