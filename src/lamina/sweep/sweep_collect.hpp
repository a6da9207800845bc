#pragma once
/// `lamina sweep collect DIR`: every run's summary.json and final material mesh gathered into
/// one table, DIR/results.csv, and plotted against a varied value (DIR/plots/).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lamina/render/stats_plots.hpp"

namespace lamina {

/// One run of a sweep as its folder stands.
struct SweepResult {
  std::string name;
  std::vector<nlohmann::json> values;  ///< per axis, as sweep.json lists them
  std::string status;                  ///< summary.json's status; "missing" without one
  nlohmann::json summary;              ///< summary.json, null without one
  /// Per layer: the length of the edges cracked during the run (not the notches), m, in the
  /// newest material mesh of the run folder; empty without one.
  std::vector<double> crack_length;
};

struct SweepResults {
  std::vector<std::string> axes;  ///< the varied paths, in sweep.json's order
  std::vector<SweepResult> runs;  ///< in sweep.json's order
  int layers = 0;                 ///< the most layers of any run
};

/// Reads DIR/sweep.json and what each run left. Throws Error(MissingInput) without
/// sweep.json, Error(Io) for one that does not parse; a run that wrote nothing (yet) is
/// "missing", one whose summary.json does not parse is "unreadable".
SweepResults read_sweep_results(const std::filesystem::path& dir);

/// The table as CSV: run, one column per axis, status, frames_done, frames_planned,
/// triangles, vertices, springs_alive, kinetic_energy, elastic_energy, wall_s, then
/// cuts_L, fragments_L, crack_length_L per layer L. Numbers are written as summary.json
/// writes them; what a run lacks is left empty.
std::string sweep_csv(const SweepResults& results);

/// Pieces (fragments) and crack length at the end of each run against axis `x_axis` (empty:
/// the first axis other than the seed, else the seed): one line per combination of the
/// other axes (and per layer when there are several), the mean over the seeds. Values that
/// are not numbers are placed at 0, 1, 2, … in their order. Throws Error(Usage) for an
/// x_axis that is not varied.
std::vector<render::NamedPlot> sweep_plots(const SweepResults& results, const std::string& x_axis);

/// read_sweep_results, then DIR/results.csv and DIR/plots/<name>.png and .svg.
SweepResults collect_sweep(const std::filesystem::path& dir, const std::string& x_axis);

}  // namespace lamina
