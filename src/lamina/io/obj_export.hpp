#pragma once
/// Wavefront OBJ export of a layer frame (scene `output.formats` "obj"): the world mesh with
/// the material coordinates as texture coordinates, and a one-material MTL in the layer's
/// colour, so the torn sheet opens in any 3D tool with its texture mapping intact.
#include <string>

#include "lamina/core/types.hpp"
#include "lamina/io/ply.hpp"

namespace lamina {

/// Encodes a layer frame as OBJ text: `mtllib mtl_file`, `usemtl material_name`, one `v x y z`
/// and one `vt s t` per node, one `f a/a b/b c/c` per face (1-based; vertex and texture
/// indices coincide). The texture coordinates are the material coordinates mapped to [0, 1]:
/// (uv − uv_min) / uv_size per axis, with uv_min and uv_size the sheet's bounding box in
/// material space; a non-positive size component is taken as 1. No normals are written:
/// faces of a torn sheet are shaded flat, and viewers compute them from the winding.
/// Numbers use `%.9g`, so equal frames give equal bytes.
std::string encode_layer_obj(const LayerFrame& frame, const std::string& mtl_file,
                             const std::string& material_name, const Vec2& uv_min,
                             const Vec2& uv_size);

/// Encodes an MTL file holding the single material `material_name` with diffuse colour
/// `rgb` (linear, [0, 1]) and no specular highlight. A non-empty `texture_map` (a path
/// relative to the MTL) becomes its `map_Kd`, with a white Kd so viewers that multiply the
/// two show the image's own colours.
std::string encode_layer_mtl(const std::string& material_name, const Vec3& rgb,
                             const std::string& texture_map = "");

}  // namespace lamina
