// Fuzz harness of the CSV readers: the bytes are one file, read as a packing file (its '#' header and its
// table), as a particle CSV, as a numeric series (monitor.csv and the like) and as a load curve.
#include "fuzz_support.hpp"
#include "io/csv_reader.hpp"
#include "io/dem_config.hpp"
#include "io/packing_files.hpp"
#include "io/structure_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const pdamp::fuzz::ScratchFolder scratch;
  const std::string file = scratch.write("fuzz.csv", data, size);
  using pdamp::fuzz::refuse_cleanly;
  refuse_cleanly([&] { pdamp::io::read_packing_header(file); });
  refuse_cleanly([&] { pdamp::io::read_packing_file(file); });
  refuse_cleanly([&] { pdamp::io::read_particle_csv(file); });
  refuse_cleanly([&] { pdamp::io::read_csv_table(file); });
  refuse_cleanly([&] { pdamp::io::read_curve_csv(file); });
  return 0;
}
