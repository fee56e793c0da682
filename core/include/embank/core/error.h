#pragma once
// Error types shared by every module. The command line maps them to exit codes:
// InputError -> 2 (bad input or usage), RunError -> 1 (the run failed).

#include <stdexcept>
#include <string>

namespace embank {

/// Bad input: a scene key, a data file, an impossible parameter. The message names the
/// file, the line (0 when unknown), the full key path (empty when not a key) and what was
/// expected, e.g. "scene.toml:12: materials[0].nu = 0.7: expected a value in (-1, 0.5)".
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int line, std::string key, const std::string& what);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }
  /// The message without the "file:line: key" prefix.
  const std::string& detail() const { return detail_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
  std::string detail_;
};

/// A run that could not continue (instability, particle out of bounds). The results file
/// has been flushed before this is thrown.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace embank
