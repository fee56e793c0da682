// The embank command line. Exit codes: 0 success, 1 run failed, 2 bad input or usage.
// With --json a subcommand prints exactly one JSON object on stdout; logs go to stderr.
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "embank/core/error.h"
#include "embank/core/scene.h"
#include "embank/core/version.h"
#include "run_driver.h"
#include "verify/verify_driver.h"

#ifndef EMBANK_SOURCE_DIR
#define EMBANK_SOURCE_DIR "."
#endif

namespace {

int print_input_error(const embank::InputError& e, bool json) {
  if (json) {
    std::cout << nlohmann::json{{"error", e.what()}, {"file", e.file()}, {"line", e.line()},
                                {"key", e.key()}, {"exit_code", 2}}
                     .dump()
              << std::endl;
  }
  std::fprintf(stderr, "embank: error: %s\n", e.what());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"embank: seismic assessment of earth embankments with the MPS method"};
  app.set_version_flag("--version", std::string(embank::version()) + " (" + embank::git_describe() + ")");
  app.require_subcommand(1);

  bool json = false;

  // embank run
  auto* run = app.add_subcommand("run", "Run a scene: DIR/results.h5, results.xdmf, summary.json");
  std::string run_scene_file, out_dir = "results";
  int threads = 0;
  bool no_progress = false;
  run->add_option("scene", run_scene_file, "Scene file (TOML)")->required();
  run->add_option("-o,--output", out_dir, "Output folder")->capture_default_str();
  run->add_option("--threads", threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)")
      ->check(CLI::Range(1, 1024));
  run->add_flag("--no-progress", no_progress, "No progress display");
  run->add_flag("--json", json, "Print the summary as one JSON object on stdout");

  // embank scene check|schema
  auto* scene = app.add_subcommand("scene", "Scene files");
  scene->require_subcommand(1);
  auto* check = scene->add_subcommand("check", "Validate a scene and print it fully resolved");
  std::string check_file;
  check->add_option("file", check_file, "Scene file (TOML)")->required();
  check->add_flag("--json", json, "Print the resolved scene as JSON");
  auto* schema = scene->add_subcommand("schema", "Print the documented scene schema");
  bool markdown = false;
  schema->add_flag("--markdown", markdown, "Markdown (docs/scene-format.md)");
  schema->add_flag("--json", json, "Machine-readable JSON");

  // embank verify
  auto* verify = app.add_subcommand("verify", "Verification cases against analytic references");
  embank::verify::DriverOptions vopt;
  verify->add_option("cases", vopt.cases, "Case names (patch, plate, column, gravity, damping)");
  verify->add_flag("--all", vopt.all, "Every case");
  verify->add_flag("--quick", vopt.quick, "Coarsest resolution only, against stored regression values");
  verify->add_flag("--json", json, "One JSON object {\"cases\": [...]}");
  verify->add_flag("--update-doc", vopt.update_doc, "Rewrite the table in docs/verification.md");
  verify->add_flag("--update-regression", vopt.update_regression,
                   "With --quick: rewrite tests/data/verify_quick.json");
  bool no_cache = false;
  verify->add_flag("--no-cache", no_cache, "Recompute even if a cached result exists");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  try {
    if (*run) {
      if (threads > 0) omp_set_num_threads(threads);
      const embank::Scene s = embank::load_scene(run_scene_file);
      embank::app::RunOptions opt;
      opt.out_dir = out_dir;
      opt.threads = threads;
      opt.progress = !no_progress;
      const auto summary = embank::app::run_scene(s, opt);
      if (json) std::cout << summary.dump() << std::endl;
      std::fprintf(stderr, "results: %s (ParaView: %s), summary: %s/summary.json\n",
                   summary["results"].get<std::string>().c_str(), summary["xdmf"].get<std::string>().c_str(),
                   out_dir.c_str());
      return 0;
    }
    if (*check) {
      const embank::Scene s = embank::load_scene(check_file);
      if (json) {
        std::cout << embank::scene_to_json(s).dump() << std::endl;
      } else {
        std::cout << embank::scene_to_toml(s) << std::endl;
      }
      return 0;
    }
    if (*schema) {
      if (json) {
        std::cout << embank::scene_schema_json().dump() << std::endl;
      } else if (markdown) {
        std::cout << embank::scene_schema_markdown();
      } else {
        std::cout << embank::scene_schema_text();
      }
      return 0;
    }
    if (*verify) {
      if (!vopt.all && vopt.cases.empty()) {
        throw embank::InputError("", 0, "verify", "name one or more cases, or --all");
      }
      vopt.json = json;
      vopt.use_cache = !no_cache;
      vopt.source_dir = std::getenv("EMBANK_SOURCE_DIR") ? std::getenv("EMBANK_SOURCE_DIR") : EMBANK_SOURCE_DIR;
      vopt.cache_dir = std::filesystem::path(EMBANK_BUILD_DIR) / "verify-cache";
      return embank::verify::run_verify(vopt);
    }
  } catch (const embank::InputError& e) {
    return print_input_error(e, json);
  } catch (const embank::RunError& e) {
    if (json) std::cout << nlohmann::json{{"error", e.what()}, {"exit_code", 1}}.dump() << std::endl;
    std::fprintf(stderr, "embank: run failed: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    if (json) std::cout << nlohmann::json{{"error", e.what()}, {"exit_code", 1}}.dump() << std::endl;
    std::fprintf(stderr, "embank: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
