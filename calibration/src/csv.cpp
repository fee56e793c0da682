#include "embank/calibration/csv.h"

#include <charconv>
#include <cmath>
#include <fstream>

#include "embank/core/error.h"

namespace embank::calibration {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto p = line.find(',', start);
    out.push_back(trim(line.substr(start, p == std::string::npos ? std::string::npos : p - start)));
    if (p == std::string::npos) break;
    start = p + 1;
  }
  return out;
}

}  // namespace

const std::vector<double>& CsvColumns::column(const std::string& name) const {
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return data[k];
  throw InputError(file.string(), 0, name, "no column '" + name + "' was read");
}

CsvColumns read_csv_columns(const std::filesystem::path& file, const std::vector<std::string>& required,
                            std::size_t min_rows) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), 0, "", "cannot open the CSV file");
  CsvColumns out;
  out.file = file;
  out.names = required;
  out.data.resize(required.size());
  std::vector<std::size_t> index;  // field index of each required column
  std::size_t header_fields = 0;
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const auto fields = split(t);
    if (index.empty()) {
      header_fields = fields.size();
      std::string found;
      for (const auto& f : fields) found += (found.empty() ? "" : ", ") + f;
      for (const auto& name : required) {
        std::size_t k = 0;
        while (k < fields.size() && fields[k] != name) ++k;
        if (k == fields.size()) {
          throw InputError(file.string(), line_no, name,
                           "the header has no column '" + name + "' (columns found: " + found +
                               "); column names carry their unit, e.g. sigma_n_pa");
        }
        index.push_back(k);
      }
      if (required.empty()) index.push_back(0);
      continue;
    }
    if (fields.size() < header_fields) {
      throw InputError(file.string(), line_no, "",
                       "expected " + std::to_string(header_fields) + " fields as in the header, found " +
                           std::to_string(fields.size()));
    }
    for (std::size_t k = 0; k < required.size(); ++k) {
      const std::string& f = fields[index[k]];
      double v = 0.0;
      const auto res = std::from_chars(f.data(), f.data() + f.size(), v);
      if (f.empty() || res.ec != std::errc() || res.ptr != f.data() + f.size() || !std::isfinite(v)) {
        throw InputError(file.string(), line_no, required[k],
                         "column '" + required[k] + "' (field " + std::to_string(index[k] + 1) +
                             "): expected a finite number, found '" + f + "'");
      }
      out.data[k].push_back(v);
    }
    out.lines.push_back(line_no);
  }
  if (index.empty()) throw InputError(file.string(), line_no, "", "no header row (named columns) found");
  if (out.rows() < min_rows) {
    throw InputError(file.string(), line_no, "",
                     "expected at least " + std::to_string(min_rows) + " data rows, found " +
                         std::to_string(out.rows()));
  }
  return out;
}

}  // namespace embank::calibration
