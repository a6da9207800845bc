#pragma once
/// VTK XML UnstructuredGrid export of a layer frame (scene `output.formats` "vtu"), for
/// ParaView and other VTK tools: the world mesh with the fields lamina computes on it.
#include <string>

#include "lamina/core/types.hpp"
#include "lamina/io/ply.hpp"

namespace lamina {

/// Von Mises equivalent stress of a plane stress state s = (σ_uu, σ_vv, σ_uv), Pa:
/// √(σ_uu² − σ_uu σ_vv + σ_vv² + 3 σ_uv²). Invariant under rotations of the material frame.
double plane_stress_von_mises(const Vec3& s);

/// Encodes a layer frame as an ASCII `.vtu` file: Points (|N|×3 world positions), Cells
/// (triangles, VTK type 5), PointData `velocity` (3 components) and `uv` (material
/// coordinates, 2), CellData `stress` (σ_uu, σ_vv, σ_uv in Pa), `von_mises` (Pa) and `layer`
/// (Int32, = `layer`), and FieldData `TimeValue` (= `time`, s) so a bare file series also
/// carries its times. ASCII with `%.9g` numbers: equal frames give equal bytes, and the files
/// can be read and diffed without VTK.
std::string encode_layer_vtu(const LayerFrame& frame, int layer, double time);

}  // namespace lamina
