#pragma once
// Test data as CSV: a header row of named, unit-labelled columns (`sigma_n_pa,tau_pa`),
// then one row of numbers per line. Blank lines and lines starting with '#' are skipped;
// fields are separated by commas, surrounding blanks ignored. Columns not asked for are
// allowed (and ignored). Errors are InputErrors naming the file, the line and the column.

#include <filesystem>
#include <string>
#include <vector>

namespace embank::calibration {

struct CsvColumns {
  std::filesystem::path file;
  std::vector<std::string> names;         ///< the requested columns, in request order
  std::vector<std::vector<double>> data;  ///< data[k][row] for names[k]
  std::vector<int> lines;                 ///< file line of each row (1-based)

  std::size_t rows() const { return lines.size(); }
  const std::vector<double>& column(const std::string& name) const;
};

/// Reads the columns `required` (exact header names, unit suffix included) of `file`.
/// Throws InputError for a missing file, a missing column (the message lists the columns
/// found), a row with too few fields, a field that is not a finite number, or fewer than
/// `min_rows` data rows.
CsvColumns read_csv_columns(const std::filesystem::path& file, const std::vector<std::string>& required,
                            std::size_t min_rows = 1);

}  // namespace embank::calibration
