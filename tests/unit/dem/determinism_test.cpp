// Reproducibility: same input and thread count -> bit-identical state; deterministic mode ->
// bit-identical across thread counts; checkpoint/restore -> bit-identical continuation.
#include <gtest/gtest.h>

#include <filesystem>

#include "control/cell_servo.hpp"
#include "support/scenes.hpp"

using namespace grainlab;
using namespace grainlab::dem;
using namespace grainlab::control;  // the cell servo drives the cells these tests load

namespace {

// A confined, frictional, damped assembly squeezed by moving walls: contacts form and break,
// the neighbour list is rebuilt and re-sorted, the walls carry history.
World squeezed_assembly(int threads, bool deterministic) {
  auto box = test::cube_box(6e-3);
  auto s = test::random_cloud(500, 0.2e-3, 0.45e-3, box, 99, 2500.0, 2.0);
  WorldDef def;
  def.particle_law = LinearSpringCoulomb{.k_n = 3e7, .k_s = 1e7, .mu = 0.453};
  def.wall_law = LinearSpringCoulomb{.k_n = 3e7, .k_s = 1e7, .mu = 0.2};
  def.local_damping = 0.3;
  def.threads = threads;
  def.deterministic = deterministic;
  def.resort_every = 2;
  World w = test::grown_assembly(def, s, box, 0.62, 5e-5, 200);
  for (int fc = 0; fc < face_count; ++fc)
    w.walls().velocity[fc] = is_plus(static_cast<Face>(fc)) ? -0.2 : 0.2;
  return w;
}

// The same in a periodic cell: a loose frictional cloud with random velocities (spheres cross
// the faces and are wrapped) compressed by the cell servo to 200 kPa, so that contacts across
// the faces form, the cell shrinks and the neighbour list is rebuilt with new images.
void install_cell_servo(World& w) {
  w.add_end_of_step_hook([](World& world) {
    const std::array<CellAxisCommand, 3> cmd{{{true, 200e3}, {true, 200e3}, {true, 200e3}}};
    set_axial_rates(world.cell(), cell_servo_rates(world.cell(), cmd, 0.5, cell_max_strain_rates(world.cell(), 5.0),
                                                   world.time_step()));
  });
}
World periodic_assembly(int threads, bool deterministic, ContactLaw law = LinearSpringCoulomb{.k_n = 3e7, .k_s = 1e7, .mu = 0.453}) {
  const double L = 6e-3;
  auto s = test::random_cloud(500, 0.28e-3, 0.45e-3, test::cube_box(L), 77, 2500.0, 2.0);  // φ ≈ 0.49
  WorldDef def;
  def.particle_law = law;
  def.local_damping = 0.3;
  def.threads = threads;
  def.deterministic = deterministic;
  def.resort_every = 2;
  auto w = World::create(def, s, PeriodicCell::box({L, L, L}));
  if (!w) throw std::runtime_error(w.error().message);
  install_cell_servo(*w);
  return std::move(*w);
}

}  // namespace

TEST(Determinism, PeriodicCellIsIdenticalAtOneAndTwoThreadsAndAfterACheckpoint) {
  World one = periodic_assembly(1, true), two = periodic_assembly(2, true);
  ASSERT_TRUE(one.step(8000));
  ASSERT_TRUE(two.step(8000));
  EXPECT_EQ(one.state_hash(), two.state_hash());
  EXPECT_GT(one.profile().pair_rebuilds, 5u);
  const Measures m = one.measure();
  EXPECT_GT(m.contacts, 300u);
  std::size_t across = 0;
  one.for_each_contact([&](const ContactView& c) { across += norm(c.branch - (one.particles().x[c.b] - one.particles().x[c.a])) > 0; });
  EXPECT_GT(across, 20u) << "contacts across the cell faces";
  EXPECT_LT(one.cell().volume(), 0.9 * 6e-3 * 6e-3 * 6e-3) << "the servo compressed the cell";

  const auto path = std::filesystem::temp_directory_path() / "grainlab_ckpt_periodic.bin";
  ASSERT_TRUE(two.save_checkpoint(path));
  ASSERT_TRUE(two.step(2000));
  auto back = World::load_checkpoint(path);
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_TRUE(back->periodic());
  install_cell_servo(*back);
  ASSERT_TRUE(back->step(2000));
  EXPECT_EQ(back->state_hash(), two.state_hash());
  std::filesystem::remove(path);
}

TEST(Determinism, RollingResistanceIsIdenticalAtOneAndTwoThreadsAndAfterACheckpoint) {
  // The rolling springs are contact history like the shear springs: carried through rebuilds,
  // re-sorts (a flipped pair flips its moment) and checkpoints, summed in the same fixed order.
  const ContactLaw law = LinearSpringCoulomb{.k_n = 3e7, .k_s = 1e7, .mu = 0.453, .rolling = {.mu_r = 0.1, .damping = 0.3}};
  World one = periodic_assembly(1, true, law), two = periodic_assembly(2, true, law);
  ASSERT_TRUE(one.step(6000));
  ASSERT_TRUE(two.step(6000));
  EXPECT_EQ(one.state_hash(), two.state_hash());
  EXPECT_GT(one.profile().resorts, 1u);
  EXPECT_GT(one.measure().rolling_elastic_energy, 0.0);
  World plain = periodic_assembly(1, true);
  ASSERT_TRUE(plain.step(6000));
  EXPECT_NE(plain.state_hash(), one.state_hash()) << "the rolling moments changed the motion";
  const auto path = std::filesystem::temp_directory_path() / "grainlab_ckpt_rolling.bin";
  ASSERT_TRUE(two.save_checkpoint(path));
  ASSERT_TRUE(two.step(1500));
  auto back = World::load_checkpoint(path);
  ASSERT_TRUE(back) << back.error().message;
  install_cell_servo(*back);
  ASSERT_TRUE(back->step(1500));
  EXPECT_EQ(back->state_hash(), two.state_hash());
  std::filesystem::remove(path);
}

TEST(Determinism, SameInputSameThreadsSameHash) {
  for (bool det : {true, false}) {
    World a = squeezed_assembly(2, det), b = squeezed_assembly(2, det);
    ASSERT_TRUE(a.step(3000));
    ASSERT_TRUE(b.step(3000));
    EXPECT_EQ(a.state_hash(), b.state_hash()) << "deterministic = " << det;
    EXPECT_GT(a.profile().pair_rebuilds, 2u);
    EXPECT_GT(a.measure().wall_contacts, 10u);
  }
}

TEST(Determinism, DeterministicModeIsIdenticalAtOneToFourThreads) {
  World one = squeezed_assembly(1, true);
  ASSERT_TRUE(one.step(3000));
  // Three and four blocks: a sphere can then receive reactions from several earlier blocks, and
  // every block (not only the first) must make the spheres it reaches gather all their incoming
  // pairs (World::partition_blocks) — which two blocks do not exercise.
  for (int threads : {2, 3, 4}) {
    World many = squeezed_assembly(threads, true);
    ASSERT_TRUE(many.step(3000));
    EXPECT_EQ(one.state_hash(), many.state_hash()) << threads << " threads";
  }
  // Changing the thread count of a running world keeps it identical to one that never changed
  // it: set_threads re-partitions without a neighbour rebuild, so the rebuild and re-sort
  // schedule (and with it the summation order) is untouched, and no per-pair reaction of one
  // partition is gathered by the next. Switched every 100 steps, between rebuilds.
  World switched = squeezed_assembly(1, true);
  for (int k = 0; k < 30; ++k) {
    switched.set_threads(k % 2 == 0 ? 2 : 1);
    ASSERT_TRUE(switched.step(100));
  }
  EXPECT_EQ(switched.profile().pair_rebuilds, one.profile().pair_rebuilds);
  EXPECT_EQ(switched.profile().resorts, one.profile().resorts);
  EXPECT_EQ(switched.state_hash(), one.state_hash());
}

TEST(Determinism, SwitchingTheModeDoesNotRebuild) {
  // On one thread the block scatter and the deterministic sums are the same sums, so a world
  // that switches its mode every 100 steps stays identical to one that never does, which it
  // could not if the switch rebuilt the neighbour list (the re-sorts would move).
  World a = squeezed_assembly(1, true), b = squeezed_assembly(1, true);
  for (int k = 0; k < 10; ++k) {
    a.set_deterministic(k % 2 == 1);
    ASSERT_TRUE(a.step(100));
  }
  ASSERT_TRUE(b.step(1000));
  EXPECT_EQ(a.profile().pair_rebuilds, b.profile().pair_rebuilds);
  EXPECT_EQ(a.profile().resorts, b.profile().resorts);
  EXPECT_EQ(a.state_hash(), b.state_hash());
}

TEST(Checkpoint, RestoredRunContinuesBitIdentically) {
  const auto path = std::filesystem::temp_directory_path() / "grainlab_ckpt_test.bin";
  World a = squeezed_assembly(2, true);
  ASSERT_TRUE(a.step(1200));
  ASSERT_TRUE(a.save_checkpoint(path));
  ASSERT_TRUE(a.step(1800));
  auto b = World::load_checkpoint(path);
  ASSERT_TRUE(b) << b.error().message;
  for (int fc = 0; fc < face_count; ++fc) EXPECT_EQ(b->walls().velocity[fc], a.walls().velocity[fc]);
  ASSERT_TRUE(b->step(1800));
  EXPECT_EQ(a.state_hash(), b->state_hash());
  EXPECT_EQ(a.step_count(), b->step_count());
  std::filesystem::remove(path);
}

TEST(Checkpoint, CorruptFileIsAClearError) {
  const auto path = std::filesystem::temp_directory_path() / "grainlab_ckpt_bad.bin";
  World a = squeezed_assembly(1, true);
  ASSERT_TRUE(a.save_checkpoint(path));
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  auto b = World::load_checkpoint(path);
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().message.find("truncated"), std::string::npos) << b.error().message;
  auto c = World::load_checkpoint("/nonexistent/ckpt.bin");
  ASSERT_FALSE(c);
  std::filesystem::remove(path);
}
