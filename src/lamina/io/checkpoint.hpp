#pragma once
/// Checkpoints: the complete state of a run at the end of a frame, in a versioned binary
/// file with a checksum, so that a resumed run continues bit for bit and a torn or corrupt
/// file is recognised and skipped.
///
/// Layout (little-endian): magic "LAMINACK", u32 format version, u64 payload size, payload,
/// u64 FNV-1a hash of the payload. The payload starts with the lamina version and the
/// scene hash, then every array with its length.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/geometry/topology_op.hpp"
#include "lamina/mesh/crack_arrivals.hpp"
#include "lamina/mesh/material_mesh.hpp"

namespace lamina {

struct ObstacleCheckpoint {
  Mat3 rotation = Mat3::Identity();
  Vec3 translation = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
};

struct CheckpointData {
  std::string lamina_version;
  std::string scene_hash;  ///< of the resolved scene without time.frames
  int frame = 0;
  double time = 0.0;
  std::int64_t substeps_done = 0;
  std::array<std::uint64_t, 4> rng{};
  std::vector<TopologyOp> topology;
  MaterialMesh mesh;  ///< to verify the replay
  Points3 x, v;       ///< all nodes of all layers
  std::vector<std::uint8_t> springs_alive;
  std::vector<ObstacleCheckpoint> obstacles;
  CrackArrivals crack_arrivals;  ///< format 3 on; empty from a format 2 file
};

/// Format 2 added TopologyOp::candidates (coarsening), format 3 the crack arrivals. Format 2
/// files are still read.
constexpr std::uint32_t kCheckpointFormat = 3;
constexpr std::uint32_t kOldestCheckpointFormat = 2;

std::string encode_checkpoint(const CheckpointData& c);
/// Decodes bytes; throws Error(Io) naming `where` if the file is torn, corrupt or of another
/// format version.
CheckpointData decode_checkpoint(const std::string& bytes, const std::string& where);

}  // namespace lamina
