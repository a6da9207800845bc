#include "lamina/sim/frame_stats.hpp"

#include <algorithm>

namespace lamina {
namespace {
nlohmann::ordered_json vec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
}  // namespace

nlohmann::ordered_json to_json(const FrameStats& s) {
  nlohmann::ordered_json j;
  j["frame"] = s.frame;
  j["time"] = s.time;
  j["wall_ms"] = s.wall_ms;
  j["stage_ms"] = {{"remesh", s.remesh_ms},
                   {"dynamics", s.dynamics_ms},
                   {"fracture", s.fracture_ms},
                   {"output", s.output_ms},
                   {"self_contact", s.self_contact_ms}};
  j["fracture_split_ms"] = {{"cut_loop", s.cut_loop_ms},
                            {"after_cuts", s.after_cuts_ms},
                            {"tests", s.tests_ms},
                            {"topology", s.topology_ms},
                            {"relax", s.relax_ms}};
  // What the five steps leave of the stage: targets, body shares, layer order, springs.
  const double steps = s.assembly_ms + s.setup_ms + s.pcg_ms + s.limit_ms + s.contact_ms;
  j["dynamics_split_ms"] = {
      {"assembly", s.assembly_ms}, {"setup", s.setup_ms},
      {"pcg", s.pcg_ms},           {"limit", s.limit_ms},
      {"contact", s.contact_ms},   {"other", std::max(0.0, s.dynamics_ms - steps)}};
  j["triangles"] = s.triangles;
  j["vertices"] = s.vertices;
  j["nodes"] = s.nodes;
  j["cuts"] = s.cuts;
  j["new_cuts"] = s.new_cuts;
  j["refined"] = s.refined;
  j["coarsened"] = s.coarsened;
  j["relax_iterations"] = s.relax_iterations;
  j["fracture_energy"] = {{"released", s.fracture_released}, {"dissipated", s.fracture_dissipated}};
  j["fragments"] = s.fragments;
  j["springs_alive"] = s.springs_alive;
  j["springs_alive_by_pair"] = s.springs_alive_by_pair;
  j["pcg_iterations"] = s.pcg_iterations;
  j["pcg_unconverged"] = s.pcg_unconverged;
  j["coarse_levels_built"] = s.coarse_levels_built;
  j["kinetic_energy"] = s.kinetic_energy;
  j["elastic_energy"] = s.elastic_energy;
  const EnergyState& e = s.energy_end;
  const EnergyFlows& w = s.energy_flows;
  j["energy"] = {{"kinetic", e.kinetic},
                 {"membrane", e.membrane},
                 {"bending", e.bending},
                 {"springs", e.springs},
                 {"gravity", e.gravity},
                 {"total", e.total()},
                 {"change", e.total() - s.energy_start.total()},
                 {"work", {{"handles", w.handles}, {"bodies", w.bodies}, {"contact", w.contact}}},
                 {"dissipated",
                  {{"fracture", w.fracture},
                   {"damping", w.damping},
                   {"drag", w.drag},
                   {"integrator", w.integrator},
                   {"linearisation", w.linearisation},
                   {"strain_limit", w.strain_limit},
                   {"layer_order", w.layer_order},
                   {"self_contact", w.self_contact},
                   {"springs_broken", w.springs_broken},
                   {"remesh", w.remesh}}},
                 {"balance", s.energy_balance()}};
  j["min_angle_deg"] = s.min_angle_deg;
  j["max_stretch"] = s.max_stretch;
  j["min_stretch"] = s.min_stretch;
  j["contacts"] = s.contacts;
  j["contact_limit_conflicts"] = s.contact_limit_conflicts;
  j["layer_swaps"] = s.layer_swaps;
  const SelfContactReport& sc = s.self_contact;
  j["self_contact"] = {{"candidates", sc.candidates},
                       {"contacts", sc.contacts},
                       {"ccd_hits", sc.ccd_hits},
                       {"zones", sc.zones},
                       {"unresolved", sc.unresolved}};
  j["self_intersections"] = {{"within_layers", s.self_intersections.within_layers},
                             {"across_layers", s.self_intersections.across_layers}};
  auto& hf = j["handle_forces"] = nlohmann::ordered_json::array();
  for (const Vec3& f : s.handle_forces) hf.push_back(vec(f));
  auto& ob = j["obstacles"] = nlohmann::ordered_json::array();
  for (const ObstacleStats& o : s.obstacles) {
    nlohmann::ordered_json r = nlohmann::ordered_json::array();
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) r.push_back(o.rotation(a, b));
    ob.push_back({{"position", vec(o.position)}, {"velocity", vec(o.velocity)}, {"rotation", r}});
  }
  return j;
}

}  // namespace lamina
