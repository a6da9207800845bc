#pragma once
/// A plain indexed triangle mesh in 3-D, as read from an OBJ file: no connectivity, no
/// guarantees about orientation or closedness (the consumer checks what it needs).
#include "lamina/core/types.hpp"

namespace lamina {

struct TriangleSoup {
  Points3 V;    ///< |V|×3 vertex positions
  Triangles F;  ///< |F|×3 vertex indices into V, in the file's winding order
};

}  // namespace lamina
