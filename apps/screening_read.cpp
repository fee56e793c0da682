// The `embank newmark` command functions that read their records with read_record (io.h).
// Separate from screening_commands.cpp so that code passing its own RecordLoader links
// without the readers.

#include "screening_commands.h"

#include "embank/seismic/io.h"

namespace embank::app {
namespace {

seismic::Record read_default(const std::filesystem::path& file) {
  return seismic::read_record(file);
}

}  // namespace

nlohmann::json newmark_command(const NewmarkCommandOptions& opt) {
  return newmark_command(opt, read_default);
}

nlohmann::json newmark_empirical_command(const NewmarkEmpiricalOptions& opt) {
  return newmark_empirical_command(opt, read_default);
}

nlohmann::json newmark_batch_command(const std::filesystem::path& csv) {
  return newmark_batch_command(csv, read_default);
}

}  // namespace embank::app
