#pragma once
/// What a sweep runs (docs/sweeps.md): scene fields varied over lists of values, each
/// combination one run whose scene is the base scene with `--set PATH=VALUE` overrides.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lamina {

/// One varied scene field: a dotted path, as `--set` takes it, and its values.
struct SweepAxis {
  std::string path;
  std::vector<std::string> texts;      ///< each value as given (the VALUE of `--set PATH=VALUE`)
  std::vector<nlohmann::json> values;  ///< the same parsed as `--set` parses them
};

/// Parses `--vary PATH=V1,V2,...`. Values are split at the commas outside brackets, braces
/// and quotes, so `[0,0,1],[0,0,2]` is two values; each is JSON or else a string, as for
/// `--set`. Throws Error(Usage, "--vary TEXT", …) for a missing path or an empty value.
SweepAxis parse_vary(const std::string& text);

/// `--seeds A-B` (or one seed `A`) as the axis `seed` = A, A+1, …, B. Throws Error(Usage) for
/// anything but two unsigned integers with A ≤ B, or more than 100 000 seeds.
SweepAxis parse_seeds(const std::string& text);

/// One run of a sweep.
struct SweepRun {
  int index = 0;
  std::string name;                    ///< "000", "001", …: its scene file and run folder
  std::vector<std::string> settings;   ///< `PATH=VALUE` per axis
  std::vector<nlohmann::json> values;  ///< per axis
};

/// Every combination of the axes' values, the first axis varying slowest. Names are
/// zero-padded to the same width (at least three digits). Throws Error(Usage) if two axes
/// share a path or the product passes 100 000 runs.
std::vector<SweepRun> sweep_runs(const std::vector<SweepAxis>& axes);

/// `text` as one shell word: left alone when it holds only safe characters, else in single
/// quotes.
std::string shell_quote(const std::string& text);

}  // namespace lamina
