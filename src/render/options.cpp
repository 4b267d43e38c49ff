#include "render/options.h"

#include <cmath>
#include <sstream>

namespace manylight {

namespace option_detail {

std::string integerRange(uint64_t lo, uint64_t hi) {
  return "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}

uint64_t parseInteger(const std::string& option, const std::string& text, uint64_t lo, uint64_t hi) {
  const std::string range = integerRange(lo, hi);
  size_t used = 0;
  unsigned long long parsed = 0;
  try {
    if (text.empty() || text[0] == '-') throw std::invalid_argument("sign");
    parsed = std::stoull(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size())
    throw UsageError(option + ": expected an integer in " + range + ", got '" + text + "'");
  if (parsed < lo || parsed > hi) throw UsageError(option + ": " + text + " is outside " + range);
  return parsed;
}

double parseNumber(const std::string& option, const std::string& text, double lo, double hi) {
  const std::string range = "[" + formatNumber(lo) + ", " + formatNumber(hi) + "]";
  size_t used = 0;
  double parsed = 0;
  try {
    parsed = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(parsed))
    throw UsageError(option + ": expected a number in " + range + ", got '" + text + "'");
  if (parsed < lo || parsed > hi) throw UsageError(option + ": " + text + " is outside " + range);
  return parsed;
}

std::vector<std::string> splitFields(const std::string& option, const std::string& text, size_t count,
                                     const std::string& expected) {
  std::vector<std::string> fields;
  size_t start = 0;
  for (size_t i = 0; i < count; ++i) {
    const size_t comma = text.find(',', start);
    if ((i + 1 < count) != (comma != std::string::npos))
      throw UsageError(option + ": expected " + expected + ", got '" + text + "'");
    fields.push_back(text.substr(start, i + 1 < count ? comma - start : std::string::npos));
    start = comma + 1;
  }
  return fields;
}

glm::vec3 parseVector(const std::string& option, const std::string& text, double lo, double hi) {
  const std::vector<std::string> fields = splitFields(option, text, 3, "three numbers separated by commas");
  glm::vec3 color(0);
  for (int c = 0; c < 3; ++c) color[c] = float(parseNumber(option, fields[c], lo, hi));
  return color;
}

std::string choiceList(const std::vector<std::string>& names, const char* separator) {
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : separator) + n;
  return list;
}

std::string helpLines(const std::string& names, const std::string& help) {
  constexpr size_t kIndent = 32, kWidth = 110;
  std::string out = names, line;
  std::istringstream words(help);
  size_t column = names.size();
  if (column + 1 > kIndent) {  // names too long to share a line with the help
    out += "\n";
    column = 0;
  }
  for (std::string word; words >> word;) {
    // A range, "[1, 16384]", stays on one line.
    for (std::string more; word.front() == '[' && word.find(']') == std::string::npos && words >> more;) word += " " + more;
    const size_t start = std::max(column, kIndent);
    if (!line.empty() && start + line.size() + 1 + word.size() > kWidth) {
      out += std::string(start - column, ' ') + line + "\n";
      line.clear();
      column = 0;
    }
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty()) out += std::string(std::max(column, kIndent) - column, ' ') + line;
  return out + "\n";
}

void unknownChoice(const std::string& option, const std::string& text, const std::vector<std::string>& names) {
  throw UsageError(option + ": unknown value '" + text + "' (choose from: " + choiceList(names, ", ") + ")");
}

ArgumentList splitArguments(const std::vector<OptionShape>& shapes, const std::vector<std::string>& words) {
  ArgumentList args;
  for (size_t i = 0; i < words.size(); ++i) {
    std::string word = words[i];
    if (word.size() < 2 || word[0] != '-') {
      args.positional.push_back(word);
      continue;
    }
    std::string value;
    bool inlineValue = false;
    if (auto eq = word.find('='); eq != std::string::npos && word.rfind("--", 0) == 0) {
      value = word.substr(eq + 1);
      word = word.substr(0, eq);
      inlineValue = true;
    }
    const OptionShape* shape = nullptr;
    for (const OptionShape& s : shapes)
      if (s.name == word || (!s.shortName.empty() && s.shortName == word)) shape = &s;
    if (!shape) throw UsageError("unknown option " + word + " (see --help)");
    if (args.has(shape->name)) throw UsageError(shape->name + " given twice");
    if (shape->flag) {
      if (inlineValue) throw UsageError(shape->name + " takes no value");
      args.given.emplace_back(shape->name, "");
      continue;
    }
    if (!inlineValue) {
      if (i + 1 >= words.size()) throw UsageError(shape->name + " needs a value");
      value = words[++i];
    }
    args.given.emplace_back(shape->name, value);
  }
  return args;
}

std::vector<std::string> splitWords(const std::string& text) {
  std::vector<std::string> words;
  std::istringstream in(text);
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

}  // namespace option_detail

bool ArgumentList::has(const std::string& option) const {
  for (const auto& g : given)
    if (g.first == option) return true;
  return false;
}

}  // namespace manylight
