// Residual displacements read back from a results file written by ResultsWriter: a block
// translated rigidly relative to a moving base gives exact values.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "embank/core/error.h"
#include "embank/postproc/residual.h"
#include "embank/postproc/results_writer.h"

using namespace embank;
using namespace embank::postproc;

namespace {

struct Block {
  RunHeader header;
  std::size_t soil = 0;
};

/// A hexagonal block 10 m x 4 m (l0 = 0.5) of zone "block" on two rows of wall particles
/// of zone "base".
Block block() {
  Block b;
  const double l0 = 0.5, dy = std::sqrt(3.0) / 2.0 * l0;
  for (int j = -2; (j + 0.5) * dy < 4.0; ++j) {
    for (int i = 0; (i + 0.5 * (j & 1)) * l0 < 10.0; ++i) {
      const double x = (i + 0.5 * (j & 1)) * l0, y = (j + 0.5) * dy;
      const bool soil = j >= 0;
      b.header.x0.push_back(x);
      b.header.x0.push_back(y);
      b.header.kind.push_back(soil ? 0 : 1);
      b.header.zone.push_back(soil ? 0 : 1);
      b.header.material.push_back(0);
      b.header.volume.push_back(l0 * dy);
      b.header.mass.push_back(1.0);
      b.soil += soil;
    }
  }
  b.header.material_names = {"soil"};
  b.header.zone_names = {"block", "base"};
  b.header.code_version = "test";
  b.header.scene_json = R"({"geometry": {"source": "rectangles"}, "damping": {"reference_wall": ""}, "monitors": []})";
  return b;
}

}  // namespace

TEST(Residual, RigidTranslationRelativeToTheBaseIsExact) {
  const auto dir = std::filesystem::temp_directory_path() / "embank_residual_test";
  std::filesystem::create_directories(dir);
  const auto h5 = dir / "block.h5";
  Block b = block();
  const std::size_t n = b.header.kind.size();
  const std::vector<double> times{0.0, 1.0, 2.0, 3.0};
  {
    ResultsWriter w(h5, b.header);
    w.set_attribute("monitor_particles", "{\"corner\": " + std::to_string(n - 1) + "}");  // a soil particle
    for (double t : times) {
      std::vector<double> u(2 * n), pos(2 * n);
      for (std::size_t i = 0; i < n; ++i) {
        // Base: (0.3 t, 0.02 t); soil: the base's plus (0.1 t, -0.05 t).
        u[2 * i] = 0.3 * t + (b.header.kind[i] == 0 ? 0.1 * t : 0.0);
        u[2 * i + 1] = 0.02 * t + (b.header.kind[i] == 0 ? -0.05 * t : 0.0);
        pos[2 * i] = b.header.x0[2 * i] + u[2 * i];
        pos[2 * i + 1] = b.header.x0[2 * i + 1] + u[2 * i + 1];
      }
      Snapshot s;
      s.time = t;
      s.stage = "dynamic";
      s.count = n;
      s.position = pos.data();
      s.displacement = u.data();
      w.write_snapshot(s);
    }
    w.set_attribute("status", "completed");
    w.close();
  }
  const ResultsReader r(h5);
  ASSERT_EQ(r.snapshots().size(), times.size());
  const ResidualDisplacements res = residual_displacements(r);
  EXPECT_EQ(res.base, "base");
  ASSERT_TRUE(res.has_crest);
  ASSERT_EQ(res.time.size(), times.size());
  for (const char* name : {"crest", "crest_center", "monitor:corner"}) {
    const DisplacementSeries* s = res.find(name);
    ASSERT_NE(s, nullptr) << name;
    for (std::size_t k = 0; k < times.size(); ++k) {
      EXPECT_NEAR(s->ux[k], 0.1 * times[k], 1e-12) << name;
      EXPECT_NEAR(s->uy[k], -0.05 * times[k], 1e-12) << name;
    }
    EXPECT_NEAR(s->residual_total, std::hypot(0.3, 0.15), 1e-12);
  }
  EXPECT_NEAR(res.crest_settlement, 0.15, 1e-12);
  EXPECT_NEAR(res.crest_center_settlement, 0.15, 1e-12);
  EXPECT_NEAR(res.max_lateral, 0.3, 1e-12);
  // The crest: the top particles of the block's columns, near x = 5 for its centre.
  const DisplacementSeries* crest = res.find("crest");
  for (std::size_t i : crest->particles) EXPECT_GT(r.x0()[i][1], 4.0 - 2 * 0.5);
  const std::size_t c = res.find("crest_center")->particles[0];
  EXPECT_NEAR(r.x0()[c][0], 4.875, 0.3);
  std::filesystem::remove_all(dir);
}

TEST(Residual, SurfaceParticlesAreTheColumnTops) {
  Block b = block();
  std::vector<Vec2d> x0;
  for (std::size_t i = 0; i < b.header.kind.size(); ++i) x0.push_back({b.header.x0[2 * i], b.header.x0[2 * i + 1]});
  const auto top = surface_particles(x0, b.header.kind);
  EXPECT_EQ(top.size(), 40u);  // 20 columns of even rows and 20 of odd rows, 0.25 m apart
  for (std::size_t i : top) EXPECT_EQ(b.header.kind[i], 0);
}

TEST(Residual, NotAResultsFileIsAnInputError) {
  EXPECT_THROW(ResultsReader("/nonexistent/results.h5"), InputError);
}
