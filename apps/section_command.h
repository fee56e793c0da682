#pragma once
// `embank section SCENE [-o DIR] [--json]`: the lattice of a scene, written for viewing
// and summarised. Works on any scene (sections, files, rectangles).

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "embank/core/scene.h"

namespace embank::app {

struct SectionOptions {
  std::filesystem::path out_dir = "section";
  /// Also write the gmsh model as DIR/section.geo_unrolled and DIR/section.msh (sections
  /// and files only), for the user to open in gmsh.
  bool write_model = true;
};

/// Builds the lattice (build_scene), writes DIR/section.h5 and DIR/section.xdmf (the
/// results layout of docs/results-format.md with one snapshot, t = 0, stage "section",
/// positions only; ParaView shows kind, zone and material) and the model files, and
/// returns the report:
///   {"scene", "source" ("rectangles"|"section"|"file"), "lattice" ("hexagonal"|"square"),
///    "l0", "re", "particles", "soil_particles", "wall_particles",
///    "zone_names": the lattice's zone names by zone index (soil zones, then walls),
///    "zones": {name: {"material", "particles", "area_m2", "area_error"}},
///    "walls": {name: {"wall", "particles"}},
///    "monitors": {name: {"x", "y", "particle", "x_particle", "y_particle",
///                        "snap_distance_m"}},
///    "anchor": [x, y], "bounds": [x_min, y_min, x_max, y_max],
///    "warnings": [zones whose area error exceeds 1 %, with the remedy],
///    "results", "xdmf", "model_files": [...], "build_s"}
/// area_error is relative: (particles x site area - area) / area. Throws InputError for a
/// scene whose lattice cannot be built (build.h) and std::runtime_error for I/O failures.
nlohmann::json section_command(const Scene& scene, const SectionOptions& options);

/// The report as readable text (what `embank section` prints without --json).
std::string section_text(const nlohmann::json& report);

}  // namespace embank::app
