#include "embank/postproc/residual.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <nlohmann/json.hpp>

namespace embank::postproc {
namespace {

nlohmann::json parse_or_empty(const std::string& text) {
  if (text.empty()) return nlohmann::json::object();
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    return nlohmann::json::object();
  }
}

double spacing_of(const ResultsReader& r) {
  std::vector<double> v;
  for (std::size_t i = 0; i < r.particle_count(); ++i)
    if (r.kind()[i] == 0) v.push_back(r.volume()[i]);
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return std::sqrt(v[v.size() / 2]);
}

}  // namespace

const DisplacementSeries* ResidualDisplacements::find(const std::string& name) const {
  for (const DisplacementSeries& s : series)
    if (s.name == name) return &s;
  return nullptr;
}

std::vector<std::size_t> surface_particles(const std::vector<Vec2d>& x0, const std::vector<std::int32_t>& kind) {
  std::map<long long, std::size_t> top;  // x0 rounded to 1 um -> particle
  for (std::size_t i = 0; i < x0.size(); ++i) {
    if (kind[i] != 0) continue;
    const long long key = std::llround(x0[i][0] * 1e6);
    auto [it, fresh] = top.try_emplace(key, i);
    if (!fresh && x0[i][1] > x0[it->second][1]) it->second = i;
  }
  std::vector<std::size_t> out;
  for (const auto& [k, i] : top) out.push_back(i);
  return out;
}

std::vector<std::size_t> base_particles(const ResultsReader& r, std::string& zone_name) {
  zone_name.clear();
  const auto& names = r.zone_names();
  int zone = -1;
  for (std::size_t z = 0; z < names.size(); ++z)
    if (names[z] == "base") zone = static_cast<int>(z);
  if (zone < 0) {
    const nlohmann::json scene = parse_or_empty(r.scene_json());
    const std::string ref = scene.value("/damping/reference_wall"_json_pointer, std::string());
    for (std::size_t z = 0; z < names.size() && !ref.empty(); ++z)
      if (names[z] == ref) zone = static_cast<int>(z);
  }
  std::vector<std::size_t> out;
  if (zone < 0) return out;
  zone_name = names[static_cast<std::size_t>(zone)];
  for (std::size_t i = 0; i < r.particle_count(); ++i)
    if (r.zone()[i] == zone && r.kind()[i] == 1) out.push_back(i);
  return out;
}

std::vector<Vec2d> relative_displacement(const ResultsReader& r, std::size_t snapshot,
                                         const std::vector<std::size_t>& base) {
  std::vector<Vec2d> u = r.vector_field(snapshot, "displacement");
  if (u.empty() || base.empty()) return u;
  Vec2d ub{0.0, 0.0};
  for (std::size_t i : base) ub[0] += u[i][0], ub[1] += u[i][1];
  ub[0] /= static_cast<double>(base.size());
  ub[1] /= static_cast<double>(base.size());
  for (Vec2d& v : u) v[0] -= ub[0], v[1] -= ub[1];
  return u;
}

ResidualDisplacements residual_displacements(const ResultsReader& r) {
  ResidualDisplacements out;
  const std::vector<std::size_t> base = base_particles(r, out.base);
  const nlohmann::json scene = parse_or_empty(r.scene_json());
  const auto& x0 = r.x0();
  const double h = spacing_of(r);
  const std::vector<std::size_t> surface = surface_particles(x0, r.kind());

  // Groups.
  std::vector<DisplacementSeries> groups;
  const bool section = scene.value("/geometry/source"_json_pointer, std::string()) == "section";
  const double half = 0.5 * scene.value("/geometry/section/crest_width"_json_pointer, 0.0);
  {
    std::vector<std::size_t> cand;
    for (std::size_t i : surface)
      if (!section || std::abs(x0[i][0]) <= half + 1e-9) cand.push_back(i);
    double ytop = -std::numeric_limits<double>::infinity();
    for (std::size_t i : cand) ytop = std::max(ytop, x0[i][1]);
    DisplacementSeries crest;
    crest.name = "crest";
    for (std::size_t i : cand)
      if (x0[i][1] >= ytop - h) crest.particles.push_back(i);
    if (!crest.particles.empty()) {
      double xmid = 0.0;
      if (!section) {
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (std::size_t i : crest.particles) lo = std::min(lo, x0[i][0]), hi = std::max(hi, x0[i][0]);
        xmid = 0.5 * (lo + hi);
      }
      std::size_t c = crest.particles[0];
      for (std::size_t i : crest.particles)
        if (std::abs(x0[i][0] - xmid) < std::abs(x0[c][0] - xmid) ||
            (std::abs(x0[i][0] - xmid) == std::abs(x0[c][0] - xmid) && x0[i][1] > x0[c][1]))
          c = i;
      groups.push_back(crest);
      groups.push_back({"crest_center", {c}, {}, {}, {}, 0.0, 0.0, 0.0});
      out.has_crest = true;
    }
  }
  if (section) {
    DisplacementSeries left{"slope_left", {}, {}, {}, {}, 0.0, 0.0, 0.0};
    DisplacementSeries right{"slope_right", {}, {}, {}, {}, 0.0, 0.0, 0.0};
    for (std::size_t i : surface) {
      if (std::abs(x0[i][0]) <= half || x0[i][1] <= 0.0) continue;
      (x0[i][0] < 0.0 ? left : right).particles.push_back(i);
    }
    if (!left.particles.empty()) groups.push_back(left);
    if (!right.particles.empty()) groups.push_back(right);
  }
  // Monitors.
  const nlohmann::json mp = parse_or_empty(r.attribute("monitor_particles"));
  if (mp.is_object() && !mp.empty()) {
    for (const auto& [name, idx] : mp.items()) {
      if (!idx.is_number_integer()) continue;
      const auto i = idx.get<std::size_t>();
      if (i < r.particle_count()) groups.push_back({"monitor:" + name, {i}, {}, {}, {}, 0.0, 0.0, 0.0});
    }
  } else if (scene.contains("monitors")) {
    for (const auto& m : scene["monitors"]) {
      const double mx = m.value("x", 0.0), my = m.value("y", 0.0);
      std::size_t best = r.particle_count();
      double bd = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < r.particle_count(); ++i) {
        if (r.kind()[i] != 0) continue;
        const double d = std::hypot(x0[i][0] - mx, x0[i][1] - my);
        if (d < bd) bd = d, best = i;
      }
      if (best < r.particle_count()) groups.push_back({"monitor:" + m.value("name", std::string("?")), {best}, {}, {}, {}, 0.0, 0.0, 0.0});
    }
  }

  for (std::size_t k = 0; k < r.snapshots().size(); ++k) {
    const std::vector<Vec2d> u = relative_displacement(r, k, base);
    if (u.empty()) continue;
    out.time.push_back(r.snapshots()[k].time);
    out.stage.push_back(r.snapshots()[k].stage);
    for (DisplacementSeries& g : groups) {
      double ux = 0.0, uy = 0.0;
      for (std::size_t i : g.particles) ux += u[i][0], uy += u[i][1];
      ux /= static_cast<double>(g.particles.size());
      uy /= static_cast<double>(g.particles.size());
      g.ux.push_back(ux);
      g.uy.push_back(uy);
      g.total.push_back(std::hypot(ux, uy));
    }
  }
  for (DisplacementSeries& g : groups) {
    if (g.ux.empty()) continue;
    g.residual_ux = g.ux.back();
    g.residual_uy = g.uy.back();
    g.residual_total = g.total.back();
    if (g.name.rfind("monitor:", 0) != 0) out.max_lateral = std::max(out.max_lateral, std::abs(g.residual_ux));
  }
  out.series = std::move(groups);
  if (const DisplacementSeries* c = out.find("crest")) out.crest_settlement = -c->residual_uy;
  if (const DisplacementSeries* c = out.find("crest_center")) out.crest_center_settlement = -c->residual_uy;
  return out;
}

}  // namespace embank::postproc
