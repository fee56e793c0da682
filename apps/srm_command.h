#pragma once
// `embank srm SCENE`: factor of safety by strength reduction of the scene's
// drucker_prager materials; the failure mechanism goes to DIR/srm.h5.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace embank::app {

struct SrmOptions {
  std::string scene;
  std::filesystem::path out_dir = "results";
  double srf_low = 0.5, srf_high = 3.0;
  std::vector<std::string> materials;
};

/// {"fos","srf_stable","srf_failed","criterion","runs","wall_s"} (+ "results").
nlohmann::json run_srm(const SrmOptions& opt);

}  // namespace embank::app
