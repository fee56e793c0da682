// Fuzz target: the ground-motion record readers (seismic/io.h). The first byte picks the
// file's extension (format sniffing looks at it); the rest is the file. The file is read
// sniffed and then forced through every reader: each either returns a record or throws
// InputError; a record it returns has dt > 0 and finite samples, and its intensity
// measures are computed. Any other exception, a crash or a sanitizer report is a bug.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "embank/core/error.h"
#include "embank/seismic/intensity.h"
#include "embank/seismic/io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const char* const kExt[] = {".AT2", ".NS", ".EW", ".UD", ".V2", ".smc", ".txt", ".csv"};
  if (size == 0) return 0;
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() /
      ("embank_fuzz_record_" + std::to_string(::getpid()) + kExt[data[0] % (sizeof kExt / sizeof *kExt)]);
  {
    std::ofstream out(file, std::ios::binary);
    out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  for (const char* format : {"", "peer-at2", "knet", "cosmos-v2", "usgs-smc", "text", "csv"}) {
    embank::seismic::ReadOptions opt;
    opt.format = format;
    if (std::string(format) == "text") opt.dt = 0.01;
    try {
      const embank::seismic::Record rec = embank::seismic::read_record(file, opt);
      if (!(rec.dt > 0.0) || !std::isfinite(rec.dt)) std::abort();
      for (double a : rec.accel)
        if (!std::isfinite(a)) std::abort();
      if (!rec.accel.empty() && rec.accel.size() < 100000) embank::seismic::intensity_measures(rec);
    } catch (const embank::InputError&) {
    }
  }
  std::error_code ec;
  std::filesystem::remove(file, ec);
  return 0;
}
