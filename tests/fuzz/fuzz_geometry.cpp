// Fuzz target: the .geo / .geo_unrolled / .msh import through gmsh (geometry/gmsh_model.h).
// The first byte picks the extension; the rest is the file. open_model_file and
// extract_model either give a section model or throw InputError. The sampling spacing is
// a fraction of the model's bounding box, so that a large model is not a slow input.
// Any other exception, a crash or a sanitizer report is a bug (ours or gmsh's).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <gmsh.h>

#include "embank/core/error.h"
#include "embank/geometry/gmsh_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const char* const kExt[] = {".geo", ".geo_unrolled", ".msh"};
  if (size == 0) return 0;
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("embank_fuzz_geometry_" + std::to_string(::getpid()) + kExt[data[0] % 3]);
  {
    std::ofstream out(file, std::ios::binary);
    out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  try {
    const embank::geometry::GmshSession gmsh_open;  // gmsh initialised for this input
    embank::geometry::open_model_file(file, "geometry.file");
    double x0 = 0, y0 = 0, z0 = 0, x1 = 0, y1 = 0, z1 = 0;
    try {
      gmsh::model::getBoundingBox(-1, -1, x0, y0, z0, x1, y1, z1);
    } catch (const std::string&) {  // gmsh's error (embank's gmsh calls make it an InputError)
      throw embank::InputError(file.string(), 0, "geometry.file", "no bounding box");
    }
    const double diag = std::hypot(x1 - x0, y1 - y0);
    if (std::isfinite(diag) && diag > 0.0 && diag < 1e6)
      embank::geometry::extract_model(file.string(), "geometry.file", std::max(diag / 200.0, 1e-3));
  } catch (const embank::InputError&) {
  }
  std::error_code ec;
  std::filesystem::remove(file, ec);
  return 0;
}
