#include "lamina/sweep/sweep_collect.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "lamina/core/atomic_file.hpp"
#include "lamina/core/error.hpp"
#include "lamina/io/image.hpp"
#include "lamina/io/ply.hpp"
#include "lamina/render/plot.hpp"

namespace lamina {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The newest material/<FFFFF>.ply of a run folder; empty if it has none.
fs::path newest_material(const fs::path& run) {
  fs::path newest;
  std::error_code ec;
  if (!fs::is_directory(run / "material", ec)) return newest;
  for (const auto& e : fs::directory_iterator(run / "material"))
    if (e.path().extension() == ".ply" && (newest.empty() || e.path() > newest)) newest = e.path();
  return newest;
}

/// Per layer, the length of the edges cut during the run.
std::vector<double> crack_lengths(const MaterialMesh& mesh, int layers) {
  std::vector<double> length(static_cast<std::size_t>(layers), 0.0);
  for (const ConstrainedEdge& e : mesh.edges) {
    if (e.kind != EdgeKind::Cut) continue;
    const double l = (mesh.X.row(e.va) - mesh.X.row(e.vb)).norm();
    for (int layer = 0; layer < layers; ++layer)
      if (e.layer_mask & (1u << layer)) length[static_cast<std::size_t>(layer)] += l;
  }
  return length;
}

SweepResult read_run(const fs::path& dir, const json& entry) {
  SweepResult r;
  r.name = entry.at("name").get<std::string>();
  for (const json& v : entry.at("values")) r.values.push_back(v);
  const fs::path run = dir / entry.at("out").get<std::string>();
  r.status = "missing";
  if (fs::exists(run / "summary.json")) {
    try {
      r.summary = json::parse(read_file(run / "summary.json"));
      r.status = r.summary.value("status", std::string("unknown"));
    } catch (const json::exception&) {
      r.status = "unreadable";
    }
  }
  const fs::path material = newest_material(run);
  if (!material.empty()) {
    int layers = 0;
    if (r.summary.is_object() && r.summary.contains("fragments"))
      layers = static_cast<int>(r.summary["fragments"].size());
    if (layers > 0) r.crack_length = crack_lengths(read_material_ply(material), layers);
  }
  return r;
}

/// A CSV field: quoted when it holds a comma, a quote or a line break.
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string value_text(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

/// A summary's value at `key` (index `k` of an array when k ≥ 0), null if it has none.
json summary_value(const SweepResult& r, const std::string& key, int k = -1) {
  if (!r.summary.is_object() || !r.summary.contains(key)) return nullptr;
  const json& v = r.summary[key];
  if (k < 0) return v;
  if (!v.is_array() || k >= static_cast<int>(v.size())) return nullptr;
  return v[static_cast<std::size_t>(k)];
}

const std::vector<std::string> kTotals = {"frames_done",    "frames_planned", "triangles",
                                          "vertices",       "springs_alive",  "kinetic_energy",
                                          "elastic_energy", "wall_s"};

/// Where each run sits on the x axis, and the axis' positions in ascending order.
struct XPositions {
  std::vector<double> x;          ///< ascending
  std::vector<std::size_t> slot;  ///< per run: its index into x
  bool numeric = true;
};

XPositions x_positions(const SweepResults& results, int axis) {
  XPositions out;
  std::vector<json> seen;
  for (const SweepResult& r : results.runs) {
    const json v = axis >= 0 ? r.values[static_cast<std::size_t>(axis)] : json(0);
    if (std::find(seen.begin(), seen.end(), v) == seen.end()) seen.push_back(v);
    out.numeric = out.numeric && v.is_number();
  }
  // Numbers in ascending order; anything else at 0, 1, 2, … in the order the sweep lists it.
  if (out.numeric)
    std::sort(seen.begin(), seen.end(),
              [](const json& a, const json& b) { return a.get<double>() < b.get<double>(); });
  for (std::size_t k = 0; k < seen.size(); ++k)
    out.x.push_back(out.numeric ? seen[k].get<double>() : static_cast<double>(k));
  for (const SweepResult& r : results.runs) {
    const json v = axis >= 0 ? r.values[static_cast<std::size_t>(axis)] : json(0);
    out.slot.push_back(
        static_cast<std::size_t>(std::find(seen.begin(), seen.end(), v) - seen.begin()));
  }
  return out;
}

/// An axis' name in a legend: the last part of its path, unless another axis ends the same.
std::string short_name(const std::vector<std::string>& axes, std::size_t a) {
  auto last = [](const std::string& path) { return path.substr(path.rfind('.') + 1); };
  for (std::size_t b = 0; b < axes.size(); ++b)
    if (b != a && last(axes[b]) == last(axes[a])) return axes[a];
  return last(axes[a]);
}

/// Per run, its line: the values of the axes other than x and the seed, as a label.
std::vector<std::string> line_labels(const SweepResults& results, int x_axis) {
  std::vector<std::string> labels;
  for (const SweepResult& r : results.runs) {
    std::string label;
    for (std::size_t a = 0; a < results.axes.size(); ++a) {
      if (static_cast<int>(a) == x_axis || results.axes[a] == "seed") continue;
      label +=
          (label.empty() ? "" : ", ") + short_name(results.axes, a) + "=" + value_text(r.values[a]);
    }
    labels.push_back(label);
  }
  return labels;
}

/// One chart: per line and layer, the mean over its runs (the seeds) of `metric` at each x.
template <class Metric>
render::Plot metric_plot(const SweepResults& results, const XPositions& xs,
                         const std::vector<std::string>& labels, const std::string& title,
                         const std::string& noun, Metric metric) {
  render::Plot plot;
  plot.title = title;
  plot.y_label = noun;
  plot.x = xs.x;
  plot.x_integer = !xs.numeric || std::all_of(xs.x.begin(), xs.x.end(),
                                              [](double v) { return std::floor(v) == v; });
  std::vector<std::string> lines;
  for (const std::string& l : labels)
    if (std::find(lines.begin(), lines.end(), l) == lines.end()) lines.push_back(l);
  for (const std::string& line : lines)
    for (int layer = 0; layer < std::max(1, results.layers); ++layer) {
      std::vector<double> sum(xs.x.size(), 0.0), count(xs.x.size(), 0.0);
      for (std::size_t r = 0; r < results.runs.size(); ++r) {
        const double v = metric(results.runs[r], layer);
        if (labels[r] != line || std::isnan(v)) continue;
        sum[xs.slot[r]] += v;
        count[xs.slot[r]] += 1;
      }
      render::Series s;
      s.label = line.empty() ? noun : line;
      if (results.layers > 1) s.label += " (layer " + std::to_string(layer) + ")";
      s.color = render::series_color(static_cast<int>(plot.lines.size()));
      for (std::size_t k = 0; k < sum.size(); ++k)
        s.y.push_back(count[k] > 0 ? sum[k] / count[k] : kNaN);
      plot.lines.push_back(s);
    }
  return plot;
}

}  // namespace

std::vector<render::NamedPlot> sweep_plots(const SweepResults& results, const std::string& x_axis) {
  // The x axis: the one asked for, else the first that is not the seed, else the seed.
  int x = -1;
  for (std::size_t a = 0; a < results.axes.size(); ++a)
    if (x_axis.empty() ? (results.axes[a] != "seed" && x < 0) : results.axes[a] == x_axis)
      x = static_cast<int>(a);
  if (!x_axis.empty() && x < 0)
    throw Error(ErrorKind::Usage, "--x " + x_axis, "the sweep does not vary this path");
  if (x < 0 && !results.axes.empty()) x = 0;
  const XPositions xs = x_positions(results, x);
  const std::vector<std::string> labels = line_labels(results, x);
  const std::string seeds =
      std::find(results.axes.begin(), results.axes.end(), "seed") != results.axes.end() &&
              (x < 0 || results.axes[static_cast<std::size_t>(x)] != "seed")
          ? ", mean over the seeds"
          : "";
  render::Plot pieces = metric_plot(results, xs, labels, "Pieces at the end of each run" + seeds,
                                    "pieces", [](const SweepResult& r, int layer) {
                                      const json v = summary_value(r, "fragments", layer);
                                      return v.is_number() ? v.get<double>() : kNaN;
                                    });
  render::Plot cracks =
      metric_plot(results, xs, labels, "Crack length at the end of each run" + seeds,
                  "crack length (m)", [](const SweepResult& r, int layer) {
                    return layer < static_cast<int>(r.crack_length.size())
                               ? r.crack_length[static_cast<std::size_t>(layer)]
                               : kNaN;
                  });
  const std::string x_label =
      x < 0 ? "run" : results.axes[static_cast<std::size_t>(x)] + (xs.numeric ? "" : " (in order)");
  pieces.x_label = cracks.x_label = x_label;
  return {{"fragments", pieces}, {"crack_length", cracks}};
}

SweepResults read_sweep_results(const fs::path& dir) {
  const fs::path manifest_path = dir / "sweep.json";
  if (!fs::exists(manifest_path))
    throw Error(ErrorKind::MissingInput, dir.string(), "not a lamina sweep folder (no sweep.json)");
  json manifest;
  try {
    manifest = json::parse(read_file(manifest_path));
  } catch (const json::exception& e) {
    throw Error(ErrorKind::Io, manifest_path.string(), std::string("does not parse: ") + e.what());
  }
  SweepResults results;
  for (const json& axis : manifest.at("axes")) results.axes.push_back(axis.at("path"));
  for (const json& entry : manifest.at("runs")) {
    results.runs.push_back(read_run(dir, entry));
    const json fragments = summary_value(results.runs.back(), "fragments");
    if (fragments.is_array())
      results.layers = std::max(results.layers, static_cast<int>(fragments.size()));
  }
  return results;
}

std::string sweep_csv(const SweepResults& results) {
  std::vector<std::string> header = {"run"};
  header.insert(header.end(), results.axes.begin(), results.axes.end());
  header.push_back("status");
  header.insert(header.end(), kTotals.begin(), kTotals.end());
  for (int l = 0; l < results.layers; ++l)
    for (const char* key : {"cuts_", "fragments_", "crack_length_"})
      header.push_back(key + std::to_string(l));
  std::string csv;
  auto line = [&csv](const std::vector<std::string>& fields) {
    for (std::size_t k = 0; k < fields.size(); ++k) csv += (k ? "," : "") + csv_field(fields[k]);
    csv += "\n";
  };
  line(header);
  for (const SweepResult& r : results.runs) {
    std::vector<std::string> row = {r.name};
    for (const json& v : r.values) row.push_back(value_text(v));
    row.push_back(r.status);
    for (const std::string& key : kTotals) row.push_back(value_text(summary_value(r, key)));
    for (int l = 0; l < results.layers; ++l) {
      row.push_back(value_text(summary_value(r, "cuts", l)));
      row.push_back(value_text(summary_value(r, "fragments", l)));
      row.push_back(l < static_cast<int>(r.crack_length.size())
                        ? json(r.crack_length[static_cast<std::size_t>(l)]).dump()
                        : "");
    }
    line(row);
  }
  return csv;
}

SweepResults collect_sweep(const fs::path& dir, const std::string& x_axis) {
  SweepResults results = read_sweep_results(dir);
  write_file_atomic(dir / "results.csv", sweep_csv(results));
  const std::vector<render::NamedPlot> plots = sweep_plots(results, x_axis);
  std::error_code ec;
  fs::create_directories(dir / "plots", ec);
  if (ec)
    throw Error(ErrorKind::Io, (dir / "plots").string(), "cannot create folder: " + ec.message());
  for (const render::NamedPlot& p : plots) {
    const render::Drawing d = render::draw_plot(p.plot, 800, 500);
    write_png(dir / "plots" / (p.name + ".png"), d.rasterize(3));
    write_file_atomic(dir / "plots" / (p.name + ".svg"), d.svg());
  }
  return results;
}

}  // namespace lamina
