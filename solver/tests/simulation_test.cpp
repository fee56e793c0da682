// Whole-simulation properties: conservation, determinism across threads, diagnosis.
#include <omp.h>

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "embank/core/error.h"
#include "embank/solver/simulation.h"
#include "test_scenes.h"

namespace embank::solver {
namespace {

using testing::block_over_floor;
using testing::block_scene;

void randomise(Simulation& sim, double speed, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-speed, speed);
  auto& ps = sim.particles();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ps.v[i] = Vec2(u(rng), u(rng));
    ps.omega[i] = u(rng) / sim.scene().lattice.l0;
  }
}

struct Momenta {
  Vec2 p = Vec2::Zero();
  double l = 0.0, scale_p = 0.0, scale_l = 0.0;
};

Momenta momenta(const ParticleSet& ps) {
  Momenta m;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    m.p += ps.mass[i] * ps.v[i];
    m.scale_p += ps.mass[i] * ps.v[i].norm();
    const double lx = ps.mass[i] * (ps.x[i].x() * ps.v[i].y() - ps.x[i].y() * ps.v[i].x());
    m.l += lx + ps.inertia[i] * ps.omega[i];
    m.scale_l += std::abs(lx) + std::abs(ps.inertia[i] * ps.omega[i]);
  }
  return m;
}

// Linear and angular momentum (orbital + spin) of a free body are constant to round-off:
// the pair forces are antisymmetric and the spin torques balance their moments (9)-(12).
TEST(Simulation, FreeBodyConservesMomentum) {
  for (double h : {0.0, 0.05}) {
    Scene s = block_scene(3.0, 2.0, 0.1);
    s.damping.ratio = h;  // stiffness-proportional damping is internal too; mass part acts on v
    s.damping.f1 = 1.0;
    s.damping.f2 = 50.0;
    Simulation sim(s);
    randomise(sim, 0.05, 1);
    sim.begin_stage("dynamic");
    const Momenta m0 = momenta(sim.particles());
    for (int k = 0; k < 300; ++k) sim.step(false, false);
    const Momenta m1 = momenta(sim.particles());
    if (h == 0.0) {
      EXPECT_LT((m1.p - m0.p).norm() / m0.scale_p, 1e-13);
      EXPECT_LT(std::abs(m1.l - m0.l) / m0.scale_l, 1e-13);
    } else {
      // Mass-proportional damping removes momentum; the internal (stiffness) part does not,
      // so only the part lost to alpha m v is checked against its own bookkeeping elsewhere.
      EXPECT_LT(m1.scale_p, m0.scale_p);
    }
  }
}

// Undamped free vibration: kinetic + strain energy stays constant (leapfrog: bounded
// oscillation, no drift). The drift over 2000 steps is stated by the assertion bound.
TEST(Simulation, UndampedFreeVibrationConservesEnergy) {
  Scene s = block_scene(2.0, 1.0, 0.1);
  Simulation sim(s);
  randomise(sim, 1e-3, 2);
  sim.begin_stage("dynamic");
  double e0 = -1.0, worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    sim.step(false, k % 20 == 0);
    if (k % 20 == 0) {
      const double e = sim.energy().kinetic + sim.energy().strain;
      if (e0 < 0.0) e0 = e;
      worst = std::max(worst, std::abs(e - e0) / e0);
    }
  }
  EXPECT_LT(worst, 2e-3) << "relative energy excursion " << worst;
  EXPECT_LT(sim.energy().balance_error(), 2e-3);
}

// Results do not depend on the number of threads: gather-style kernels and fixed-order
// reductions. The block is above the parallel threshold so that two threads really run.
TEST(Simulation, BitwiseIdenticalWithOneAndTwoThreads) {
  for (const double cutoff : {0.0, 100.0}) {  // Rayleigh's dashpot, the Maxwell element
  auto run = [cutoff](int threads) {
    omp_set_num_threads(threads);
    Scene s = block_scene(6.0, 4.0, 0.1);  // about 2800 particles
    s.damping.ratio = 0.05;
    s.damping.f1 = 2.0;
    s.damping.f2 = 20.0;
    s.damping.cutoff = cutoff;
    s.physics.gravity = {0.0, -9.81};
    WallSpec base;
    base.name = "base";
    base.material = "soil";
    base.x_min = 0.0;
    base.x_max = 6.0;
    base.y_min = -0.4;
    base.y_max = 0.0;
    base.motion.type = MotionType::kRicker;
    base.motion.amplitude = 2.0;
    base.motion.frequency = 10.0;
    base.motion.t0 = 0.01;
    s.walls.push_back(base);
    Simulation sim(s);
    randomise(sim, 1e-3, 3);
    sim.begin_stage("dynamic");
    for (int k = 0; k < 120; ++k) sim.step(false, k % 10 == 0);
    return std::make_pair(sim.particles().x, sim.energy().strain);
  };
  const auto one = run(1);
  const auto two = run(2);
  omp_set_num_threads(1);
  ASSERT_GT(one.first.size(), 2048u);
  ASSERT_EQ(one.first.size(), two.first.size());
  for (std::size_t i = 0; i < one.first.size(); ++i) {
    ASSERT_EQ(one.first[i].x(), two.first[i].x()) << i << " cutoff " << cutoff;
    ASSERT_EQ(one.first[i].y(), two.first[i].y()) << i << " cutoff " << cutoff;
  }
  EXPECT_EQ(one.second, two.second);
  }
}

// A body moving rigidly with the base feels no mass-proportional damping: the damping
// acts on the velocity relative to the base (formulation.md, Damping).
TEST(Simulation, RigidMotionWithTheBaseIsNotDamped) {
  Scene s = block_scene(2.0, 1.0, 0.1);
  s.damping.ratio = 0.2;
  s.damping.f1 = 1.0;
  s.damping.f2 = 10.0;
  WallSpec base;
  base.name = "base";
  base.material = "soil";
  base.x_min = 0.0;
  base.x_max = 2.0;
  base.y_min = -0.4;
  base.y_max = 0.0;
  // Velocity 1 m/s in x, constant over the test (a sine at its crest).
  base.motion.type = MotionType::kSine;
  base.motion.quantity = MotionQuantity::kVelocity;
  base.motion.amplitude = 1.0;
  base.motion.frequency = 1e-6;
  base.motion.t0 = -0.25e6;
  s.walls.push_back(base);
  Simulation sim(s);
  sim.begin_stage("dynamic");
  for (std::size_t i = 0; i < sim.particles().size(); ++i) sim.particles().v[i] = Vec2(1.0, 0.0);
  for (int k = 0; k < 200; ++k) sim.step(false, false);
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    EXPECT_NEAR(sim.particles().v[i].x(), 1.0, 1e-9) << i;
    EXPECT_NEAR(sim.particles().v[i].y(), 0.0, 1e-9) << i;
  }
}

// An unstable run stops with a diagnosis naming the step, time, particle and quantity.
TEST(Simulation, InstabilityStopsWithDiagnosis) {
  Scene s = block_scene(1.0, 1.0, 0.1);
  Simulation probe(s);
  s.time.dt = 20.0 * probe.time_step().dt_stability;
  s.domain = {-2.0, 3.0, -2.0, 3.0, false};
  Simulation sim(s);
  randomise(sim, 1e-3, 4);
  sim.begin_stage("dynamic");
  try {
    for (int k = 0; k < 10000; ++k) sim.step(false, false);
    FAIL() << "no instability detected";
  } catch (const RunError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("step"), std::string::npos) << m;
    EXPECT_NE(m.find("t = "), std::string::npos) << m;
    EXPECT_NE(m.find("particle"), std::string::npos) << m;
    EXPECT_TRUE(m.find("left the domain") != std::string::npos || m.find("non-finite") != std::string::npos) << m;
  }
}

// The automatic step is the smaller of the Courant and the stability limits and the
// stability limit shrinks with stiffness-proportional damping as (sqrt(1+xi^2) - xi).
TEST(Simulation, AutomaticTimeStepLimits) {
  Scene s = block_scene(1.0, 1.0, 0.1);
  s.time.courant = 0.9;
  Simulation undamped(s);
  const auto& a = undamped.time_step();
  EXPECT_GT(a.omega_max, 0.0);
  EXPECT_DOUBLE_EQ(a.dt, std::min(a.dt_courant, a.dt_stability));
  s.damping.ratio = 0.1;
  s.damping.f1 = 10.0;
  s.damping.f2 = 1000.0;
  Simulation damped(s);
  const auto& b = damped.time_step();
  const double xi = 0.5 * damped.damping().beta * b.omega_max;
  EXPECT_NEAR(b.dt_stability / a.dt_stability, std::sqrt(1 + xi * xi) - xi, 1e-12);
  EXPECT_LT(b.dt_stability, a.dt_stability);
  // The Maxwell element: the undamped limit of the spring-stiffened operator.
  s.damping.cutoff = 3000.0;
  Simulation maxwell(s);
  const double kappa = maxwell.damping().kappa();
  EXPECT_GT(kappa, 0.0);
  EXPECT_NEAR(maxwell.time_step().dt_stability / a.dt_stability, 1.0 / std::sqrt(1.0 + kappa), 1e-12);
}

// The damping coefficients give h exactly at f1 and f2: Rayleigh's closed form, and for
// the Maxwell element the solved alpha, beta of its ratio (docs/formulation.md, Damping).
// Above the cutoff the element stops damping like beta K.
TEST(ViscousDamping, CoefficientsGiveTheRatioAtBothFrequencies) {
  DampingSpec d;
  d.ratio = 0.05;
  d.f1 = 2.0;
  d.f2 = 15.0;
  const double w1 = 2.0 * std::numbers::pi * d.f1, w2 = 2.0 * std::numbers::pi * d.f2;
  const ViscousDamping r = ViscousDamping::from_spec(d);
  EXPECT_DOUBLE_EQ(r.alpha, 2.0 * d.ratio * w1 * w2 / (w1 + w2));
  EXPECT_DOUBLE_EQ(r.beta, 2.0 * d.ratio / (w1 + w2));
  EXPECT_EQ(r.maxwell_rate, 0.0);
  for (double cutoff : {45.0, 75.0, 300.0}) {
    d.cutoff = cutoff;
    const ViscousDamping m = ViscousDamping::from_spec(d);
    EXPECT_NEAR(m.maxwell_rate, 2.0 * std::numbers::pi * cutoff, 1e-12);
    EXPECT_NEAR(m.ratio(w1), d.ratio, 1e-13) << cutoff;
    EXPECT_NEAR(m.ratio(w2), d.ratio, 1e-13) << cutoff;
    EXPECT_GT(m.beta, r.beta);  // beta grows to make up for the element's roll-off at f2
    // Between f1 and f2 the two ratios agree within 5 %; far above the cutoff the element
    // damps a small fraction of what the dashpot does.
    for (double f = d.f1; f <= d.f2; f += 0.5)
      EXPECT_NEAR(m.ratio(2.0 * std::numbers::pi * f), r.ratio(2.0 * std::numbers::pi * f), 0.05 * d.ratio) << f;
    const double wf = 20.0 * m.maxwell_rate;
    EXPECT_LT(m.ratio(wf), 0.1 * r.ratio(wf));
  }
}

// The Maxwell step bound on one mode of frequency w: the state (x_n, v_(n-1/2), z_(n-1))
// advanced as Simulation::step does (the stretch updated exactly from the half-step rate,
// then leapfrog with the force w^2 (x + kappa z)). Its amplification matrix keeps spectral
// radius 1 at w dt = 2 / sqrt(1 + kappa) and exceeds it 3 % above: the bound is the
// limit, within the 1.4 % docs/formulation.md states, and never above it.
TEST(ViscousDamping, StepBoundIsTheLimitOfOneModesAmplificationMatrix) {
  DampingSpec d;
  d.ratio = 0.05;
  d.f1 = 2.0;
  d.f2 = 15.0;
  for (double cutoff : {45.0, 75.0, 150.0}) {
    d.cutoff = cutoff;
    const ViscousDamping m = ViscousDamping::from_spec(d);
    const double wc = m.maxwell_rate, kappa = m.kappa();
    const auto radius = [&](double w, double dt) {
      const double decay = std::exp(-wc * dt), gain = -std::expm1(-wc * dt) / wc;
      Eigen::Matrix3d a;
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d s = Eigen::Vector3d::Unit(k);
        const double z = decay * s[2] + gain * s[1];
        const double v = s[1] - dt * w * w * (s[0] + kappa * z);
        a.col(k) = Eigen::Vector3d(s[0] + dt * v, v, z);
      }
      return a.eigenvalues().cwiseAbs().maxCoeff();
    };
    for (double w : {1600.0, 4000.0, 9000.0}) {
      const double bound = 2.0 / (w * std::sqrt(1.0 + kappa));
      EXPECT_LE(radius(w, 0.999 * bound), 1.0 + 1e-9) << cutoff << " Hz, w " << w;
      EXPECT_GT(radius(w, 1.03 * bound), 1.0 + 1e-6) << cutoff << " Hz, w " << w;
    }
  }
}

// A free block with the Maxwell element at its stability-limited step: the energy decays
// and the work of the element's force is booked, so the balance closes.
TEST(ViscousDamping, MaxwellElementIsStableAtItsStepAndBooksItsWork) {
  Scene s = block_scene(2.0, 1.0, 0.1);
  s.damping.ratio = 0.1;
  s.damping.f1 = 10.0;
  s.damping.f2 = 100.0;
  s.damping.cutoff = 300.0;
  s.time.courant = 0.99;  // the stability limit governs
  Simulation sim(s);
  ASSERT_EQ(sim.time_step().limit, "stability");
  randomise(sim, 1e-3, 5);
  sim.begin_stage("dynamic");
  double e0 = -1.0, worst = 0.0, last = 0.0;
  for (int k = 0; k < 4000; ++k) {
    sim.step(false, k % 20 == 0);
    if (k % 20 == 0) {
      last = sim.energy().kinetic + sim.energy().strain;
      if (e0 < 0.0) e0 = last;
      worst = std::max(worst, last / e0);
    }
  }
  EXPECT_LT(worst, 1.002);  // no growing mode (the leapfrog excursion of the undamped test)
  EXPECT_LT(last, 0.5 * e0);     // and it damps
  EXPECT_LT(sim.energy().balance_error(), 2e-3);
}

}  // namespace
}  // namespace embank::solver

namespace embank::solver {
namespace {

// A particle dropped on a wall rebounds with the coefficient of restitution of the contact;
// a block of bonded particles rebounds with an effective restitution of its own (the
// dashpots act on the particles, the impact on the block: the block's damping ratio is
// that of the contacts times sqrt(bottom-row mass / block mass)), stated by the second test.
// Energy is booked in both.
struct Drop {
  double restitution = 0.0, balance = 0.0;
};

Drop drop(double e, double height, LatticeType type) {
  {
    // No gravity: its impulse during the contact would bias the rebound; the block is
    // thrown at the wall instead.
    Scene s = block_over_floor(e, height > 0.05 ? 0.3 : 0.04, height, 0.2, 0.9, type);
    Simulation sim(s);
    EXPECT_NE(sim.contact(), nullptr);
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      if (sim.particles().is_soil(i)) sim.particles().v[i] = Vec2(0.0, -2.0);
    sim.begin_stage("dynamic");
    auto vcm = [&]() {
      double p = 0.0, m = 0.0;
      for (std::size_t i = 0; i < sim.particles().size(); ++i) {
        if (!sim.particles().is_soil(i)) continue;
        p += sim.particles().mass[i] * sim.particles().v[i].y();
        m += sim.particles().mass[i];
      }
      return p / m;
    };
    double v_in = 0.0, v_out = 0.0;
    bool touched = false;
    const double dt = sim.time_step().dt;
    for (int k = 0; k < static_cast<int>(0.4 / dt); ++k) {
      const double before = vcm();
      sim.step(false, k % 50 == 0);
      std::int32_t touching = 0;
      for (auto c : sim.contact()->contact_count()) touching += c;
      if (touching > 0 && !touched) {
        touched = true;
        v_in = before;
      }
      // The rebound velocity is the velocity when the contact lets go.
      if (touched && touching == 0) {
        v_out = vcm();
        break;
      }
    }
    EXPECT_TRUE(touched);
    EXPECT_LT(v_in, 0.0);
    sim.step(false, true);
    return {v_out / -v_in, sim.energy().balance_error()};
  }
}

TEST(Contact, DroppedParticleReboundsWithTheRestitution) {
  for (double e : {0.3, 0.5, 0.8}) {
    // One site on the square lattice, right above one wall particle: a single contact.
    const Drop d = drop(e, 0.04, LatticeType::kSquare);
    EXPECT_NEAR(d.restitution, e, 0.05 * e) << "restitution " << e;
    EXPECT_LT(d.balance, 0.02);
  }
}

// A particle thrown obliquely at the floor under gravity bounces, then slides on it under
// Coulomb friction until it stops: the dashpots' and the friction's losses are booked at
// the rates the leapfrog update lets them work (contact.h), so the balance holds to
// second order in dt, not first. (Booked as the drop of the tangential spring's energy and
// with the dashpot on the velocity of n - 1/2, the balance error here was 2.4 to 2.9 %.)
TEST(Contact, BouncingAndSlidingParticleBalancesItsEnergy) {
  // Without spin the grain slides; with spin it also rolls, until its rolling resistance
  // stops it.
  for (const bool spin : {false, true}) {
    for (double e : {0.3, 0.8}) {
      Scene s = block_over_floor(e, 0.04, 0.04, 0.1, 3.0, LatticeType::kSquare);
      s.domain = {-1.0, 4.0, -1.0, 1.0, false};  // room to slide along the floor
      s.physics.gravity = {0.0, -9.81};
      s.contact.spin = spin;
      s.contact.rolling_friction = spin ? 0.2 : 0.0;
      Simulation sim(s);
      ASSERT_NE(sim.contact(), nullptr);
      for (std::size_t i = 0; i < sim.particles().size(); ++i)
        if (sim.particles().is_soil(i)) sim.particles().v[i] = Vec2(1.5, -1.0);
      sim.begin_stage("dynamic");
      const double dt = sim.time_step().dt;
      const auto steps = static_cast<std::int64_t>((spin ? 4.0 : 0.8) / dt);
      double spun = 0.0;
      for (std::int64_t k = 0; k < steps; ++k) {
        sim.step(false, k + 1 == steps);
        for (std::size_t i = 0; i < sim.particles().size(); ++i)
          if (sim.particles().is_soil(i)) spun = std::max(spun, std::abs(sim.particles().omega[i]));
      }
      const EnergyState& en = sim.energy();
      double mass = 0.0;
      for (std::size_t i = 0; i < sim.particles().size(); ++i)
        if (sim.particles().is_soil(i)) mass += sim.particles().mass[i];
      EXPECT_LT(en.kinetic, 1e-3 * 0.5 * mass * (1.5 * 1.5 + 1.0));  // it slid and stopped
      EXPECT_LT(en.balance_error(), 1e-3) << "restitution " << e;
      if (spin) {
        EXPECT_GT(spun, 10.0) << "the contacts turn the grain";
      } else {
        EXPECT_EQ(spun, 0.0) << "forces through the centres";
      }
      std::printf("spin %d, restitution %.1f: contact loss %.6g J/m, balance error %.3g, largest spin %.3g rad/s\n",
                  spin, e, en.contact_loss, en.balance_error(), spun);
    }
  }
}

// Two free grains collide off-centre. With spin the contact's moments balance the moment of
// its pair of forces, so orbital plus spin angular momentum is kept to round-off; through
// the centres the friction changes it.
TEST(Contact, OffCentreCollisionKeepsAngularMomentumWithSpin) {
  for (const bool spin : {false, true}) {
    Scene s = block_scene(0.04, 0.04, 0.05);
    s.lattice.type = LatticeType::kSquare;
    s.domain = {-2.0, 2.0, -2.0, 2.0, false};
    BodySpec other = s.bodies[0];
    other.name = "other";
    other.x_min = 0.5;
    other.x_max = 0.54;
    s.bodies.push_back(other);
    s.contact.mode = ContactMode::kOn;
    s.contact.restitution = 0.5;
    s.contact.stiffness_factor = 0.02;
    s.contact.friction_angle = 30.0;
    s.contact.spin = spin;
    Simulation sim(s);
    ParticleSet& ps = sim.particles();
    ASSERT_EQ(ps.size(), 2u);
    ps.x[1] = Vec2(0.5, 0.02);  // off the line of the centres by 0.4 d_c
    ps.v[0] = Vec2(1.0, 0.0);
    ps.v[1] = Vec2(-1.0, 0.0);
    sim.begin_stage("dynamic");
    const Momenta m0 = momenta(ps);
    const double dt = sim.time_step().dt;
    bool touched = false;
    for (int k = 0; k < static_cast<int>(0.5 / dt); ++k) {
      sim.step(false, false);
      if (sim.contact()->contact_count()[0] > 0) touched = true;
    }
    ASSERT_TRUE(touched);
    const Momenta m1 = momenta(ps);
    EXPECT_LT((m1.p - m0.p).norm() / m0.scale_p, 1e-13);
    const double dl = std::abs(m1.l - m0.l) / m0.scale_l;
    if (spin) {
      EXPECT_LT(dl, 1e-12);
      EXPECT_GT(std::abs(ps.omega[0]), 1.0);
      EXPECT_EQ(ps.omega[0], ps.omega[1]);  // equal moments on equal grains
    } else {
      EXPECT_GT(dl, 1e-3);
    }
    std::printf("spin %d: angular momentum change %.3g of its scale, spins %.4g %.4g rad/s\n", spin, dl,
                ps.omega[0], ps.omega[1]);
  }
}

TEST(Contact, DroppedBlockReboundsWithLessDissipation) {
  const Drop one = drop(0.5, 0.04, LatticeType::kSquare), block = drop(0.5, 0.35, LatticeType::kSquare);
  EXPECT_GT(block.restitution, one.restitution);
  EXPECT_LT(block.restitution, 1.0);
  EXPECT_LT(block.balance, 0.02);
  std::printf("restitution 0.5: particle %.3f, 7-row block %.3f\n", one.restitution, block.restitution);
}

}  // namespace
}  // namespace embank::solver

namespace embank::solver {
namespace {

// Hard cases: nearly incompressible material and a 100x stiffness contrast between two
// zones stay stable at the automatic time step (gravity switched on at once, no damping,
// a few thousand steps), with the energy booked.
Scene hard_case(double nu_top, double e_ratio) {
  Scene s = block_scene(3.0, 2.0, 0.1);
  s.materials[0].poisson_ratio = nu_top;
  MaterialSpec stiff = s.materials[0];
  stiff.name = "stiff";
  stiff.poisson_ratio = 0.3;
  stiff.youngs_modulus *= e_ratio;
  s.materials.push_back(stiff);
  s.bodies[0].y_min = 1.0;  // soft on top
  BodySpec lower = s.bodies[0];
  lower.name = "foundation";
  lower.material = "stiff";
  lower.y_min = 0.0;
  lower.y_max = 1.0;
  s.bodies.push_back(lower);
  WallSpec base;
  base.name = "base";
  base.material = "stiff";
  base.x_min = 0.0;
  base.x_max = 3.0;
  base.y_min = -0.4;
  base.y_max = 0.0;
  s.walls.push_back(base);
  s.physics.gravity = {0.0, -9.81};
  return s;
}

void run_hard_case(const Scene& s, int steps) {
  Simulation sim(s);
  sim.begin_stage("dynamic");
  for (int k = 0; k < steps; ++k) sim.step(false, k + 1 == steps);
  EXPECT_LT(sim.energy().balance_error(), 0.02) << "energy balance";
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    ASSERT_TRUE(std::isfinite(sim.particles().x[i].x()));
  }
}

TEST(HardCases, NearlyIncompressibleIsStableAtTheAutomaticStep) {
  run_hard_case(hard_case(0.49, 1.0), 3000);
}

TEST(HardCases, HundredfoldStiffnessContrastIsStable) {
  run_hard_case(hard_case(0.3, 100.0), 3000);
}

}  // namespace
}  // namespace embank::solver
