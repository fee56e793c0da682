#pragma once
// Reading and writing ground-motion records. Implemented in seismic/src/io.cpp (format
// detection and dispatch) and one file per format (io_peer.cpp, io_knet.cpp, io_cosmos.cpp,
// io_smc.cpp, io_text.cpp); the layouts each reader accepts are described in
// docs/seismic-records.md.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "embank/seismic/record.h"

namespace embank::seismic {

struct ReadOptions {
  /// empty: sniffed; else "peer-at2", "knet", "cosmos-v2", "usgs-smc", "text", "csv"
  std::string format;
  std::optional<AccelUnit> unit;  ///< override the unit (plain text/CSV have none in the file)
  std::optional<double> dt;       ///< [s] sample interval for one-value-per-line text
  std::string component;          ///< K-NET/KiK-net and multi-component files: which one
  /// K-NET/KiK-net: require max |acc| after mean removal to equal the header's
  /// `Max. Acc. (gal)` to 3 decimals (an InputError otherwise).
  bool check_header_peak = true;
};

/// Reads a record in any supported format, converts it to m/s2 and fills the metadata.
/// Throws InputError naming the file, the line and what was expected for a missing file,
/// an unknown layout, NPTS that does not match the data, non-numeric values, dt <= 0 or a
/// truncated file.
///
/// `opt.component` selects: for K-NET/KiK-net the sibling file of the same set with that
/// extension (".NS", ".UD2", ...) when it is not the file's own; for COSMOS the channel
/// (by channel number or orientation); for text with a header row the column by name.
Record read_record(const std::filesystem::path& file, const ReadOptions& opt = {});

/// Every component of a record set: for K-NET/KiK-net every sibling file with the same stem
/// and a component extension (.NS .EW .UD, .NS1 .EW1 .UD1, .NS2 .EW2 .UD2) that exists, for
/// COSMOS every channel of the file, otherwise the one record.
std::vector<Record> read_components(const std::filesystem::path& file, const ReadOptions& opt = {});

/// The format read_record would use for this file ("peer-at2", ...). Throws InputError
/// when no format matches.
std::string sniff_format(const std::filesystem::path& file);

/// Writes a record as embank's documented two-column text (time [s], acceleration [g]) with
/// its metadata and processing log in '#' header lines; read_record reads it back.
/// Velocity and displacement records are written in m/s and m.
void write_record(const std::filesystem::path& file, const Record& rec);

/// "g", "gal" (also "cm/s2"), "m/s2" (also "mps2", "m/s^2") -> unit. Throws InputError
/// (key = `key`) for anything else.
AccelUnit parse_unit(std::string_view text, const std::string& key = "unit");

/// "g", "gal", "m/s2".
std::string unit_name(AccelUnit unit);

/// m/s2 per file unit: 9.80665 for g, 0.01 for gal, 1 for m/s2.
double unit_to_mps2(AccelUnit unit);

/// "acceleration", "velocity", "displacement".
std::string quantity_name(Quantity q);

}  // namespace embank::seismic
