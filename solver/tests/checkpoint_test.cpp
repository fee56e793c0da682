// Checkpoints of the solver state (Simulation::checkpoint, restore): a restored simulation
// continues to the bit, and a checkpoint that does not belong to the run is refused. The
// whole runs (records, water, contact, sides, compliant base, results files) are checked
// end to end by tests/cli/restart_test.sh.
#include <cstring>
#include <map>
#include <stdexcept>

#include <gtest/gtest.h>

#include "embank/solver/simulation.h"
#include "embank/solver/state_io.h"
#include "test_scenes.h"

namespace embank::solver {
namespace {

using testing::make_material;
using testing::stage;

/// A Drucker-Prager layer under gravity on a base shaken by a Ricker pulse, Rayleigh damped:
/// geostatic, dynamic and settle stages.
Scene plastic_layer(double l0) {
  MotionSpec m;
  m.type = MotionType::kRicker;
  m.amplitude = 6.0;
  m.frequency = 4.0;
  m.t0 = 0.2;
  Scene s = testing::soil_layer(l0, make_material("soil", "drucker_prager", 2e7, 0.3, 1800.0, 2e3, 25.0), m);
  s.physics.gravity = {0.0, -9.81};
  s.damping.ratio = 0.05;
  s.damping.f1 = 2.0;
  s.damping.f2 = 20.0;
  MonitorSpec mon;
  mon.name = "top";
  mon.position = {0.0, 3.0};
  s.monitors.push_back(mon);
  StageSpec geo = stage(StageType::kGeostatic, 0.0);
  geo.max_steps = 400;
  s.stages = {geo, stage(StageType::kDynamic, 0.4), stage(StageType::kSettle, 0.1)};
  return s;
}

/// Takes a checkpoint at the n-th call between two steps, and records every history row
/// after it (monitor, base, energy), so that two runs can be compared row by row.
class Recorder : public Observer {
 public:
  explicit Recorder(long at) : at_(at) {}
  void between_steps(const Simulation& sim) override {
    if (++calls_ == at_) {
      bytes = sim.checkpoint();
      taken = true;
    }
  }
  void on_history(const Simulation& sim) override {
    if (!taken && at_ > 0) return;
    const auto& e = sim.energy();
    rows.push_back({sim.history_time(), sim.monitor_displacement(0).x(), sim.monitor_acceleration(0).y(),
                    sim.base_velocity().x(), e.kinetic, e.strain, e.plastic_loss, e.damping_loss,
                    e.balance_error()});
  }
  std::string bytes;
  bool taken = false;
  std::vector<std::vector<double>> rows;

 private:
  long at_ = 0, calls_ = 0;
};

/// Runs the stages of `sim` from the one it is in (all of them for a fresh simulation).
void run_rest(Simulation& sim, const Scene& s, Observer* obs) {
  const std::string resuming = sim.resuming_stage();
  bool started = resuming.empty();
  for (const StageSpec& st : s.run_stages()) {
    if (!started && st.name != resuming) continue;
    started = true;
    sim.run_stage(st, obs);
  }
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

bool same_state(const Simulation& a, const Simulation& b) {
  const ParticleSet &p = a.particles(), &q = b.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.x[i] != q.x[i] || p.v[i] != q.v[i] || p.x_ref[i] != q.x_ref[i]) return false;
  return same_bits(p.theta, q.theta) && same_bits(p.omega, q.omega) &&
         same_bits(a.plastic_state().plastic_strain, b.plastic_state().plastic_strain) &&
         same_bits(a.plastic_state().equivalent, b.plastic_state().equivalent) && a.time() == b.time() &&
         a.total_steps() == b.total_steps() && a.bonds_cut() == b.bonds_cut();
}

TEST(Checkpoint, ARestoredRunContinuesToTheBit) {
  const Scene s = plastic_layer(0.5);
  // Checkpoints in the middle of each stage: geostatic, dynamic, settle.
  class StageCalls : public Observer {
   public:
    void between_steps(const Simulation& sim) override { ++calls[sim.stage()]; }
    std::map<std::string, long> calls;
  } count;
  {
    Simulation a(s);
    run_rest(a, s, &count);
  }
  ASSERT_EQ(count.calls.size(), 3u);
  const long geo = count.calls["geostatic"], dyn = count.calls["dynamic"], settle = count.calls["settle"];
  ASSERT_GT(settle, 2);
  for (const long at : {geo / 2, geo + dyn / 2, geo + dyn + settle / 2}) {
    SCOPED_TRACE(at);
    Simulation a(s);
    Recorder ra(at);
    run_rest(a, s, &ra);
    ASSERT_TRUE(ra.taken);
    ASSERT_GT(a.plastic_state().equivalent.size(), 0u);

    Simulation b(s);
    b.restore(ra.bytes);
    EXPECT_FALSE(b.resuming_stage().empty());
    Recorder rb(0);
    run_rest(b, s, &rb);
    EXPECT_TRUE(b.resuming_stage().empty());
    EXPECT_TRUE(same_state(a, b));
    ASSERT_EQ(ra.rows.size(), rb.rows.size());
    for (std::size_t k = 0; k < ra.rows.size(); ++k)
      ASSERT_TRUE(same_bits(ra.rows[k], rb.rows[k])) << "history row " << k;
  }
}

// Grains that roll: a bonded block thrown along a floor wall with spinning contacts and
// rolling resistance. Checkpoints taken while it touches the floor carry the tangential and
// rolling springs of its contacts, so the restored run continues to the bit (with the
// rolling springs zeroed on load, it does not).
TEST(Checkpoint, RollingContactsContinueToTheBit) {
  Scene s = testing::block_over_floor(0.2, 0.1, 0.1, 0.15, 3.0, LatticeType::kSquare);
  s.domain = {-1.0, 4.0, -1.0, 1.0, false};
  s.physics.gravity = {0.0, -9.81};
  s.contact.spin = true;
  s.contact.rolling_friction = 0.2;
  MonitorSpec mon;
  mon.name = "block";
  mon.position = {0.05, 0.2};
  s.monitors.push_back(mon);
  s.time.duration = 0.0;  // the stage's
  s.stages = {stage(StageType::kDynamic, 1.0)};
  auto throw_block = [](Simulation& sim) {
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      if (sim.particles().is_soil(i)) sim.particles().v[i] = Vec2(1.5, -1.0);
  };
  // The calls between steps at which the block touches the floor.
  class Touches : public Observer {
   public:
    void between_steps(const Simulation& sim) override {
      ++n;
      int t = 0;
      for (const auto q : sim.contact()->contact_count()) t += q;
      if (t > 0) at.push_back(n);
    }
    long n = 0;
    std::vector<long> at;
  } touches;
  {
    Simulation a(s);
    throw_block(a);
    run_rest(a, s, &touches);
  }
  ASSERT_GT(touches.at.size(), 100u);
  const auto& t = touches.at;
  for (const long at : {t[t.size() / 3], t[t.size() / 2], t[t.size() - 10]}) {
    SCOPED_TRACE(at);
    Simulation a(s);
    throw_block(a);
    Recorder ra(at);
    run_rest(a, s, &ra);
    ASSERT_TRUE(ra.taken);
    double spin = 0.0;
    for (std::size_t i = 0; i < a.particles().size(); ++i) spin = std::max(spin, std::abs(a.particles().omega[i]));
    EXPECT_GT(spin, 1.0) << "the contacts turned the block";
    Simulation c(s);
    c.restore(ra.bytes);
    Recorder rc(0);
    run_rest(c, s, &rc);
    EXPECT_TRUE(same_state(a, c));
    ASSERT_EQ(ra.rows.size(), rc.rows.size());
    for (std::size_t k = 0; k < ra.rows.size(); ++k) ASSERT_TRUE(same_bits(ra.rows[k], rc.rows[k])) << "history row " << k;
  }
}

TEST(Checkpoint, PlasticFlowLeftItsMark) {
  // The layer must yield, or the test above would not see the plastic state restored.
  const Scene s = plastic_layer(0.5);
  Simulation a(s);
  run_rest(a, s, nullptr);
  double peak = 0.0;
  for (double e : a.plastic_state().equivalent) peak = std::max(peak, e);
  EXPECT_GT(peak, 1e-5);
}

TEST(Checkpoint, OnlyBetweenSteps) {
  const Scene s = plastic_layer(0.5);
  Simulation a(s);
  EXPECT_THROW(a.checkpoint(), std::logic_error);
}

TEST(Checkpoint, ACheckpointOfAnotherRunIsRefused) {
  const Scene s = plastic_layer(0.5);
  Simulation a(s);
  Recorder ra(700);
  run_rest(a, s, &ra);
  ASSERT_TRUE(ra.taken);
  {
    Simulation finer(plastic_layer(0.4));
    EXPECT_THROW(finer.restore(ra.bytes), CheckpointError);
  }
  {
    Simulation b(s);
    EXPECT_THROW(b.restore(ra.bytes.substr(0, ra.bytes.size() / 2)), CheckpointError);
    Simulation c(s);
    EXPECT_THROW(c.restore(ra.bytes + "x"), CheckpointError);
    Simulation d(s);
    EXPECT_THROW(d.restore("not a checkpoint"), CheckpointError);
  }
  {
    // Restored in the dynamic stage: continuing with another stage is refused.
    Simulation b(s);
    b.restore(ra.bytes);
    EXPECT_EQ(b.resuming_stage(), "dynamic");
    EXPECT_THROW(b.run_stage(s.run_stages().back(), nullptr), CheckpointError);
  }
}

}  // namespace
}  // namespace embank::solver
