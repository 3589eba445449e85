// Fuzz harness of the Gmsh reader (fem::read_gmsh, MSH 4.1 ASCII): the bytes are the file.
#include <sstream>
#include <string>

#include "fem/gmsh.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  pdamp::fuzz::refuse_cleanly([&] { pdamp::fem::read_gmsh(in, "fuzz.msh"); });
  return 0;
}
