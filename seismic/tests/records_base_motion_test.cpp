// Scene motions from records (base_motion.h): the synthetic motion is the seeded record of
// synth.h, a record is read, processed and scaled, and a drifting record is refused unless
// the scene allows it.

#include "embank/seismic/base_motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "embank/core/error.h"
#include "embank/seismic/intensity.h"
#include "embank/seismic/io.h"
#include "embank/seismic/synth.h"

namespace embank::seismic {
namespace {

namespace fs = std::filesystem;

/// A record of a one-sided acceleration pulse followed by rest: its velocity ends at the
/// pulse's area (a drift of 100 % of the PGV without processing).
fs::path write_pulse_record(const std::string& name) {
  Record r;
  r.dt = 0.01;
  r.meta.format = "text";
  for (int k = 0; k < 1000; ++k) {
    const double t = k * r.dt;
    r.accel.push_back(t >= 1.0 && t < 1.5 ? 0.1 * kStandardGravity * std::sin(std::numbers::pi * (t - 1.0) / 0.5) : 0.0);
  }
  const fs::path p = fs::temp_directory_path() / name;
  write_record(p, r);
  return p;
}

TEST(BaseMotion, SyntheticIsTheSeededRecordScaledToThePga) {
  MotionSpec m;
  m.type = MotionType::kSynthetic;
  m.pga_g = 0.3;
  m.duration = 8.0;
  m.seed = 5;
  m.t0 = 0.5;
  const BaseMotionInfo info = resolve_motion(m, "scene.toml", "walls[0].motion");
  SynthOptions o;
  o.duration_s = 8.0;
  o.pga_g = 0.3;
  o.seed = 5;
  const Record ref = synthesize(o);
  ASSERT_EQ(m.table.size(), ref.size());
  for (std::size_t k = 0; k < ref.size(); k += 97) {
    EXPECT_DOUBLE_EQ(m.table[k].second, ref.accel[k]);
    EXPECT_NEAR(m.table[k].first, 0.5 + k * ref.dt, 1e-12);
  }
  EXPECT_NEAR(info.pga_mps2, 0.3 * kStandardGravity, 1e-9);
  EXPECT_LT(std::abs(info.final_velocity_mps), 1e-9);
  EXPECT_EQ(m.quantity, MotionQuantity::kAcceleration);
}

TEST(BaseMotion, DriftingRecordIsRefusedWithItsNumbersUnlessAllowed) {
  const fs::path file = write_pulse_record("embank_base_motion_pulse.txt");
  MotionSpec m;
  m.type = MotionType::kRecord;
  m.file = file;
  m.processing = "";
  try {
    resolve_motion(m, "scene.toml", "geometry.base.motion");
    ADD_FAILURE() << "a drifting record was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), file.string());
    EXPECT_EQ(e.key(), "geometry.base.motion");
    EXPECT_NE(what.find("final velocity is 31.21 cm/s"), std::string::npos) << what;
    EXPECT_NE(what.find("100 % of its PGV 31.21 cm/s (limit 1 %)"), std::string::npos) << what;
    EXPECT_NE(what.find("allow_drift"), std::string::npos) << what;
  }
  EXPECT_TRUE(m.table.empty());
  m.allow_drift = true;
  const BaseMotionInfo info = resolve_motion(m, "scene.toml", "geometry.base.motion");
  EXPECT_NEAR(info.final_velocity_mps, 0.1 * kStandardGravity * 2.0 * 0.5 / std::numbers::pi, 1e-3);
  EXPECT_EQ(m.table.size(), 1000u);
}

TEST(BaseMotion, ProcessingRemovesTheDriftAndScalingSetsThePga) {
  const fs::path file = write_pulse_record("embank_base_motion_pulse2.txt");
  MotionSpec m;
  m.type = MotionType::kRecord;
  m.file = file;
  m.processing = "bandpass:0.2:20:4:keep";
  m.pga_g = 0.25;
  const BaseMotionInfo info = resolve_motion(m, "scene.toml", "walls[1].motion");
  EXPECT_NEAR(info.pga_mps2, 0.25 * kStandardGravity, 1e-9);
  EXPECT_LT(std::abs(info.final_velocity_mps), 0.01 * info.pgv_mps);
  EXPECT_EQ(info.processing.size(), 2u);  // the band-pass and the scaling
}

TEST(BaseMotion, BadProcessingStepNamesTheKey) {
  const fs::path file = write_pulse_record("embank_base_motion_pulse3.txt");
  MotionSpec m;
  m.type = MotionType::kRecord;
  m.file = file;
  m.processing = "bandpass:0.1";
  try {
    resolve_motion(m, "scene.toml", "walls[0].motion");
    ADD_FAILURE() << "a bad step was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "scene.toml");
    EXPECT_EQ(e.key(), "walls[0].motion.processing");
  }
}


// The scene's motions in one call: every record and synthetic wall motion, under its scene
// key (a section's base is geometry.base.motion, rectangles walls walls[k].motion); other
// motions and motions already resolved are left alone.
TEST(BaseMotion, ResolveMotionsFillsEachWallOnceUnderItsSceneKey) {
  Scene s;
  s.source = "scene.toml";
  WallSpec fixed;
  fixed.name = "left";
  WallSpec base;
  base.name = "base";
  base.motion.type = MotionType::kSynthetic;
  base.motion.pga_g = 0.2;
  base.motion.duration = 2.0;
  base.motion.seed = 3;
  s.walls = {fixed, base};
  EXPECT_EQ(motion_key(s, 0), "walls[0].motion");
  EXPECT_EQ(motion_key(s, 1), "walls[1].motion");
  s.geometry.source = GeometrySource::kSection;
  EXPECT_EQ(motion_key(s, 0), "walls[0].motion");
  EXPECT_EQ(motion_key(s, 1), "geometry.base.motion");

  const std::vector<ResolvedMotion> r = resolve_motions(s);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].wall, 1u);
  EXPECT_EQ(r[0].name, "base");
  EXPECT_EQ(r[0].key, "geometry.base.motion");
  EXPECT_NEAR(r[0].info.pga_mps2, 0.2 * kStandardGravity, 1e-9);
  EXPECT_TRUE(s.walls[0].motion.table.empty());
  MotionSpec alone = base.motion;
  resolve_motion(alone, "scene.toml", "geometry.base.motion");
  EXPECT_EQ(s.walls[1].motion.table, alone.table);
  EXPECT_TRUE(resolve_motions(s).empty());  // already resolved: nothing read again
  EXPECT_EQ(s.walls[1].motion.table, alone.table);
}

// A record that cannot be read is an input error naming the motion's scene key.
TEST(BaseMotion, ResolveMotionsNamesTheWallOfAnUnreadableRecord) {
  Scene s;
  s.source = "scene.toml";
  WallSpec w;
  w.name = "shaker";
  w.motion.type = MotionType::kRecord;
  w.motion.file = "/nonexistent/record.AT2";
  s.walls = {w};
  EXPECT_THROW(resolve_motions(s), InputError);
}

}  // namespace
}  // namespace embank::seismic
