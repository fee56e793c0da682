#pragma once
// The calibration file (CALIB.toml, format_version = 1): what to fit to which data. The
// schema is declared in calib_file.cpp with the core schema module (type, default, range,
// unit, doc per key; unknown keys are errors naming the file, line and key path), and
// documented in docs/calibration.md (generated part: `embank calibrate --schema-markdown`).
//
//  kind = "strength"  [strength]: c, phi from direct-shear or triaxial failure data (CSV)
//  kind = "damping"   [damping]:  h and f from a free-vibration record or a transfer function
//  kind = "system"    [system], [[parameters]], [[runs]], [[observations]]: the MPS solver
//                     in the loop (system.h)

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace embank::calibration {

struct CalibrateOverrides {
  int threads = 0;  ///< > 0: replaces [system].threads
  bool verbose = true;
};

/// Reads, validates and runs a calibration file. Returns
///   {"kind", "file", "parameters", "std_error", "correlation", "cost_initial",
///    "cost_final", "iterations", "simulations", "wall_s", ...kind-specific extras}.
/// Throws InputError (exit 2) for the file, a data file (file, line, column) or a scene,
/// RunError (exit 1) when a simulation fails at the starting point.
nlohmann::json run_calibration_file(const std::filesystem::path& file, const CalibrateOverrides& overrides = {});

/// The schema as Markdown (the generated part of docs/calibration.md) and as text.
std::string calibration_schema_markdown();

}  // namespace embank::calibration
