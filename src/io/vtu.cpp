#include "io/vtu.hpp"

#include <fmt/format.h>

#include <cstring>

#include "core/error.hpp"
#include "io/json.hpp"

namespace pdamp::io {

std::string base64_encode(const std::uint8_t* data, std::size_t size) {
  static constexpr char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  std::size_t k = 0;
  for (; k + 2 < size; k += 3) {
    const std::uint32_t v = (data[k] << 16) | (data[k + 1] << 8) | data[k + 2];
    out += alphabet[(v >> 18) & 63];
    out += alphabet[(v >> 12) & 63];
    out += alphabet[(v >> 6) & 63];
    out += alphabet[v & 63];
  }
  if (k < size) {
    std::uint32_t v = data[k] << 16;
    if (k + 1 < size) v |= data[k + 1] << 8;
    out += alphabet[(v >> 18) & 63];
    out += alphabet[(v >> 12) & 63];
    out += k + 1 < size ? alphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

namespace {

/// A binary DataArray body: a UInt64 byte count followed by the raw little-endian values, base64-encoded.
template <typename T>
std::string encoded(const std::vector<T>& values) {
  const std::uint64_t bytes = values.size() * sizeof(T);
  std::vector<std::uint8_t> buffer(sizeof(bytes) + bytes);
  std::memcpy(buffer.data(), &bytes, sizeof(bytes));
  if (bytes) std::memcpy(buffer.data() + sizeof(bytes), values.data(), bytes);
  return base64_encode(buffer.data(), buffer.size());
}

void data_array(std::string& out, const VtuField& field, std::size_t expected_count) {
  if (field.values.size() != expected_count * static_cast<std::size_t>(field.components)) {
    throw Error(fmt::format("VTU field {}: {} values for {} entries of {} components", field.name,
                            field.values.size(), expected_count, field.components));
  }
  out += fmt::format(
      "        <DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"binary\">\n",
      field.name, field.components);
  out += "          " + encoded(field.values) + "\n        </DataArray>\n";
}

}  // namespace

void write_vtu(const std::string& path, const std::vector<Vec3>& points, const VtuCells& given_cells,
               const std::vector<VtuField>& point_data, const std::vector<VtuField>& cell_data) {
  VtuCells vertex_cells;
  const VtuCells* cells = &given_cells;
  if (given_cells.types.empty()) {
    for (std::size_t k = 0; k < points.size(); ++k) {
      vertex_cells.connectivity.push_back(static_cast<std::int64_t>(k));
      vertex_cells.offsets.push_back(static_cast<std::int64_t>(k + 1));
      vertex_cells.types.push_back(1);
    }
    cells = &vertex_cells;
  }
  std::vector<double> coordinates;
  coordinates.reserve(3 * points.size());
  for (const Vec3& p : points) {
    coordinates.push_back(p.x);
    coordinates.push_back(p.y);
    coordinates.push_back(p.z);
  }
  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out +=
      "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n";
  out += "  <UnstructuredGrid>\n";
  out += fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", points.size(),
                     cells->types.size());
  out += "      <PointData>\n";
  for (const VtuField& f : point_data) data_array(out, f, points.size());
  out += "      </PointData>\n      <CellData>\n";
  for (const VtuField& f : cell_data) data_array(out, f, cells->types.size());
  out += "      </CellData>\n      <Points>\n";
  out += "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">\n";
  out += "          " + encoded(coordinates) + "\n        </DataArray>\n      </Points>\n";
  out += "      <Cells>\n";
  out += "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"binary\">\n          " +
         encoded(cells->connectivity) + "\n        </DataArray>\n";
  out += "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"binary\">\n          " +
         encoded(cells->offsets) + "\n        </DataArray>\n";
  out += "        <DataArray type=\"UInt8\" Name=\"types\" format=\"binary\">\n          " +
         encoded(cells->types) + "\n        </DataArray>\n";
  out += "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  write_text_file(path, out);
}

void PvdCollection::add(double time, const std::string& file, int part) {
  entries_.push_back({time, file, part});
}

void PvdCollection::write() const {
  std::string out =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n";
  out += "  <Collection>\n";
  for (const Entry& e : entries_) {
    out += fmt::format("    <DataSet timestep=\"{:.9g}\" group=\"\" part=\"{}\" file=\"{}\"/>\n", e.time,
                       e.part, e.file);
  }
  out += "  </Collection>\n</VTKFile>\n";
  write_text_file(path_, out);
}

}  // namespace pdamp::io
