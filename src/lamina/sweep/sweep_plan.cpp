#include "lamina/sweep/sweep_plan.hpp"

#include <algorithm>
#include <cctype>
#include <set>

#include "lamina/core/error.hpp"
#include "lamina/scene/json_text.hpp"

namespace lamina {
namespace {

constexpr std::size_t kMaxRuns = 100000;

/// The pieces of `text` between the commas that lie outside brackets, braces and quotes.
std::vector<std::string> split_values(const std::string& text) {
  std::vector<std::string> parts(1);
  int depth = 0;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '\\' && i + 1 < text.size())
        parts.back() += text[i++];
      else if (c == '"')
        quoted = false;
    } else if (c == '"') {
      quoted = true;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (c == ',' && depth == 0) {
      parts.emplace_back();
      continue;
    }
    parts.back() += c;
  }
  return parts;
}

/// VALUE as `--set` reads it: JSON, or else the text as a string.
nlohmann::json parse_value(const std::string& text) {
  try {
    return scene_detail::parse_json_text(text, "--vary");
  } catch (const Error&) {
    return nlohmann::json(text);
  }
}

bool parse_unsigned(const std::string& text, std::uint64_t& out) {
  if (text.empty() || text.size() > 19) return false;
  if (!std::all_of(text.begin(), text.end(),
                   [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
    return false;
  out = std::stoull(text);
  return true;
}

}  // namespace

SweepAxis parse_vary(const std::string& text) {
  const std::string where = "--vary " + text;
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw Error(ErrorKind::Usage, where,
                "expected PATH=V1,V2,..., e.g. materials.paper.toughness=10,20,40");
  SweepAxis axis;
  axis.path = text.substr(0, eq);
  for (const std::string& value : split_values(text.substr(eq + 1))) {
    if (value.empty())
      throw Error(ErrorKind::Usage, where, "got an empty value, expected V1,V2,... without gaps");
    axis.texts.push_back(value);
    axis.values.push_back(parse_value(value));
  }
  return axis;
}

SweepAxis parse_seeds(const std::string& text) {
  const std::string where = "--seeds " + text;
  const std::size_t dash = text.find('-');
  std::uint64_t first = 0, last = 0;
  const bool ok = dash == std::string::npos
                      ? parse_unsigned(text, first) && parse_unsigned(text, last)
                      : parse_unsigned(text.substr(0, dash), first) &&
                            parse_unsigned(text.substr(dash + 1), last);
  if (!ok || first > last)
    throw Error(ErrorKind::Usage, where, "expected A-B with whole numbers A ≤ B, e.g. 1-8");
  if (last - first >= kMaxRuns)
    throw Error(ErrorKind::Usage, where,
                "got " + std::to_string(last - first + 1) + " seeds, expected at most " +
                    std::to_string(kMaxRuns));
  SweepAxis axis;
  axis.path = "seed";
  for (std::uint64_t s = first; s <= last; ++s) {
    axis.texts.push_back(std::to_string(s));
    axis.values.push_back(s);
  }
  return axis;
}

std::vector<SweepRun> sweep_runs(const std::vector<SweepAxis>& axes) {
  std::set<std::string> paths;
  std::size_t count = 1;
  for (const SweepAxis& axis : axes) {
    if (!paths.insert(axis.path).second)
      throw Error(ErrorKind::Usage, "--vary " + axis.path, "the path is varied twice");
    count *= axis.values.size();
    if (count > kMaxRuns)
      throw Error(ErrorKind::Usage, "--vary",
                  "more than " + std::to_string(kMaxRuns) + " combinations");
  }
  const int width = std::max(3, static_cast<int>(std::to_string(count - 1).size()));
  std::vector<SweepRun> runs(count);
  for (std::size_t r = 0; r < count; ++r) {
    SweepRun& run = runs[r];
    run.index = static_cast<int>(r);
    const std::string digits = std::to_string(r);
    run.name = std::string(static_cast<std::size_t>(width) - digits.size(), '0') + digits;
    // The index in mixed radix, the last axis the fastest digit.
    std::size_t rest = r, stride = count;
    for (const SweepAxis& axis : axes) {
      stride /= axis.values.size();
      const std::size_t k = rest / stride;
      rest %= stride;
      run.settings.push_back(axis.path + "=" + axis.texts[k]);
      run.values.push_back(axis.values[k]);
    }
  }
  return runs;
}

std::string shell_quote(const std::string& text) {
  const bool safe = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) ||
           std::string("/._-+=:,@%").find(c) != std::string::npos;
  });
  if (safe) return text;
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace lamina
