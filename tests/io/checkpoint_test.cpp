// Checkpoint files: every field survives a round trip bit for bit, a torn, corrupt or foreign
// file is refused with Error(Io), and Simulation refuses a checkpoint that does not fit its
// scene.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "lamina/core/error.hpp"
#include "lamina/core/hash.hpp"
#include "lamina/io/checkpoint.hpp"
#include "lamina/scene/scene_io.hpp"
#include "lamina/sim/simulation.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

constexpr std::size_t kHead = 8 + 4 + 8;  // magic, format version, payload size
constexpr std::size_t kTail = 8;          // checksum

template <class T>
bool same_bits(const T& a, const T& b) {
  static_assert(std::is_trivially_copyable<T>::value, "plain data only");
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

template <class M>
bool same_bits_matrix(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a.size() == 0 ||
          std::memcmp(a.data(), b.data(), sizeof(typename M::Scalar) * a.size()) == 0);
}

// Every field of a and b, with doubles compared by their bits (so −0, NaN payloads and
// subnormals must survive too).
void expect_same(const CheckpointData& a, const CheckpointData& b) {
  EXPECT_EQ(a.lamina_version, b.lamina_version);
  EXPECT_EQ(a.scene_hash, b.scene_hash);
  EXPECT_EQ(a.frame, b.frame);
  EXPECT_TRUE(same_bits(a.time, b.time));
  EXPECT_EQ(a.substeps_done, b.substeps_done);
  EXPECT_EQ(a.rng, b.rng);
  ASSERT_EQ(a.topology.size(), b.topology.size());
  for (std::size_t k = 0; k < a.topology.size(); ++k) {
    const TopologyOp &p = a.topology[k], &q = b.topology[k];
    SCOPED_TRACE("topology op " + std::to_string(k));
    EXPECT_EQ(p.kind, q.kind);
    EXPECT_TRUE(same_bits(p.max_edge, q.max_edge));
    EXPECT_TRUE(same_bits(p.shape_bound_b, q.shape_bound_b));
    EXPECT_TRUE(same_bits(p.sizing.h_max, q.sizing.h_max));
    EXPECT_TRUE(same_bits(p.sizing.h_min, q.sizing.h_min));
    EXPECT_TRUE(same_bits(p.sizing.gradation, q.sizing.gradation));
    ASSERT_EQ(p.sizing.seeds.size(), q.sizing.seeds.size());
    for (std::size_t s = 0; s < p.sizing.seeds.size(); ++s)
      EXPECT_TRUE(same_bits_matrix(p.sizing.seeds[s], q.sizing.seeds[s]));
    EXPECT_TRUE(same_bits_matrix(p.a, q.a));
    EXPECT_TRUE(same_bits_matrix(p.b, q.b));
    EXPECT_EQ(p.mask, q.mask);
    EXPECT_TRUE(same_bits(p.snap, q.snap));
    EXPECT_EQ(p.candidates, q.candidates);
  }
  EXPECT_TRUE(same_bits_matrix(a.mesh.X, b.mesh.X));
  EXPECT_TRUE(same_bits_matrix(a.mesh.F, b.mesh.F));
  EXPECT_EQ(a.mesh.vertex_id, b.mesh.vertex_id);
  ASSERT_EQ(a.mesh.edges.size(), b.mesh.edges.size());
  for (std::size_t k = 0; k < a.mesh.edges.size(); ++k) {
    EXPECT_EQ(a.mesh.edges[k].va, b.mesh.edges[k].va);
    EXPECT_EQ(a.mesh.edges[k].vb, b.mesh.edges[k].vb);
    EXPECT_EQ(a.mesh.edges[k].layer_mask, b.mesh.edges[k].layer_mask);
    EXPECT_EQ(a.mesh.edges[k].kind, b.mesh.edges[k].kind);
  }
  EXPECT_TRUE(same_bits_matrix(a.x, b.x));
  EXPECT_TRUE(same_bits_matrix(a.v, b.v));
  EXPECT_EQ(a.springs_alive, b.springs_alive);
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t k = 0; k < a.obstacles.size(); ++k) {
    EXPECT_TRUE(same_bits_matrix(a.obstacles[k].rotation, b.obstacles[k].rotation));
    EXPECT_TRUE(same_bits_matrix(a.obstacles[k].translation, b.obstacles[k].translation));
    EXPECT_TRUE(same_bits_matrix(a.obstacles[k].velocity, b.obstacles[k].velocity));
  }
  ASSERT_EQ(a.crack_arrivals.size(), b.crack_arrivals.size());
  for (std::size_t k = 0; k < a.crack_arrivals.size(); ++k) {
    EXPECT_EQ(a.crack_arrivals[k].layer, b.crack_arrivals[k].layer);
    EXPECT_EQ(a.crack_arrivals[k].vertex_id, b.crack_arrivals[k].vertex_id);
    EXPECT_TRUE(same_bits(a.crack_arrivals[k].time, b.crack_arrivals[k].time));
  }
}

// A small state touching every field: refinements and cuts in the log, all three edge kinds,
// two layers of four nodes, values whose bits are easy to lose (−0, subnormal, NaN, 2⁴⁰).
CheckpointData sample() {
  CheckpointData c;
  c.lamina_version = "0.3.1";
  c.scene_hash = "00ff13579bdf2468";
  c.frame = 12;
  c.time = 0.4;
  c.substeps_done = (std::int64_t{1} << 40) + 3;
  c.rng = {1, ~std::uint64_t{0}, std::uint64_t{1} << 63, 0x0123456789abcdefULL};
  TopologyOp refine;
  refine.max_edge = 0.03;
  refine.shape_bound_b = std::pow(std::sin(25.0 * M_PI / 180.0), 2);
  refine.sizing = SizingSpec{0.03, 0.005, 0.4, {Vec2(0.15, 0.2), Vec2(0.15, 0.15)}};
  TopologyOp cut;
  cut.kind = TopologyOp::Kind::Cut;
  cut.a = Vec2(0.1, 0.05);
  cut.b = Vec2(0.1234567, -0.0);
  cut.mask = 0b101;
  cut.snap = 1e-4;
  TopologyOp cut_all = cut;
  cut_all.mask = 0xffffffffu;
  cut_all.a = Vec2(std::numeric_limits<double>::denorm_min(), 1.0 / 3.0);
  TopologyOp plain_refine;  // no sizing seeds
  plain_refine.max_edge = 0.02;
  TopologyOp coarsen;
  coarsen.kind = TopologyOp::Kind::Coarsen;
  coarsen.candidates = {42, 17, std::int64_t{1} << 41};
  c.topology = {refine, cut, cut_all, plain_refine, coarsen};
  c.mesh.X.resize(4, 2);
  c.mesh.X << 0, 0, 0.3, 0, 0.3, 0.2, 0, 0.2;
  c.mesh.F.resize(2, 3);
  c.mesh.F << 0, 1, 2, 0, 2, 3;
  c.mesh.vertex_id = {0, 1, 7, std::int64_t{1} << 40};
  c.mesh.edges = {ConstrainedEdge{0, 1, 0, EdgeKind::Boundary},
                  ConstrainedEdge{0, 2, 0b11, EdgeKind::Cut},
                  ConstrainedEdge{2, 3, 0b10, EdgeKind::PreCut}};
  c.x.resize(8, 3);
  c.v.resize(8, 3);
  for (int n = 0; n < 8; ++n) {
    c.x.row(n) << 0.01 * n + 0.1, -0.2 + 1e-3 * n, 0.3 - 1.5e-4 * (n / 4);
    c.v.row(n) << std::sin(n), std::cos(n), -9.81 * n / 300.0;
  }
  c.x(1, 2) = -0.0;
  c.v(2, 0) = std::numeric_limits<double>::denorm_min();
  c.v(3, 1) = std::numeric_limits<double>::quiet_NaN();
  c.v(4, 2) = -std::numeric_limits<double>::infinity();
  c.springs_alive = {1, 0, 1, 1};
  ObstacleCheckpoint o1;
  o1.rotation = Eigen::AngleAxisd(0.3, Vec3(0, 0.6, 0.8)).toRotationMatrix();
  o1.translation = Vec3(0.05, 0, 0.35);
  o1.velocity = Vec3(0, 0, -2);
  ObstacleCheckpoint o2;
  o2.translation = Vec3(0, 0, 0.1);
  c.obstacles = {o1, o2};
  c.crack_arrivals = {{0, 7, 0.3999999999999999}, {1, std::int64_t{1} << 40, -0.0}};
  return c;
}

// Expects decoding to throw Error(Io) for "where" whose message contains `what`.
void expect_refused(const std::string& bytes, const std::string& what, const std::string& note) {
  try {
    decode_checkpoint(bytes, "ck.bin");
    ADD_FAILURE() << note << ": decoded without complaint";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io) << note;
    EXPECT_EQ(e.where(), "ck.bin") << note;
    EXPECT_NE(std::string(e.what()).find("bad checkpoint: " + what), std::string::npos)
        << note << ": " << e.what();
  }
}

// The payload wrapped as a file with a correct size and checksum, for tests of the parser
// behind the checksum.
std::string wrap(const std::string& payload) {
  std::string out("LAMINACK");
  const std::uint32_t format = kCheckpointFormat;
  const std::uint64_t size = payload.size(), hash = fnv1a64(payload);
  out.append(reinterpret_cast<const char*>(&format), sizeof format);
  out.append(reinterpret_cast<const char*>(&size), sizeof size);
  out += payload;
  out.append(reinterpret_cast<const char*>(&hash), sizeof hash);
  return out;
}

TEST(Checkpoint, EveryFieldSurvivesARoundTripBitForBit) {
  const CheckpointData c = sample();
  const std::string bytes = encode_checkpoint(c);
  const CheckpointData d = decode_checkpoint(bytes, "ck.bin");
  expect_same(c, d);
  // Encoding is a function of the state: the decoded copy writes the same bytes.
  EXPECT_EQ(encode_checkpoint(d), bytes);
  // The layout of the header: magic, version 2, payload size, payload, FNV-1a of the payload.
  ASSERT_GT(bytes.size(), kHead + kTail);
  EXPECT_EQ(bytes.substr(0, 8), "LAMINACK");
  EXPECT_EQ(wrap(bytes.substr(kHead, bytes.size() - kHead - kTail)), bytes);
}

TEST(Checkpoint, EmptyArraysRoundTrip) {
  const CheckpointData empty;
  const CheckpointData d = decode_checkpoint(encode_checkpoint(empty), "ck.bin");
  expect_same(empty, d);
  EXPECT_EQ(d.x.rows(), 0);
  EXPECT_EQ(d.mesh.F.rows(), 0);
  // Empty arrays next to full ones: a refinement without seeds, a mesh without edges, no
  // springs and no obstacles.
  CheckpointData c = sample();
  c.topology.resize(1);
  c.topology[0].sizing.seeds.clear();
  c.mesh.edges.clear();
  c.mesh.vertex_id.clear();
  c.springs_alive.clear();
  c.obstacles.clear();
  c.v.resize(0, 3);
  expect_same(c, decode_checkpoint(encode_checkpoint(c), "ck.bin"));
}

TEST(Checkpoint, EveryTruncationIsRefused) {
  const std::string bytes = encode_checkpoint(sample());
  for (std::size_t len = 0; len < bytes.size(); ++len)
    expect_refused(bytes.substr(0, len),
                   len < kHead + kTail ? "not a lamina checkpoint" : "torn (size does not match)",
                   "length " + std::to_string(len));
  expect_refused(bytes + '\0', "torn (size does not match)", "one byte too many");
}

TEST(Checkpoint, AFlippedByteAnywhereIsRefused) {
  const std::string bytes = encode_checkpoint(sample());
  for (std::size_t at = 0; at < bytes.size(); ++at) {
    for (unsigned char mask : {0xffu, 0x01u, 0x80u}) {
      // Format 3 with its lowest bit flipped reads as format 2, which this lamina also
      // reads: the payload then has bytes that format 2 does not have.
      const bool reads_as_two = at == 8 && mask == 0x01u;
      const char* what = at < 8         ? "not a lamina checkpoint"
                         : reads_as_two ? "trailing bytes"
                         : at < 12      ? "format version"
                         : at < kHead   ? "torn (size does not match)"
                                        : "corrupt (checksum does not match)";
      std::string bad = bytes;
      bad[at] = static_cast<char>(static_cast<unsigned char>(bad[at]) ^ mask);
      expect_refused(bad, what, "offset " + std::to_string(at) + ", mask " + std::to_string(mask));
    }
  }
}

TEST(Checkpoint, AnotherFormatVersionIsRefusedByNumber) {
  const std::string bytes = encode_checkpoint(sample());
  for (std::uint32_t version : {0u, 1u, 4u, 0x01000003u}) {
    std::string other = bytes;
    std::memcpy(&other[8], &version, sizeof version);
    expect_refused(other,
                   "format version " + std::to_string(version) + ", this lamina reads 2 to 3",
                   "version " + std::to_string(version));
  }
}

TEST(Checkpoint, AFormatTwoFileIsReadWithNoCrackArrivals) {
  // Format 2 is format 3 without the arrivals' count and entries at the payload's end.
  CheckpointData c = sample();
  c.crack_arrivals.clear();
  const std::string bytes = encode_checkpoint(c);
  const std::string payload = bytes.substr(kHead, bytes.size() - kHead - 8 - 8);
  std::string old("LAMINACK");
  const std::uint32_t format = 2;
  const std::uint64_t size = payload.size(), hash = fnv1a64(payload);
  old.append(reinterpret_cast<const char*>(&format), sizeof format);
  old.append(reinterpret_cast<const char*>(&size), sizeof size);
  old += payload;
  old.append(reinterpret_cast<const char*>(&hash), sizeof hash);
  const CheckpointData d = decode_checkpoint(old, "ck.bin");
  expect_same(c, d);
  // The same payload claiming format 3 lacks its arrivals.
  std::string claimed = old;
  const std::uint32_t three = 3;
  std::memcpy(&claimed[8], &three, sizeof three);
  EXPECT_THROW(decode_checkpoint(claimed, "ck.bin"), Error);
}

TEST(Checkpoint, MalformedPayloadBehindAValidChecksumIsRefused) {
  const std::string bytes = encode_checkpoint(sample());
  const std::string payload = bytes.substr(kHead, bytes.size() - kHead - kTail);
  expect_refused(wrap(payload + 'x'), "trailing bytes", "trailing byte");
  // Cut short by one double: the last arrival's time is not all there.
  expect_refused(wrap(payload.substr(0, payload.size() - 8)), "truncated", "short payload");
  // Cut inside the first string's length field.
  expect_refused(wrap(payload.substr(0, 5)), "truncated", "five bytes");
  CheckpointData c = sample();
  c.mesh.edges[1].kind = static_cast<EdgeKind>(3);
  expect_refused(encode_checkpoint(c), "unknown edge kind", "edge kind 3");
  c = sample();
  ASSERT_FALSE(c.topology.empty());
  c.topology[0].kind = static_cast<TopologyOp::Kind>(4);
  expect_refused(encode_checkpoint(c), "unknown topology change", "topology kind 4");
}

// A tiny two-layer scene with a notch and an obstacle, so that the checkpoint has springs,
// constrained edges and an obstacle pose (the sphere is out of reach of the falling sheet for
// the two frames simulated).
Scene tiny_scene() {
  return parse_scene(R"({
    "version": 1, "time": { "frames": 2 },
    "materials": { "paper": {} },
    "sheet": { "size": [0.1, 0.05], "notches": [[[0.05, 0.05], [0.05, 0.03]]],
               "layers": [ { "material": "paper" }, { "material": "paper" } ] },
    "mesh": { "max_edge": 0.025 },
    "obstacles": [ { "type": "sphere", "center": [0.05, 0.02, -0.1], "radius": 0.05 } ]
  })",
                     "tiny.json", test::source_dir() / "tests" / "scenes");
}

void expect_does_not_fit(const Scene& scene, const CheckpointData& c, const std::string& what) {
  try {
    Simulation sim(scene, c);
    ADD_FAILURE() << "restored a checkpoint that should be refused with: " << what;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    EXPECT_EQ(e.where(), "checkpoint");
    EXPECT_EQ(std::string(e.what()), "checkpoint: does not fit this scene: " + what);
  }
}

TEST(Checkpoint, RestoreOfAnUntouchedCheckpointContinuesBitForBit) {
  // One frame of falling first, so positions, velocities, time and frame are not the
  // initial ones; then the restored run and the original must take the next frame alike.
  const Scene scene = tiny_scene();
  Simulation sim(scene);
  sim.advance_frame();
  const CheckpointData c =
      decode_checkpoint(encode_checkpoint(sim.checkpoint(scene_fingerprint(scene))), "ck.bin");
  ASSERT_GT(c.springs_alive.size(), 0u);
  ASSERT_EQ(c.obstacles.size(), 1u);
  ASSERT_GT(c.mesh.edges.size(), 0u);
  ASSERT_GT(c.v.cwiseAbs().maxCoeff(), 0.1);  // falling at g/30 s ≈ 0.33 m/s
  Simulation back(scene, c);
  EXPECT_EQ(back.frame(), 1);
  EXPECT_TRUE(same_bits(back.time(), sim.time()));
  EXPECT_TRUE(same_bits_matrix(back.state().x, sim.state().x));
  EXPECT_TRUE(same_bits_matrix(back.state().v, sim.state().v));
  expect_same(back.checkpoint(scene_fingerprint(scene)), c);
  sim.advance_frame();
  back.advance_frame();
  EXPECT_TRUE(same_bits_matrix(back.state().x, sim.state().x));
  EXPECT_TRUE(same_bits_matrix(back.state().v, sim.state().v));
  EXPECT_TRUE(same_bits(back.time(), sim.time()));
}

TEST(Checkpoint, RestoreRefusesACheckpointThatDoesNotFitTheScene) {
  const Scene scene = tiny_scene();
  const CheckpointData good = Simulation(scene).checkpoint(scene_fingerprint(scene));
  const Eigen::Index N = good.x.rows();
  {
    CheckpointData c = good;
    c.x.conservativeResize(N - 1, 3);
    expect_does_not_fit(scene, c, "node count");
  }
  {
    CheckpointData c = good;
    c.v.conservativeResize(N + 1, 3);
    c.v.row(N).setZero();
    expect_does_not_fit(scene, c, "node count");
  }
  {
    CheckpointData c = good;
    c.springs_alive.pop_back();
    expect_does_not_fit(scene, c, "spring count");
    c.springs_alive.insert(c.springs_alive.end(), 2, 1);
    expect_does_not_fit(scene, c, "spring count");
  }
  {
    CheckpointData c = good;
    c.obstacles.push_back(c.obstacles.back());
    expect_does_not_fit(scene, c, "obstacle count");
  }
  const std::string other_mesh = "replaying its topology changes gave a different material mesh";
  {
    CheckpointData c = good;
    c.mesh.X(3, 1) = std::nextafter(c.mesh.X(3, 1), 1.0);  // one ulp on one coordinate
    expect_does_not_fit(scene, c, other_mesh);
  }
  {
    // The log replays to another triangulation than the one saved beside it.
    CheckpointData c = good;
    c.topology[0].max_edge *= 0.8;
    expect_does_not_fit(scene, c, other_mesh);
  }
  {
    CheckpointData c = good;
    c.mesh.edges.pop_back();
    expect_does_not_fit(scene, c, other_mesh);
  }
  {
    CheckpointData c = good;
    c.mesh.edges[1].layer_mask ^= 1u;
    expect_does_not_fit(scene, c, "constrained edge 1 differs");
  }
}

}  // namespace
}  // namespace lamina
