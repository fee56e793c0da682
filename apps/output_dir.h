#pragma once
// The output folder of a command: created with its parents, or an InputError (exit 2)
// that names the folder, the option and the reason (a path under a file, no permission).

#include <filesystem>
#include <string>
#include <system_error>

#include "embank/core/error.h"

namespace embank::app {

inline void make_output_dir(const std::filesystem::path& dir,
                            const std::string& option = "--output") {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw InputError(dir.string(), 0, option,
                     "cannot create the output folder: " +
                         (ec ? ec.message() : std::string("a file of that name exists")));
  }
}

}  // namespace embank::app
