#include "lamina/mesh/mesh_change.hpp"

#include <array>
#include <tuple>

namespace lamina {
namespace {

std::array<int, 3> face_rows(const MaterialMesh& m, int f) {
  return {m.F(f, 0), m.F(f, 1), m.F(f, 2)};
}

}  // namespace

std::optional<MeshChange> mesh_change(const MaterialMesh& before, const MaterialMesh& after) {
  const int nv_old = before.num_vertices(), nv = after.num_vertices();
  if (nv < nv_old) return std::nullopt;
  for (int v = 0; v < nv_old; ++v) {
    const auto u = static_cast<std::size_t>(v);
    if (before.vertex_id[u] != after.vertex_id[u] || before.X(v, 0) != after.X(v, 0) ||
        before.X(v, 1) != after.X(v, 1))
      return std::nullopt;
  }
  MeshChange c;
  c.old_vertices = nv_old;
  c.old_face.assign(static_cast<std::size_t>(after.num_faces()), -1);
  c.new_face.assign(static_cast<std::size_t>(before.num_faces()), -1);
  c.touched.assign(static_cast<std::size_t>(nv), 0);
  for (int v = nv_old; v < nv; ++v) c.touched[static_cast<std::size_t>(v)] = 1;
  auto touch_face = [&c](const MaterialMesh& m, int f) {
    for (int k = 0; k < 3; ++k) c.touched[static_cast<std::size_t>(m.F(f, k))] = 1;
  };

  // Both face lists are sorted by their rows, and old rows keep their meaning: one merge.
  int i = 0, j = 0;
  while (i < before.num_faces() || j < after.num_faces()) {
    if (j == after.num_faces()) {
      touch_face(before, i++);
    } else if (i == before.num_faces()) {
      touch_face(after, j++);
    } else {
      const std::array<int, 3> a = face_rows(before, i), b = face_rows(after, j);
      if (a == b) {
        c.old_face[static_cast<std::size_t>(j)] = i;
        c.new_face[static_cast<std::size_t>(i)] = j;
        ++i;
        ++j;
      } else if (a < b) {
        touch_face(before, i++);
      } else {
        touch_face(after, j++);
      }
    }
  }

  // Constrained edges, sorted by (va, vb) in both: the ends of every one that differs.
  const auto& ea = before.edges;
  const auto& eb = after.edges;
  std::size_t p = 0, q = 0;
  auto touch_edge = [&c](const ConstrainedEdge& e) {
    c.touched[static_cast<std::size_t>(e.va)] = 1;
    c.touched[static_cast<std::size_t>(e.vb)] = 1;
  };
  while (p < ea.size() || q < eb.size()) {
    if (q == eb.size()) {
      touch_edge(ea[p++]);
    } else if (p == ea.size()) {
      touch_edge(eb[q++]);
    } else if (std::tie(ea[p].va, ea[p].vb) == std::tie(eb[q].va, eb[q].vb)) {
      if (ea[p].layer_mask != eb[q].layer_mask || ea[p].kind != eb[q].kind) touch_edge(eb[q]);
      ++p;
      ++q;
    } else if (std::tie(ea[p].va, ea[p].vb) < std::tie(eb[q].va, eb[q].vb)) {
      touch_edge(ea[p++]);
    } else {
      touch_edge(eb[q++]);
    }
  }
  for (char t : c.touched) c.num_touched += t;
  return c;
}

}  // namespace lamina
