#pragma once
/// Reading Wavefront OBJ triangle meshes (mesh obstacles, DESIGN §5.3). It lives in geometry
/// rather than io so that physics and its tests can load meshes without the io module.
#include <filesystem>

#include "lamina/geometry/triangle_soup.hpp"

namespace lamina {

/// Reads the `v` and `f` statements of an OBJ file. Face corners may be `a`, `a/b`, `a//c`
/// or `a/b/c` (only the position index a is used; negative indices count back from the
/// last vertex defined so far); polygons are fan-triangulated from their first corner.
/// Comments (`#`), line continuations (`\`) and every other statement are skipped.
/// Throws Error(MissingInput) if the file does not exist, Error(Io) if it cannot be read,
/// Error(InvalidScene) with `where` = "file:line" for malformed content or a file with no
/// faces. Returns V |V|×3 and F |F|×3.
TriangleSoup read_obj(const std::filesystem::path& path);

}  // namespace lamina
