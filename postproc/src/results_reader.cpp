#include "embank/postproc/results_reader.h"

#include <hdf5.h>

#include <algorithm>
#include <functional>

#include "embank/core/error.h"

namespace embank::postproc {
namespace {

bool exists(hid_t loc, const std::string& path) {
  // Each component must exist for H5Lexists not to fail.
  std::size_t pos = 0;
  while (true) {
    const std::size_t next = path.find('/', pos);
    const std::string part = path.substr(0, next);
    if (!part.empty() && H5Lexists(loc, part.c_str(), H5P_DEFAULT) <= 0) return false;
    if (next == std::string::npos) return true;
    pos = next + 1;
  }
}

std::string read_string_attr(hid_t obj, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) <= 0) return "";
  const hid_t a = H5Aopen(obj, name.c_str(), H5P_DEFAULT);
  if (a < 0) return "";
  const hid_t ft = H5Aget_type(a);
  std::string out;
  if (H5Tget_class(ft) == H5T_STRING) {
    if (H5Tis_variable_str(ft) > 0) {
      const hid_t mt = H5Tcopy(H5T_C_S1);
      H5Tset_size(mt, H5T_VARIABLE);
      H5Tset_cset(mt, H5Tget_cset(ft));
      char* s = nullptr;
      if (H5Aread(a, mt, &s) >= 0 && s != nullptr) {
        out = s;
        H5free_memory(s);
      }
      H5Tclose(mt);
    } else {
      const std::size_t n = H5Tget_size(ft);
      std::string buf(n, '\0');
      if (H5Aread(a, ft, buf.data()) >= 0) out = buf.c_str();
    }
  }
  H5Tclose(ft);
  H5Aclose(a);
  return out;
}

std::vector<std::string> read_string_array_attr(hid_t obj, const std::string& name) {
  std::vector<std::string> out;
  if (H5Aexists(obj, name.c_str()) <= 0) return out;
  const hid_t a = H5Aopen(obj, name.c_str(), H5P_DEFAULT);
  const hid_t sp = H5Aget_space(a);
  const hssize_t n = H5Sget_simple_extent_npoints(sp);
  const hid_t mt = H5Tcopy(H5T_C_S1);
  H5Tset_size(mt, H5T_VARIABLE);
  std::vector<char*> p(static_cast<std::size_t>(std::max<hssize_t>(n, 0)) + 1, nullptr);
  if (n > 0 && H5Aread(a, mt, p.data()) >= 0) {
    for (hssize_t i = 0; i < n; ++i) {
      out.emplace_back(p[static_cast<std::size_t>(i)] ? p[static_cast<std::size_t>(i)] : "");
      H5free_memory(p[static_cast<std::size_t>(i)]);
    }
  }
  H5Tclose(mt);
  H5Sclose(sp);
  H5Aclose(a);
  return out;
}

template <typename T>
bool read_numeric_attr(hid_t obj, const std::string& name, hid_t mem, T& value) {
  if (H5Aexists(obj, name.c_str()) <= 0) return false;
  const hid_t a = H5Aopen(obj, name.c_str(), H5P_DEFAULT);
  const bool ok = H5Aread(a, mem, &value) >= 0;
  H5Aclose(a);
  return ok;
}

/// A whole dataset as `mem` type; empty when absent. `cols` gets its second dimension (1 for 1-D).
template <typename T>
std::vector<T> read_dataset(hid_t file, const std::string& path, hid_t mem, std::size_t& cols) {
  std::vector<T> out;
  cols = 0;
  if (!exists(file, path)) return out;
  const hid_t d = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  if (d < 0) return out;
  const hid_t sp = H5Dget_space(d);
  hsize_t dims[2] = {0, 1};
  const int rank = H5Sget_simple_extent_ndims(sp);
  if (rank >= 1 && rank <= 2) {
    H5Sget_simple_extent_dims(sp, dims, nullptr);
    cols = rank == 2 ? dims[1] : 1;
    out.resize(dims[0] * cols);
    if (!out.empty() && H5Dread(d, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) out.clear();
  }
  H5Sclose(sp);
  H5Dclose(d);
  return out;
}

/// The names of the links in group `path` (in name order); empty when it cannot be opened.
std::vector<std::string> child_names(hid_t file, const std::string& path) {
  std::vector<std::string> kids;
  const hid_t g = H5Gopen2(file, path.c_str(), H5P_DEFAULT);
  if (g < 0) return kids;
  H5G_info_t info;
  H5Gget_info(g, &info);
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    char name[256] = {0};
    if (H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name, H5P_DEFAULT) >= 0)
      kids.emplace_back(name);
  }
  H5Gclose(g);
  return kids;
}

std::vector<Vec2d> to_vec2(const std::vector<double>& v, std::size_t cols) {
  std::vector<Vec2d> out;
  if (cols < 2) return out;
  out.reserve(v.size() / cols);
  for (std::size_t i = 0; i + cols <= v.size(); i += cols) out.push_back({v[i], v[i + 1]});
  return out;
}

}  // namespace

ResultsReader::ResultsReader(const std::filesystem::path& h5) : path_(h5) {
  if (!std::filesystem::exists(h5)) throw InputError(h5.string(), 0, "", "a results file (it does not exist)");
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  file_ = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0) throw InputError(h5.string(), 0, "", "an HDF5 results file (HDF5 cannot open it)");
  if (attribute("format") != "embank-results") {
    H5Fclose(file_);
    file_ = -1;
    throw InputError(h5.string(), 0, "format", "an embank results file (root attribute format = \"embank-results\")");
  }
  std::size_t cols = 0;
  const auto x0 = read_dataset<double>(file_, "particles/x0", H5T_NATIVE_DOUBLE, cols);
  x0_ = to_vec2(x0, cols);
  kind_ = read_dataset<std::int32_t>(file_, "particles/kind", H5T_NATIVE_INT32, cols);
  zone_ = read_dataset<std::int32_t>(file_, "particles/zone", H5T_NATIVE_INT32, cols);
  volume_ = read_dataset<double>(file_, "particles/volume", H5T_NATIVE_DOUBLE, cols);
  if (kind_.size() != x0_.size() || volume_.size() != x0_.size()) {
    throw InputError(h5.string(), 0, "particles", "/particles/x0, kind and volume of one length");
  }
  if (zone_.size() != x0_.size()) zone_.assign(x0_.size(), 0);
  const hid_t pg = H5Gopen2(file_, "particles", H5P_DEFAULT);
  zone_names_ = read_string_array_attr(pg, "zone_names");
  H5Gclose(pg);
  if (exists(file_, "snapshots")) {
    for (const std::string& name : child_names(file_, "snapshots")) {
      const hid_t s = H5Gopen2(file_, ("snapshots/" + name).c_str(), H5P_DEFAULT);
      if (s < 0) continue;
      SnapshotInfo si;
      si.name = name;
      read_numeric_attr(s, "time", H5T_NATIVE_DOUBLE, si.time);
      read_numeric_attr(s, "step", H5T_NATIVE_INT64, si.step);
      si.stage = read_string_attr(s, "stage");
      H5Gclose(s);
      snapshots_.push_back(si);
    }
    std::sort(snapshots_.begin(), snapshots_.end(),
              [](const SnapshotInfo& a, const SnapshotInfo& b) { return std::stoll(a.name) < std::stoll(b.name); });
  }
}

ResultsReader::~ResultsReader() {
  if (file_ >= 0) H5Fclose(file_);
}

std::string ResultsReader::attribute(const std::string& name) const { return read_string_attr(file_, name); }

std::string ResultsReader::scene_json() const {
  if (!exists(file_, "scene")) return "";
  const hid_t g = H5Gopen2(file_, "scene", H5P_DEFAULT);
  std::string s = read_string_attr(g, "json");
  H5Gclose(g);
  return s;
}

std::string ResultsReader::scene_toml() const {
  if (!exists(file_, "scene")) return "";
  const hid_t g = H5Gopen2(file_, "scene", H5P_DEFAULT);
  std::string s = read_string_attr(g, "toml");
  H5Gclose(g);
  return s;
}

std::vector<Vec2d> ResultsReader::vector_field(std::size_t snapshot, const std::string& name) const {
  std::size_t cols = 0;
  const auto v = read_dataset<double>(file_, "snapshots/" + snapshots_.at(snapshot).name + "/" + name,
                                      H5T_NATIVE_DOUBLE, cols);
  auto out = to_vec2(v, cols);
  if (out.size() != x0_.size()) out.clear();
  return out;
}

std::vector<double> ResultsReader::scalar_field(std::size_t snapshot, const std::string& name) const {
  std::size_t cols = 0;
  auto v = read_dataset<double>(file_, "snapshots/" + snapshots_.at(snapshot).name + "/" + name,
                                H5T_NATIVE_DOUBLE, cols);
  if (cols != 1 || v.size() != x0_.size()) v.clear();
  return v;
}

std::vector<std::string> ResultsReader::series() const {
  std::vector<std::string> out;
  if (!exists(file_, "histories")) return out;
  std::function<void(const std::string&)> walk = [&](const std::string& path) {
    bool has_time = false;
    for (const std::string& k : child_names(file_, path)) {
      H5O_info_t oi;
      if (H5Oget_info_by_name(file_, (path + "/" + k).c_str(), &oi, H5P_DEFAULT) < 0) continue;
      if (oi.type == H5O_TYPE_GROUP) walk(path + "/" + k);
      if (k == "time") has_time = true;
    }
    if (has_time) out.push_back(path.substr(std::string("histories/").size()));
  };
  walk("histories");
  return out;
}

std::map<std::string, std::vector<double>> ResultsReader::history(const std::string& series) const {
  std::map<std::string, std::vector<double>> out;
  const std::string path = "histories/" + series;
  if (!exists(file_, path + "/time")) return out;
  for (const std::string& k : child_names(file_, path)) {
    H5O_info_t oi;
    if (H5Oget_info_by_name(file_, (path + "/" + k).c_str(), &oi, H5P_DEFAULT) < 0 || oi.type != H5O_TYPE_DATASET)
      continue;
    std::size_t cols = 0;
    auto v = read_dataset<double>(file_, path + "/" + k, H5T_NATIVE_DOUBLE, cols);
    if (cols == 1) out[k] = std::move(v);
  }
  return out;
}

}  // namespace embank::postproc
