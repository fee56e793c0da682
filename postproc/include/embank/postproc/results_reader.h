#pragma once
// Reads a results file (docs/results-format.md) back: the particles, the snapshot list,
// any snapshot field, history series and root attributes. A field, series or attribute
// that the file does not hold reads as empty (the caller degrades gracefully); a file that
// is not a results file throws InputError naming it. Files of killed runs (status
// "running") read as they are, up to their last snapshot.

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "embank/core/scene.h"

namespace embank::postproc {

struct SnapshotInfo {
  std::string name;  ///< group name below /snapshots
  double time = 0.0;
  std::int64_t step = 0;
  std::string stage;
};

class ResultsReader {
 public:
  explicit ResultsReader(const std::filesystem::path& h5);
  ~ResultsReader();
  ResultsReader(const ResultsReader&) = delete;
  ResultsReader& operator=(const ResultsReader&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// A string attribute of the root group ("" when absent).
  std::string attribute(const std::string& name) const;
  std::string scene_json() const;  ///< /scene@json ("" when absent)
  std::string scene_toml() const;  ///< /scene@toml ("" when absent)

  std::size_t particle_count() const { return x0_.size(); }
  const std::vector<Vec2d>& x0() const { return x0_; }
  const std::vector<std::int32_t>& kind() const { return kind_; }
  const std::vector<std::int32_t>& zone() const { return zone_; }
  const std::vector<double>& volume() const { return volume_; }
  const std::vector<std::string>& zone_names() const { return zone_names_; }

  /// Snapshots in index order (sorted numerically).
  const std::vector<SnapshotInfo>& snapshots() const { return snapshots_; }
  /// N x 2 field of a snapshot (e.g. "displacement"), empty when absent.
  std::vector<Vec2d> vector_field(std::size_t snapshot, const std::string& name) const;
  /// N scalar field (e.g. "plastic_strain"), empty when absent.
  std::vector<double> scalar_field(std::size_t snapshot, const std::string& name) const;

  /// Series names below /histories that hold a `time` dataset (e.g. "energy",
  /// "monitors/crest").
  std::vector<std::string> series() const;
  /// The columns of a series (time included), empty when absent.
  std::map<std::string, std::vector<double>> history(const std::string& series) const;

 private:
  std::filesystem::path path_;
  std::int64_t file_ = -1;
  std::vector<Vec2d> x0_;
  std::vector<std::int32_t> kind_, zone_;
  std::vector<double> volume_;
  std::vector<std::string> zone_names_;
  std::vector<SnapshotInfo> snapshots_;
};

}  // namespace embank::postproc
