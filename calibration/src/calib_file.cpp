#include "embank/calibration/calib_file.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "embank/calibration/csv.h"
#include "embank/calibration/damping.h"
#include "embank/calibration/plot_data.h"
#include "embank/calibration/strength.h"
#include "embank/calibration/system.h"
#include "embank/core/error.h"
#include "embank/core/scene.h"
#include "embank/core/schema.h"
#include "embank/seismic/io.h"

namespace embank::calibration {
namespace {

using namespace embank::schema;
using nlohmann::json;

const Section& calibration_schema() {
  static const Section kStrength{
      .doc = "Mohr-Coulomb c, phi from failure data (kind = \"strength\"). Columns: direct_shear "
             "sigma_n_pa, tau_pa; triaxial sigma3_pa, sigma1_pa (compression positive).",
      .entries = {
          choice("test", "direct_shear", {"direct_shear", "triaxial"},
                 "direct_shear: (sigma_n, tau_peak) pairs; triaxial: (sigma3, sigma1) at failure"),
          text("data", kRequired, "CSV file of failure points, relative to this file"),
          choice("loss", "huber", {"huber", "cauchy", "none"}, "robust loss of the residuals"),
          real("loss_scale", 0.0, ge(0.0), "Pa",
               "scale of the robust loss; 0: 1.345 x 1.4826 MAD of the least-squares residuals"),
          real_or_keyword("c_start", "auto", {"auto"}, ge(0.0), "Pa",
                          "starting c; auto: from the least-squares line"),
          real_or_keyword("phi_start", "auto", {"auto"}, between(0.0, false, 90.0, true), "deg",
                          "starting phi; auto: from the least-squares line"),
          real("c_min", 0.0, ge(0.0), "Pa", "lower bound of c"),
          real("c_max", 1e9, gt("c_min"), "Pa", "upper bound of c"),
          real("phi_min", 0.0, ge(0.0), "deg", "lower bound of phi"),
          real("phi_max", 89.0, between(0.0, true, 90.0, true), "deg", "upper bound of phi"),
          choice("fit", "plane_strain", {"plane_strain", "outer", "inner"},
                 "Drucker-Prager match reported with the fit (drucker_prager.h)"),
          real("dilatancy_angle", 0.0, ge(0.0), "deg", "psi for the Drucker-Prager match (clipped to phi)"),
      }};
  static const Section kDamping{
      .doc = "Damping ratio h and frequency from a record (kind = \"damping\").",
      .entries = {
          choice("method", "free_vibration", {"free_vibration", "transfer_function", "response_spectrum"},
                 "free_vibration: a decaying record; transfer_function: |H(f)| of a base-excited "
                 "oscillator; response_spectrum: Sa(T) of `record`"),
          text("data", kRequired, "CSV file, relative to this file"),
          text("time_column", "t_s", "free_vibration: time column [s]"),
          text("value_column", "u_m", "free_vibration: response column (any unit)"),
          text("frequency_column", "f_hz", "transfer_function: frequency column [Hz]"),
          text("amplification_column", "amplification", "transfer_function: |H| column [-]"),
          text("record", "", "response_spectrum: the input acceleration record (any format embank record reads; "
               "relative to this file)"),
          text("period_column", "period_s", "response_spectrum: period column [s]"),
          text("sa_column", "sa_g", "response_spectrum: spectral acceleration column [g]"),
          real("rayleigh_f1", 0.0, ge(0.0), "Hz",
               "with rayleigh_f2 > rayleigh_f1 > 0: Rayleigh a0, a1 for the fitted h at f1, f2"),
          real("rayleigh_f2", 0.0, ge(0.0), "Hz", "see rayleigh_f1"),
      }};
  static const Section kSystem{
      .doc = "Options of the system-level fit (kind = \"system\"; docs/calibration.md).",
      .entries = {
          integer("threads", 2, ge(1), "", "concurrent simulations (each single-threaded)"),
          real("relative_step", 0.01, between(0.0, true, 0.5, false), "-",
               "central-difference step relative to max(|x|, mean |bound|)"),
          integer("max_iterations", 20, ge(1), "", "Levenberg-Marquardt iterations per start"),
          real("l0_iterations", 0.0, ge(0.0), "m", "lattice spacing during the iterations; 0: the scene's"),
          real("l0_final", 0.0, ge(0.0), "m", "lattice spacing of the final check; 0: the scene's"),
          boolean("final_check", true, "rerun the optimum at l0_final and report its cost"),
      }};
  static const Section kParameter{
      .doc = "A fitted parameter (kind = \"system\"). All parameters list the same number of starts.",
      .entries = {
          choice("parameter", kRequired, {"c", "phi", "h"},
                 "c [Pa] or phi [deg] of a drucker_prager material, or the scene's damping ratio h"),
          text("material", "", "material name (c, phi)"),
          real("start", kRequired, {}, "", "first starting value (Pa, deg or -)"),
          reals("extra_starts", 0, json::array(), {}, "",
                "further starting values, one per further start (same count for every parameter)"),
          real("lower", kRequired, {}, "", "lower bound"),
          real("upper", kRequired, gt("lower"), "", "upper bound"),
      }};
  static const Section kRun{
      .doc = "A simulation case: a scene, its base motion scaled (e.g. two PGA levels).",
      .entries = {
          text("name", kRequired, "name observations refer to").set_unique(),
          text("scene", kRequired, "scene file, relative to this file"),
          real("motion_scale", 1.0, gt(0.0), "-", "factor on the amplitude of every wall motion"),
      }};
  static const Section kObservation{
      .doc = "Measured data compared with a run.",
      .entries = {
          choice("type", kRequired, {"history", "residual", "profile"},
                 "history: monitor displacement vs time (CSV t_s + ux_m/uy_m); residual: final monitor "
                 "displacement; profile: final surface uy at x (CSV x_m, uy_m)"),
          text("run", kRequired, "name of a [[runs]] element").set_reference("runs"),
          text("monitor", "", "monitor name (history, residual)"),
          choice("component", "ux", {"ux", "uy"}, "displacement component (history, residual)"),
          text("data", "", "CSV file (history, profile), relative to this file"),
          real("value", 0.0, {}, "m", "measured final displacement (residual)"),
          real("sigma", 1e-3, gt(0.0), "m", "measurement standard deviation: residual weight 1/sigma"),
      },
      .discriminator = "type",
      .variants = {
          {.value = "history",
           .doc = "monitor displacement history",
           .keys = {{.key = "run"}, {.key = "monitor", .required = true}, {.key = "component"},
                    {.key = "data", .required = true}, {.key = "sigma"}}},
          {.value = "residual",
           .doc = "final monitor displacement",
           .keys = {{.key = "run"}, {.key = "monitor", .required = true}, {.key = "component"},
                    {.key = "value", .required = true}, {.key = "sigma"}}},
          {.value = "profile",
           .doc = "final surface vertical displacement at points",
           .keys = {{.key = "run"}, {.key = "data", .required = true}, {.key = "sigma"}}},
      }};
  static const Section kRoot{
      .doc = "Keys outside any table.",
      .entries = {
          integer("format_version", kRequired, exactly(1), "", "version of this format").set_gate(),
          choice("kind", kRequired, {"strength", "damping", "system"}, "what is calibrated"),
          text("title", "", "free text"),
          table("strength", kStrength, "strength fit"),
          table("damping", kDamping, "damping fit"),
          table("system", kSystem, "system-level fit options"),
          tables("parameters", kParameter, 1, "fitted parameters"),
          tables("runs", kRun, 1, "simulation cases"),
          tables("observations", kObservation, 1, "measured data"),
      },
      .discriminator = "kind",
      .variants = {
          {.value = "strength", .doc = "element strength", .keys = {{.key = "format_version"}, {.key = "title"}, {.key = "strength"}}},
          {.value = "damping", .doc = "element damping", .keys = {{.key = "format_version"}, {.key = "title"}, {.key = "damping"}}},
          {.value = "system",
           .doc = "solver in the loop",
           .keys = {{.key = "format_version"}, {.key = "title"}, {.key = "system"}, {.key = "parameters"},
                    {.key = "runs"}, {.key = "observations"}}},
      }};
  return kRoot;
}

std::filesystem::path resolve(const std::filesystem::path& base, const std::string& p) {
  const std::filesystem::path f(p);
  return f.is_absolute() ? f : base / f;
}

/// Rethrows a data-level InputError (no file) with the data file's name.
template <typename F>
auto with_file(const std::filesystem::path& file, F&& f) {
  try {
    return f();
  } catch (const InputError& e) {
    if (!e.file().empty()) throw;
    throw InputError(file.string(), e.line(), e.key(), e.detail());
  }
}

json strength_command(const json& t, const std::filesystem::path& base, const Resolved& r, const std::string& src) {
  StrengthOptions o;
  o.test = t["test"] == "triaxial" ? StrengthTest::kTriaxial : StrengthTest::kDirectShear;
  o.loss = t["loss"] == "huber" ? RobustLoss::kHuber : t["loss"] == "cauchy" ? RobustLoss::kCauchy : RobustLoss::kNone;
  o.loss_scale_pa = t["loss_scale"];
  if (t["c_start"].is_number()) o.c_start_pa = t["c_start"];
  if (t["phi_start"].is_number()) o.phi_start_deg = t["phi_start"];
  o.c_min_pa = t["c_min"];
  o.c_max_pa = t["c_max"];
  o.phi_min_deg = t["phi_min"];
  o.phi_max_deg = t["phi_max"];
  if (o.phi_max_deg <= o.phi_min_deg) {
    throw InputError(src, r.line_of("strength.phi_max"), "strength.phi_max", "expected phi_max > phi_min");
  }
  o.dp_fit = t["fit"] == "outer" ? solver::DpFit::kOuter : t["fit"] == "inner" ? solver::DpFit::kInner
                                                                                : solver::DpFit::kPlaneStrain;
  o.dilatancy_deg = t["dilatancy_angle"];
  const auto file = resolve(base, t["data"]);
  const std::vector<std::string> cols = o.test == StrengthTest::kDirectShear
                                            ? std::vector<std::string>{"sigma_n_pa", "tau_pa"}
                                            : std::vector<std::string>{"sigma3_pa", "sigma1_pa"};
  const auto csv = read_csv_columns(file, cols, 3);
  const auto res = with_file(file, [&] { return fit_strength(csv.data[0], csv.data[1], o); });
  json j = to_json(res, o);
  j["data"] = file.string();
  j["points"] = csv.rows();
  j["plot"] = strength_plot(csv.data[0], csv.data[1], res, o.test);
  return j;
}

json damping_command(const json& t, const std::filesystem::path& base, const Resolved& r, const std::string& src) {
  const auto file = resolve(base, t["data"]);
  json j;
  if (t["method"] == "free_vibration") {
    const auto csv = read_csv_columns(file, {t["time_column"], t["value_column"]}, 10);
    const auto fit = with_file(file, [&] { return fit_free_vibration(csv.data[0], csv.data[1]); });
    j = to_json(fit);
    j["points"] = csv.rows();
    j["plot"] = free_vibration_plot(csv.data[0], csv.data[1], fit);
  } else if (t["method"] == "response_spectrum") {
    if (t["record"].get<std::string>().empty()) {
      throw InputError(src, r.line_of("damping"), "damping.record", "method = \"response_spectrum\" needs the input record");
    }
    const auto rec = seismic::read_record(resolve(base, t["record"]));
    const auto csv = read_csv_columns(file, {t["period_column"], t["sa_column"]}, 2);
    std::vector<double> sa = csv.data[1];
    for (auto& v : sa) v *= seismic::kStandardGravity;
    const auto fit = with_file(file, [&] { return fit_response_spectrum(rec, csv.data[0], sa); });
    j = to_json(fit);
    j["points"] = csv.rows();
    j["plot"] = response_spectrum_plot(rec, csv.data[0], sa, fit);
    j["record"] = resolve(base, t["record"]).string();
  } else {
    const auto csv = read_csv_columns(file, {t["frequency_column"], t["amplification_column"]}, 4);
    const auto fit = with_file(file, [&] { return fit_transfer_function(csv.data[0], csv.data[1]); });
    j = to_json(fit);
    j["points"] = csv.rows();
    j["plot"] = transfer_function_plot(csv.data[0], csv.data[1], fit);
  }
  j["method"] = t["method"];
  j["data"] = file.string();
  const double f1 = t["rayleigh_f1"], f2 = t["rayleigh_f2"];
  if (f1 > 0.0 && f2 > f1) {
    const double h = j["parameters"]["h"];
    const auto rc = rayleigh_coefficients(h, f1, f2);
    j["rayleigh"] = {{"h", h}, {"f1_hz", f1}, {"f2_hz", f2}, {"a0_per_s", rc.a0_per_s}, {"a1_s", rc.a1_s},
                     {"scene_keys", {{"damping.ratio", h}, {"damping.f1", f1}, {"damping.f2", f2}}}};
  }
  return j;
}

SystemProblem system_problem(const json& v, const std::filesystem::path& base, const Resolved& r,
                             const std::string& src) {
  SystemProblem p;
  std::size_t nstarts = 0;
  for (std::size_t k = 0; k < v["parameters"].size(); ++k) {
    const auto& e = v["parameters"][k];
    const std::string key = "parameters[" + std::to_string(k) + "]";
    SystemParameter par;
    par.kind = e["parameter"] == "c" ? ParameterKind::kCohesion : e["parameter"] == "phi" ? ParameterKind::kFriction
                                                                                          : ParameterKind::kDamping;
    par.material = e["material"];
    if (par.kind != ParameterKind::kDamping && par.material.empty()) {
      throw InputError(src, r.line_of(key), key + ".material", "c and phi need the material's name");
    }
    par.lower = e["lower"];
    par.upper = e["upper"];
    const std::size_t n = 1 + e["extra_starts"].size();
    if (k == 0) nstarts = n;
    if (n != nstarts) {
      throw InputError(src, r.line_of(key + ".extra_starts"), key + ".extra_starts",
                       "every parameter needs the same number of starts (" + std::to_string(nstarts) + ")");
    }
    p.parameters.push_back(par);
  }
  p.starts.assign(nstarts, std::vector<double>(p.parameters.size()));
  for (std::size_t k = 0; k < p.parameters.size(); ++k) {
    const auto& e = v["parameters"][k];
    p.starts[0][k] = e["start"];
    for (std::size_t s = 1; s < nstarts; ++s) p.starts[s][k] = e["extra_starts"][s - 1];
  }
  std::map<std::string, std::size_t> run_index;
  for (std::size_t i = 0; i < v["runs"].size(); ++i) {
    const auto& e = v["runs"][i];
    SystemRun run;
    run.label = e["name"];
    run.scene = load_scene(resolve(base, e["scene"]));
    run.motion_scale = e["motion_scale"];
    run_index[run.label] = i;
    p.runs.push_back(std::move(run));
  }
  for (std::size_t i = 0; i < v["observations"].size(); ++i) {
    const auto& e = v["observations"][i];
    const std::string key = "observations[" + std::to_string(i) + "]";
    Observation o;
    o.run = run_index.at(e["run"].get<std::string>());
    o.sigma_m = e["sigma"];
    const std::string type = e["type"];
    o.label = key;
    if (type != "profile") {
      o.monitor = e["monitor"];
      o.component = e["component"] == "uy" ? 1 : 0;
    }
    if (type == "residual") {
      o.type = ObservationType::kResidual;
      o.value = {e["value"].get<double>()};
    } else {
      const auto file = resolve(base, e["data"]);
      const std::string xc = type == "history" ? "t_s" : "x_m";
      const std::string yc = type == "history" ? (o.component == 0 ? "ux_m" : "uy_m") : "uy_m";
      const auto csv = read_csv_columns(file, {xc, yc}, 1);
      o.type = type == "history" ? ObservationType::kHistory : ObservationType::kProfile;
      o.at = csv.data[0];
      o.value = csv.data[1];
      for (std::size_t m = 1; m < o.at.size(); ++m) {
        if (!(o.at[m] > o.at[m - 1])) {
          throw InputError(file.string(), csv.lines[m], xc, "column '" + xc + "' must increase");
        }
      }
      o.label = file.filename().string();
    }
    p.observations.push_back(std::move(o));
  }
  // Names each parameter's material in every run's scene.
  try {
    check_system_problem(p);
  } catch (const InputError& e) {
    if (!e.file().empty()) throw;
    throw InputError(src, r.line_of(e.key()), e.key(), e.detail());
  }
  return p;
}

}  // namespace

json run_calibration_file(const std::filesystem::path& file, const CalibrateOverrides& ov) {
  const auto t0 = std::chrono::steady_clock::now();
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), 0, "", "cannot open the calibration file");
  std::stringstream buf;
  buf << in.rdbuf();
  const Resolved r = validate_toml_text(buf.str(), file.string(), calibration_schema());
  const auto& v = r.value;
  const auto base = file.parent_path();
  const std::string kind = v["kind"];
  json j;
  if (kind == "strength") {
    j = strength_command(v["strength"], base, r, file.string());
  } else if (kind == "damping") {
    j = damping_command(v["damping"], base, r, file.string());
  } else {
    const auto problem = system_problem(v, base, r, file.string());
    SystemOptions o;
    const auto& s = v["system"];
    o.threads = ov.threads > 0 ? ov.threads : s["threads"].get<int>();
    o.relative_step = s["relative_step"];
    o.max_iterations = s["max_iterations"];
    o.l0_iterations = s["l0_iterations"];
    o.l0_final = s["l0_final"];
    o.final_check = s["final_check"];
    o.verbose = ov.verbose;
    try {
      j = to_json(calibrate_system(problem, o));
    } catch (const InputError& e) {
      // Observation keys refer to this file (a monitor missing from a built scene).
      if (e.key().rfind("observations[", 0) != 0) throw;
      throw InputError(file.string(), r.line_of(e.key()), e.key(), e.detail());
    }
  }
  j["kind"] = kind;
  j["file"] = file.string();
  if (!j.contains("simulations")) j["simulations"] = 0;
  j["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return j;
}

std::string calibration_schema_markdown() {
  return describe_markdown(calibration_schema(), "Calibration file format",
                           "Generated by `embank calibrate --schema-markdown` from the schema in "
                           "calibration/src/calib_file.cpp; do not edit by hand.\n");
}

}  // namespace embank::calibration
