#include "io/vtu.hpp"

#include <fmt/format.h>

#include <algorithm>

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

void Base64Writer::write(const void* data, std::size_t size) {
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  while (n_carry_ > 0 && n_carry_ < 3 && size > 0) carry_[n_carry_++] = *bytes++, --size;
  if (n_carry_ == 3) {
    out_ << base64_encode(carry_, 3);
    n_carry_ = 0;
  }
  constexpr std::size_t kBlock = 3 * 16384;  // whole groups, encoded a block at a time
  while (size >= 3) {
    const std::size_t n = std::min(kBlock, size - size % 3);
    out_ << base64_encode(bytes, n);
    bytes += n, size -= n;
  }
  while (size > 0) carry_[n_carry_++] = *bytes++, --size;
}

void Base64Writer::finish() {
  if (n_carry_ > 0) out_ << base64_encode(carry_, n_carry_);
  n_carry_ = 0;
}

namespace {

/// A binary DataArray body: a UInt64 byte count followed by the raw little-endian values, base64-encoded as
/// one stream. `count` values of type T come from `fill(first, n, buffer)`, a block at a time, so that values
/// made on the fly (the particles' vertex cells) are never stored whole.
template <typename T, typename Fill>
void encoded(std::ostream& out, std::size_t count, Fill fill) {
  Base64Writer base64(out);
  const std::uint64_t bytes = count * sizeof(T);
  base64.write(&bytes, sizeof(bytes));
  constexpr std::size_t kBlock = 8192;
  std::vector<T> buffer(std::min(count, kBlock));
  for (std::size_t first = 0; first < count; first += kBlock) {
    const std::size_t n = std::min(kBlock, count - first);
    fill(first, n, buffer.data());
    base64.write(buffer.data(), n * sizeof(T));
  }
  base64.finish();
}

template <typename T>
void encoded(std::ostream& out, const std::vector<T>& values) {
  Base64Writer base64(out);
  const std::uint64_t bytes = values.size() * sizeof(T);
  base64.write(&bytes, sizeof(bytes));
  base64.write(values.data(), bytes);
  base64.finish();
}

void check_field(const VtuField& field, std::size_t expected_count) {
  if (field.values.size() != expected_count * static_cast<std::size_t>(field.components)) {
    throw Error(fmt::format("VTU field {}: {} values for {} entries of {} components", field.name,
                            field.values.size(), expected_count, field.components));
  }
}

void data_array(std::ostream& out, const VtuField& field) {
  out << fmt::format(
      "        <DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"binary\">\n",
      field.name, field.components);
  out << "          ";
  encoded(out, field.values);
  out << "\n        </DataArray>\n";
}

}  // namespace

void write_vtu(const std::string& path, const std::vector<Vec3>& points, const VtuCells& given_cells,
               const std::vector<VtuField>& point_data, const std::vector<VtuField>& cell_data) {
  // Without cells every point is a vertex cell: connectivity k, offset k + 1, type 1, made block by block.
  const bool vertices = given_cells.types.empty();
  const std::size_t n_cells = vertices ? points.size() : given_cells.types.size();
  // Every field checked before the file exists, so that a bad one leaves no file behind.
  for (const VtuField& f : point_data) check_field(f, points.size());
  for (const VtuField& f : cell_data) check_field(f, n_cells);
  write_file(path, [&](std::ostream& out) {
    out << "<?xml version=\"1.0\"?>\n";
    out << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
           "header_type=\"UInt64\">\n";
    out << "  <UnstructuredGrid>\n";
    out << fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", points.size(), n_cells);
    out << "      <PointData>\n";
    for (const VtuField& f : point_data) data_array(out, f);
    out << "      </PointData>\n      <CellData>\n";
    for (const VtuField& f : cell_data) data_array(out, f);
    out << "      </CellData>\n      <Points>\n";
    out << "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">\n          ";
    encoded<double>(out, 3 * points.size(), [&points](std::size_t first, std::size_t n, double* to) {
      for (std::size_t k = 0; k < n; ++k) to[k] = points[(first + k) / 3][static_cast<int>((first + k) % 3)];
    });
    out << "\n        </DataArray>\n      </Points>\n";
    out << "      <Cells>\n";
    out << "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"binary\">\n          ";
    if (vertices) {
      encoded<std::int64_t>(out, n_cells, [](std::size_t first, std::size_t n, std::int64_t* to) {
        for (std::size_t k = 0; k < n; ++k) to[k] = static_cast<std::int64_t>(first + k);
      });
    } else {
      encoded(out, given_cells.connectivity);
    }
    out << "\n        </DataArray>\n";
    out << "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"binary\">\n          ";
    if (vertices) {
      encoded<std::int64_t>(out, n_cells, [](std::size_t first, std::size_t n, std::int64_t* to) {
        for (std::size_t k = 0; k < n; ++k) to[k] = static_cast<std::int64_t>(first + k + 1);
      });
    } else {
      encoded(out, given_cells.offsets);
    }
    out << "\n        </DataArray>\n";
    out << "        <DataArray type=\"UInt8\" Name=\"types\" format=\"binary\">\n          ";
    if (vertices) {
      encoded<std::uint8_t>(out, n_cells,
                            [](std::size_t, std::size_t n, std::uint8_t* to) { std::fill(to, to + n, 1); });
    } else {
      encoded(out, given_cells.types);
    }
    out << "\n        </DataArray>\n";
    out << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  });
}

void PvdCollection::add(double time, const std::string& file, int part) {
  entries_.push_back({time, file, part});
}

void write_pvtu(const std::string& path, const std::vector<VtuField>& point_data,
                const std::vector<std::string>& pieces) {
  std::string out =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" "
      "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <PUnstructuredGrid GhostLevel=\"0\">\n"
      "    <PPointData>\n";
  for (const VtuField& f : point_data) {
    out += fmt::format("      <PDataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\"/>\n", f.name,
                       f.components);
  }
  out +=
      "    </PPointData>\n    <PPoints>\n      <PDataArray type=\"Float64\" NumberOfComponents=\"3\"/>\n"
      "    </PPoints>\n    <PCells>\n      <PDataArray type=\"Int64\" Name=\"connectivity\"/>\n"
      "      <PDataArray type=\"Int64\" Name=\"offsets\"/>\n      <PDataArray type=\"UInt8\" "
      "Name=\"types\"/>\n"
      "    </PCells>\n";
  for (const std::string& piece : pieces) out += fmt::format("    <Piece Source=\"{}\"/>\n", piece);
  out += "  </PUnstructuredGrid>\n</VTKFile>\n";
  write_text_file(path, out);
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
