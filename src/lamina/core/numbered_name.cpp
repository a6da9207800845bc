#include "lamina/core/numbered_name.hpp"

#include <cstddef>
#include <stdexcept>
#include <string>

namespace lamina {

namespace {

[[noreturn]] void bad_pattern(const char* why) {
  throw std::invalid_argument(std::string("match_numbered: ") + why);
}

bool is_digit(char c) { return c >= '0' && c <= '9'; }

/// A digit group `{…}` of the pattern, starting at `at`: its bounds and the index after it.
struct Group {
  std::size_t least = 1, most = 9, end = 0;
};

Group parse_group(std::string_view pattern, std::size_t at) {
  const std::size_t close = pattern.find('}', at);
  if (close == std::string_view::npos) bad_pattern("unclosed '{' in pattern");
  Group g;
  g.end = close + 1;
  const std::string_view body = pattern.substr(at + 1, close - at - 1);
  if (body.empty()) return g;
  auto number = [&](std::string_view s) {
    std::size_t n = 0;
    if (s.empty()) bad_pattern("empty bound in pattern");
    for (char c : s) {
      if (!is_digit(c)) bad_pattern("bad bound in pattern");
      n = 10 * n + static_cast<std::size_t>(c - '0');
    }
    return n;
  };
  const std::size_t comma = body.find(',');
  g.least = number(body.substr(0, comma));
  g.most = comma == std::string_view::npos ? g.least : number(body.substr(comma + 1));
  if (g.least < 1 || g.most < g.least || g.most > 9)
    bad_pattern("digit bounds must be within 1..9");
  return g;
}

}  // namespace

std::optional<std::vector<int>> match_numbered(std::string_view name, std::string_view pattern) {
  std::vector<int> numbers;
  std::size_t i = 0;  // in name
  for (std::size_t p = 0; p < pattern.size();) {
    if (pattern[p] != '{') {
      if (i >= name.size() || name[i] != pattern[p]) return std::nullopt;
      ++i;
      ++p;
      continue;
    }
    const Group g = parse_group(pattern, p);
    std::size_t run = 0;
    int value = 0;
    while (i + run < name.size() && is_digit(name[i + run]) && run < g.most) {
      value = 10 * value + (name[i + run] - '0');
      ++run;
    }
    // More digits than the group takes: the next pattern character is not a digit, so this
    // is no match (and a run of 10 or more digits never is).
    if (run < g.least || (i + run < name.size() && is_digit(name[i + run]))) return std::nullopt;
    numbers.push_back(value);
    i += run;
    p = g.end;
  }
  if (i != name.size()) return std::nullopt;
  return numbers;
}

}  // namespace lamina
