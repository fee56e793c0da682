#include "embank/core/error.h"

namespace embank {
namespace {
std::string format_input_error(const std::string& file, int line, const std::string& key,
                               const std::string& what) {
  std::string s;
  s.reserve(file.size() + key.size() + what.size() + 24);
  s.append(file.empty() ? "<input>" : file);
  if (line > 0) s.append(":").append(std::to_string(line));
  s.append(": ");
  if (!key.empty()) s.append(key).append(": ");
  s.append(what);
  return s;
}
}  // namespace

InputError::InputError(std::string file, int line, std::string key, const std::string& what)
    : std::runtime_error(format_input_error(file, line, key, what)),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)),
      detail_(what) {}

}  // namespace embank
