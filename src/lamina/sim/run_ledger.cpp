#include "lamina/sim/run_ledger.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "lamina/core/error.hpp"

namespace lamina {

RunLedger read_run_ledger(const std::filesystem::path& stats_jsonl) {
  std::ifstream in(stats_jsonl);
  if (!in) throw Error(ErrorKind::Io, stats_jsonl.string(), "cannot be read");
  RunLedger r;
  std::string line;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) break;  // a torn last line
    if (!j.contains("energy")) continue;
    const nlohmann::json& e = j["energy"];
    const nlohmann::json &w = e["work"], &d = e["dissipated"];
    ++r.frames;
    r.last_frame = j.value("frame", 0);
    r.end.kinetic = e.value("kinetic", 0.0);
    r.end.membrane = e.value("membrane", 0.0);
    r.end.bending = e.value("bending", 0.0);
    r.end.springs = e.value("springs", 0.0);
    r.end.gravity = e.value("gravity", 0.0);
    r.change += e.value("change", 0.0);
    r.balance += e.value("balance", 0.0);
    EnergyFlows f;
    f.handles = w.value("handles", 0.0);
    f.bodies = w.value("bodies", 0.0);
    f.contact = w.value("contact", 0.0);
    f.fracture = d.value("fracture", 0.0);
    f.damping = d.value("damping", 0.0);
    f.drag = d.value("drag", 0.0);
    f.integrator = d.value("integrator", 0.0);
    f.linearisation = d.value("linearisation", 0.0);
    f.strain_limit = d.value("strain_limit", 0.0);
    f.layer_order = d.value("layer_order", 0.0);
    f.self_contact = d.value("self_contact", 0.0);
    f.springs_broken = d.value("springs_broken", 0.0);
    f.remesh = d.value("remesh", 0.0);
    r.flows += f;
  }
  return r;
}

}  // namespace lamina
