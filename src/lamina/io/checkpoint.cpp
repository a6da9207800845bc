#include "lamina/io/checkpoint.hpp"

#include <cstring>

#include "lamina/core/error.hpp"
#include "lamina/core/hash.hpp"

namespace lamina {
namespace {

constexpr char kMagic[8] = {'L', 'A', 'M', 'I', 'N', 'A', 'C', 'K'};

/// memcpy for arrays that may be empty: an empty std::vector or Eigen matrix may hold a null
/// pointer, and memcpy's arguments must never be null, even for zero bytes.
void copy_bytes(void* to, const void* from, std::size_t bytes) {
  if (bytes > 0) std::memcpy(to, from, bytes);
}

class Writer {
 public:
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable<T>::value, "plain data only");
    out.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    out += s;
  }
  template <class T>
  void raw(const T* data, std::size_t count) {
    pod<std::uint64_t>(count);
    out.append(reinterpret_cast<const char*>(data), count * sizeof(T));
  }
  std::string out;
};

class Reader {
 public:
  Reader(const std::string& bytes, std::size_t pos, std::size_t end, const std::string& where)
      : b_(bytes), pos_(pos), end_(end), where_(where) {}
  template <class T>
  T pod() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    need(n);
    std::string s = b_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  template <class T>
  std::vector<T> raw() {
    const auto n = pod<std::uint64_t>();
    if (n > (end_ - pos_) / sizeof(T)) fail("array longer than the file");
    std::vector<T> v(n);
    copy_bytes(v.data(), b_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  /// A fixed-size Eigen matrix written with raw().
  template <class M>
  M fixed() {
    const std::vector<double> d = raw<double>();
    M m;
    if (d.size() != static_cast<std::size_t>(m.size()))
      fail("fixed-size array has the wrong length");
    copy_bytes(m.data(), d.data(), d.size() * sizeof(double));
    return m;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(ErrorKind::Io, where_, "bad checkpoint: " + what);
  }
  bool done() const { return pos_ == end_; }

 private:
  void need(std::size_t n) const {
    if (n > end_ - pos_) fail("truncated");
  }
  const std::string& b_;
  std::size_t pos_, end_;
  std::string where_;
};

void put_points(Writer& w, const double* data, Eigen::Index rows, int cols) {
  w.pod<std::int64_t>(rows);
  w.pod<std::int32_t>(cols);
  w.raw(data, static_cast<std::size_t>(rows * cols));
}

template <class M>
M get_points(Reader& r, int cols) {
  const auto rows = r.pod<std::int64_t>();
  if (r.pod<std::int32_t>() != cols) r.fail("array has the wrong width");
  const std::vector<double> d = r.raw<double>();
  // Compared by division so that a hostile row count cannot overflow the product.
  if (rows < 0 || d.size() % static_cast<std::size_t>(cols) != 0 ||
      d.size() / static_cast<std::size_t>(cols) != static_cast<std::uint64_t>(rows))
    r.fail("array size mismatch");
  M m(rows, cols);
  copy_bytes(m.data(), d.data(), d.size() * sizeof(double));
  return m;
}

/// Bytes before the payload: the magic, the format version and the payload's size.
constexpr std::size_t kHeadBytes = sizeof kMagic + sizeof(std::uint32_t) + sizeof(std::uint64_t);

/// The checked size of a checkpoint's payload and its format version: the magic, the format
/// version, the size and the checksum of `bytes` must all match, else it throws naming
/// `where`.
std::pair<std::uint64_t, std::uint32_t> checked_payload(const std::string& bytes,
                                                        const std::string& where) {
  auto fail = [&](const std::string& what) {
    throw Error(ErrorKind::Io, where, "bad checkpoint: " + what);
  };
  if (bytes.size() < kHeadBytes + sizeof(std::uint64_t) ||
      std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    fail("not a lamina checkpoint");
  std::uint32_t format;
  std::uint64_t size, hash;
  std::memcpy(&format, bytes.data() + sizeof kMagic, sizeof format);
  std::memcpy(&size, bytes.data() + sizeof kMagic + sizeof format, sizeof size);
  if (format < kOldestCheckpointFormat || format > kCheckpointFormat)
    fail("format version " + std::to_string(format) + ", this lamina reads " +
         std::to_string(kOldestCheckpointFormat) + " to " + std::to_string(kCheckpointFormat));
  if (size != bytes.size() - kHeadBytes - sizeof hash) fail("torn (size does not match)");
  std::memcpy(&hash, bytes.data() + kHeadBytes + size, sizeof hash);
  if (hash != fnv1a64(std::string_view(bytes).substr(kHeadBytes, size)))
    fail("corrupt (checksum does not match)");
  return {size, format};
}

/// One topology change, as encode_checkpoint writes it.
TopologyOp read_topology_op(Reader& r) {
  TopologyOp op;
  const auto kind = r.pod<std::uint8_t>();
  if (kind > static_cast<std::uint8_t>(TopologyOp::Kind::Coarsen))
    r.fail("unknown topology change");
  op.kind = static_cast<TopologyOp::Kind>(kind);
  op.max_edge = r.pod<double>();
  op.shape_bound_b = r.pod<double>();
  op.sizing.h_max = r.pod<double>();
  op.sizing.h_min = r.pod<double>();
  op.sizing.gradation = r.pod<double>();
  const std::vector<double> seeds = r.raw<double>();
  if (seeds.size() % 2 != 0) r.fail("odd seed array");
  for (std::size_t i = 0; i < seeds.size(); i += 2)
    op.sizing.seeds.emplace_back(seeds[i], seeds[i + 1]);
  op.a = r.fixed<Vec2>();
  op.b = r.fixed<Vec2>();
  op.mask = r.pod<std::uint32_t>();
  op.snap = r.pod<double>();
  op.candidates = r.raw<std::int64_t>();
  return op;
}

/// The material mesh (positions, faces, stable ids, constrained edges), as encode_checkpoint
/// writes it.
MaterialMesh read_material_mesh(Reader& r) {
  MaterialMesh mesh;
  mesh.X = get_points<Points2>(r, 2);
  const auto faces = r.pod<std::int64_t>();
  const std::vector<int> F = r.raw<int>();
  if (faces < 0 || F.size() % 3 != 0 || F.size() / 3 != static_cast<std::uint64_t>(faces))
    r.fail("face array size mismatch");
  mesh.F.resize(faces, 3);
  copy_bytes(mesh.F.data(), F.data(), F.size() * sizeof(int));
  mesh.vertex_id = r.raw<std::int64_t>();
  const auto edges = r.pod<std::uint64_t>();
  for (std::uint64_t k = 0; k < edges; ++k) {
    ConstrainedEdge e;
    e.va = r.pod<std::int32_t>();
    e.vb = r.pod<std::int32_t>();
    e.layer_mask = r.pod<std::uint32_t>();
    const auto kind = r.pod<std::uint8_t>();
    if (kind > static_cast<std::uint8_t>(EdgeKind::PreCut)) r.fail("unknown edge kind");
    e.kind = static_cast<EdgeKind>(kind);
    mesh.edges.push_back(e);
  }
  return mesh;
}

}  // namespace

std::string encode_checkpoint(const CheckpointData& c) {
  Writer w;
  w.str(c.lamina_version);
  w.str(c.scene_hash);
  w.pod<std::int32_t>(c.frame);
  w.pod<double>(c.time);
  w.pod<std::int64_t>(c.substeps_done);
  for (std::uint64_t s : c.rng) w.pod(s);
  w.pod<std::uint64_t>(c.topology.size());
  for (const TopologyOp& op : c.topology) {
    w.pod<std::uint8_t>(static_cast<std::uint8_t>(op.kind));
    w.pod(op.max_edge);
    w.pod(op.shape_bound_b);
    w.pod(op.sizing.h_max);
    w.pod(op.sizing.h_min);
    w.pod(op.sizing.gradation);
    std::vector<double> seeds;
    for (const Vec2& p : op.sizing.seeds) seeds.insert(seeds.end(), {p.x(), p.y()});
    w.raw(seeds.data(), seeds.size());
    for (const Vec2& p : {op.a, op.b}) w.raw(p.data(), 2);
    w.pod(op.mask);
    w.pod(op.snap);
    w.raw(op.candidates.data(), op.candidates.size());
  }
  put_points(w, c.mesh.X.data(), c.mesh.X.rows(), 2);
  w.pod<std::int64_t>(c.mesh.F.rows());
  w.raw(c.mesh.F.data(), static_cast<std::size_t>(c.mesh.F.size()));
  w.raw(c.mesh.vertex_id.data(), c.mesh.vertex_id.size());
  // Field by field: the struct's padding bytes are not initialised and would make two
  // identical states write different files.
  w.pod<std::uint64_t>(c.mesh.edges.size());
  for (const ConstrainedEdge& e : c.mesh.edges) {
    w.pod<std::int32_t>(e.va);
    w.pod<std::int32_t>(e.vb);
    w.pod<std::uint32_t>(e.layer_mask);
    w.pod<std::uint8_t>(static_cast<std::uint8_t>(e.kind));
  }
  put_points(w, c.x.data(), c.x.rows(), 3);
  put_points(w, c.v.data(), c.v.rows(), 3);
  w.raw(c.springs_alive.data(), c.springs_alive.size());
  w.pod<std::uint64_t>(c.obstacles.size());
  for (const ObstacleCheckpoint& o : c.obstacles) {
    w.raw(o.rotation.data(), 9);
    w.raw(o.translation.data(), 3);
    w.raw(o.velocity.data(), 3);
  }
  w.pod<std::uint64_t>(c.crack_arrivals.size());
  for (const CrackArrival& a : c.crack_arrivals) {
    w.pod<std::int32_t>(a.layer);
    w.pod<std::int64_t>(a.vertex_id);
    w.pod<double>(a.time);
  }

  std::string out(kMagic, sizeof kMagic);
  const std::uint32_t format = kCheckpointFormat;
  const std::uint64_t size = w.out.size(), hash = fnv1a64(w.out);
  out.append(reinterpret_cast<const char*>(&format), sizeof format);
  out.append(reinterpret_cast<const char*>(&size), sizeof size);
  out += w.out;
  out.append(reinterpret_cast<const char*>(&hash), sizeof hash);
  return out;
}

CheckpointData decode_checkpoint(const std::string& bytes, const std::string& where) {
  const auto [size, format] = checked_payload(bytes, where);

  Reader r(bytes, kHeadBytes, kHeadBytes + size, where);
  CheckpointData c;
  c.lamina_version = r.str();
  c.scene_hash = r.str();
  c.frame = r.pod<std::int32_t>();
  c.time = r.pod<double>();
  c.substeps_done = r.pod<std::int64_t>();
  for (auto& s : c.rng) s = r.pod<std::uint64_t>();
  const auto ops = r.pod<std::uint64_t>();
  for (std::uint64_t k = 0; k < ops; ++k) c.topology.push_back(read_topology_op(r));
  c.mesh = read_material_mesh(r);
  c.x = get_points<Points3>(r, 3);
  c.v = get_points<Points3>(r, 3);
  c.springs_alive = r.raw<std::uint8_t>();
  const auto obstacles = r.pod<std::uint64_t>();
  for (std::uint64_t k = 0; k < obstacles; ++k) {
    ObstacleCheckpoint o;
    o.rotation = r.fixed<Mat3>();
    o.translation = r.fixed<Vec3>();
    o.velocity = r.fixed<Vec3>();
    c.obstacles.push_back(o);
  }
  if (format >= 3) {
    const auto arrivals = r.pod<std::uint64_t>();
    for (std::uint64_t k = 0; k < arrivals; ++k) {
      CrackArrival a;
      a.layer = r.pod<std::int32_t>();
      a.vertex_id = r.pod<std::int64_t>();
      a.time = r.pod<double>();
      c.crack_arrivals.push_back(a);
    }
  }
  if (!r.done()) r.fail("trailing bytes");
  return c;
}

}  // namespace lamina
