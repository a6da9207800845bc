#pragma once
/// The ParaView collection (`.pvd`) of a run: every `.vtu` written so far with its time and
/// layer, so ParaView opens the whole run, all layers animated, from one file.
#include <string>
#include <vector>

namespace lamina {

class PvdCollection {
 public:
  /// Lists `file` (a path relative to the .pvd) as part `layer` at time `time` (s).
  void add(double time, int layer, const std::string& file);
  /// The collection as XML: one `DataSet timestep part file` per entry, in the order added.
  /// Times use `%.9g`, so equal collections give equal bytes.
  std::string encode() const;
  std::size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    double time;
    int layer;
    std::string file;
  };
  std::vector<Entry> entries_;
};

}  // namespace lamina
