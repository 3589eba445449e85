#pragma once
// ParaView output: VTK XML unstructured grids (.vtu) with base64-encoded binary arrays, and PVD collections
// that tie snapshots to their times. Particles are written as vertex cells; meshes as hexahedra or quads.
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "core/archive.hpp"
#include "core/vec3.hpp"

namespace pdamp::io {

/// One data array: `components` values per point (or cell), stored point after point.
struct VtuField {
  std::string name;
  int components = 1;
  std::vector<double> values;
};

struct VtuCells {
  std::vector<std::int64_t> connectivity;
  std::vector<std::int64_t> offsets;  ///< end of each cell in connectivity
  std::vector<std::uint8_t> types;    ///< VTK cell types: 1 vertex, 9 quad, 12 hexahedron
};

/// Writes points with cells and point/cell data. With empty cells, every point becomes a vertex cell.
void write_vtu(const std::string& path, const std::vector<Vec3>& points, const VtuCells& cells,
               const std::vector<VtuField>& point_data, const std::vector<VtuField>& cell_data = {});

/// A parallel collection (.pvtu) of the VTU pieces `pieces` (paths relative to the .pvtu's folder), each with
/// the point arrays named in `point_data` (Float64, as write_vtu writes them; their values are not used).
void write_pvtu(const std::string& path, const std::vector<VtuField>& point_data,
                const std::vector<std::string>& pieces);

/// A time series of VTU files; write() rewrites the .pvd so that it is valid after every snapshot.
class PvdCollection {
 public:
  explicit PvdCollection(std::string path) : path_(std::move(path)) {}
  /// `file` relative to the .pvd's folder; `part` separates data sets shown together (particles 0, mesh 1).
  void add(double time, const std::string& file, int part = 0);
  void write() const;
  /// The entries so far, for a checkpoint; load() takes them back in a resumed run.
  void save(ArchiveWriter& a, const std::string& name) const {
    std::vector<double> times;
    std::vector<std::int32_t> parts;
    std::vector<std::string> files;
    for (const Entry& e : entries_) times.push_back(e.time), parts.push_back(e.part), files.push_back(e.file);
    a(name + ".times", times), a(name + ".parts", parts), a(name + ".files", files);
  }
  void load(ArchiveReader& a, const std::string& name) {
    std::vector<double> times;
    std::vector<std::int32_t> parts;
    std::vector<std::string> files;
    a(name + ".times", times), a(name + ".parts", parts), a(name + ".files", files);
    if (times.size() != parts.size() || times.size() != files.size())
      a.fail("{}: inconsistent entries", name);
    entries_.clear();
    for (std::size_t k = 0; k < times.size(); ++k) entries_.push_back({times[k], files[k], parts[k]});
  }

 private:
  struct Entry {
    double time;
    std::string file;
    int part;
  };
  std::string path_;
  std::vector<Entry> entries_;
};

std::string base64_encode(const std::uint8_t* data, std::size_t size);

/// Base64 of a byte stream, written to `out` as it comes: whole groups of three bytes are encoded at once and
/// up to two wait for the next call; finish() pads the last group. Its output is base64_encode of all the
/// bytes given, so that a snapshot never needs its whole text in memory.
class Base64Writer {
 public:
  explicit Base64Writer(std::ostream& out) : out_(out) {}
  void write(const void* data, std::size_t size);
  void finish();

 private:
  std::ostream& out_;
  std::uint8_t carry_[3] = {0, 0, 0};
  std::size_t n_carry_ = 0;
};

}  // namespace pdamp::io
