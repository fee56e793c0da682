#pragma once
// Reading and writing ground-motion records. Implemented in seismic/src/io.cpp.

#include <filesystem>
#include <optional>
#include <string>

#include "embank/seismic/record.h"

namespace embank::seismic {

struct ReadOptions {
  std::string format;                 ///< empty: sniffed; else "peer-at2", "knet", "cosmos-v2", "usgs-smc", "text", "csv"
  std::optional<AccelUnit> unit;      ///< override the unit (plain text/CSV have none in the file)
  std::optional<double> dt;           ///< [s] sample interval for one-value-per-line text
  std::string component;              ///< K-NET/KiK-net and multi-component files: which one
};

/// Reads a record in any supported format, converts it to m/s2 and fills the metadata.
/// Throws InputError naming the file, the line and what was expected for a missing file,
/// an unknown layout, NPTS that does not match the data, non-numeric values, dt <= 0 or a
/// truncated file.
Record read_record(const std::filesystem::path& file, const ReadOptions& opt = {});

/// The format read_record would use for this file ("peer-at2", ...). Throws InputError
/// when no format matches.
std::string sniff_format(const std::filesystem::path& file);

/// Writes a record as embank's documented two-column text (time [s], acceleration [g]) with
/// its metadata and processing log in '#' header lines; read_record reads it back.
void write_record(const std::filesystem::path& file, const Record& rec);

}  // namespace embank::seismic
