#pragma once
// A ground-motion record: uniformly sampled acceleration with its metadata. Everything in
// seismic/ works on this type: readers produce it, processing transforms it (and logs each
// step in `processing`), characterisation and screening read it.

#include <filesystem>
#include <string>
#include <vector>

namespace embank::seismic {

/// Units of acceleration in a file. Records are stored internally in m/s2.
enum class AccelUnit { kG, kGal, kMps2 };

/// What the samples of a record are. Readers set it from the file (PEER .VT2/.DT2, SMC type
/// 3/4); everything else in seismic/ expects kAcceleration and says so when it is not.
enum class Quantity { kAcceleration, kVelocity, kDisplacement };

inline constexpr double kStandardGravity = 9.80665;  ///< m/s2 (SLAMMER, PEER)

struct RecordMetadata {
  std::string format;        ///< "peer-at2", "knet", "cosmos-v2", "usgs-smc", "text", "csv", "synthetic"
  std::filesystem::path source;  ///< file it was read from (empty for synthetic)
  AccelUnit file_unit = AccelUnit::kG;  ///< unit in the file, before conversion to m/s2
  std::string station;
  std::string event;
  std::string component;     ///< e.g. "090", "NS", "UD"
  std::string start_time;    ///< as written in the file (K-NET: JST, includes the pre-trigger)
  double pretrigger_s = 0.0; ///< K-NET/KiK-net 15 s pre-trigger, else 0
  double header_pga = 0.0;   ///< peak stated by the header in file units (0 if none), for checks
  Quantity quantity = Quantity::kAcceleration;  ///< what `Record::accel` holds (see there)
  std::string file_unit_name;  ///< unit in the file as named by embank: g, gal, m/s2, cm/s, cm...
  std::vector<std::string> processing;  ///< one line per processing step, in order
};

struct Record {
  double dt = 0.0;                 ///< [s], > 0
  std::vector<double> accel;       ///< [m/s2], sample k at t = k dt ([m/s], [m]: see meta.quantity)
  RecordMetadata meta;

  std::size_t size() const { return accel.size(); }
  double duration() const { return accel.empty() ? 0.0 : dt * static_cast<double>(accel.size() - 1); }
};

}  // namespace embank::seismic
