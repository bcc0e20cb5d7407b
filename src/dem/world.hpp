#pragma once
// The DEM engine: spheres in a box of six rigid walls or in a periodic cell (dem/periodic_cell.hpp),
// advanced by a fixed pipeline of stages.
//
// One step (World::step), stage by stage (docs/architecture.md has the read/write table):
//   1. Neighbours   rebuild the Verlet pair list and the wall candidates when some sphere moved
//                   more than half the skin (or the walls/radii moved enough); spatial re-sort.
//   2. ForcesAndMotion  one parallel region over thread blocks of spheres (balanced by pair
//                   count): the contact law on the block's candidate pairs (history rotation,
//                   shear increment, forces), the block's sphere–wall contacts; a barrier; then
//                   the block's motion: gather of the reactions not added directly, local
//                   damping, leapfrog update of velocities and positions, displacement tracking.
//   3. WallTotals   wall forces summed over the wall contacts (serial, fixed order).
//   4. Walls        wall positions advance by their velocities (periodic cell: the contact
//                   stress is summed in slot order and the cell advances h ← (I + L·Δt)·h);
//                   end-of-step hooks run.
//
// Determinism. Every sum over contacts has a fixed order. In deterministic mode (default) the
// force on sphere k is always ((Σ over pairs (i, k), in i order) + (Σ over its own pairs (k, j),
// in j order)) + (its wall contacts, in face order), whatever the number of threads. On one
// thread that is what a direct scatter in pair order computes, at no extra cost; on several,
// a sphere that receives a reaction from another thread's block has all its incoming reactions
// written per pair and gathers them in the same order when it is moved, and every other sphere
// is scattered into directly (the same sum). Results are bit-identical at any thread count.
// The sums run in slot order, which the re-sort at every resort_every-th rebuild changes, so the
// rebuild schedule is independent of the thread count too: set_threads (and set_deterministic)
// only re-partition the thread blocks and the gather lists, never rebuild the neighbour list.
// With deterministic = false a thread adds a pair's reaction directly into spheres of its own
// block and gathers only the pairs that cross blocks: cheaper, and bit-identical for a fixed
// thread count, but not across thread counts.
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "core/expected.hpp"
#include "core/vec3.hpp"
#include "dem/contact_law.hpp"
#include "dem/neighbor/pair_search.hpp"
#include "dem/particle_store.hpp"
#include "dem/periodic_cell.hpp"
#include "dem/wall_box.hpp"

namespace grainlab::dem {

/// What bounds the spheres: six rigid walls, or a periodic cell (no walls; dem/periodic_cell.hpp).
enum class Boundary : std::int32_t { Walls = 0, Periodic = 1 };
std::string_view to_string(Boundary b);         ///< "walls" / "periodic"
Expected<Boundary> parse_boundary(std::string_view s);

struct WorldDef {
  ContactLaw particle_law = LinearSpringCoulomb{};  ///< sphere–sphere contacts
  ContactLaw wall_law = LinearSpringCoulomb{.mu = 0.0};  ///< sphere–wall (default frictionless)
  double time_step = 0.0;          ///< Δt [s]; 0 = automatic: time_step_safety × critical step
  double time_step_safety = 0.6;   ///< [-] in (0, 1], used when time_step = 0
  double local_damping = 0.0;      ///< α of local non-viscous damping [-] in [0, 1) (study: 0.628)
  double density_scale = 1.0;      ///< uniform density (mass) scaling factor [-] > 0
  double skin = 0.0;               ///< Verlet skin [m]; 0 = automatic: 0.2 × median radius
  int threads = 1;                 ///< OpenMP threads for the step
  bool deterministic = true;       ///< bit-identical results at any thread count
  int resort_every = 8;            ///< spatial re-sort every this many neighbour rebuilds (≥ 1)
  int finite_check_every = 256;    ///< steps between checks that the state is finite
  /// Walls: World::create's box is a wall box. Periodic: it is the initial periodic cell (an
  /// orthorhombic cell of the box's edges, origin at the box's lo corner), so that every builder
  /// that makes a box makes a cell too.
  Boundary boundary = Boundary::Walls;

  Expected<void> validate() const;
};

/// Initial state of one sphere.
struct SphereInit {
  Vec3 x;              ///< centre [m]
  double r;            ///< radius [m] > 0
  double density;      ///< solid density [kg/m³] > 0 (before density_scale)
  Vec3 v{}, w{};       ///< initial velocity [m/s] and angular velocity [rad/s]
};

/// Step stages, in pipeline order, each timed in StepProfile.
/// Stages of a step: the neighbour update; one fused pass of pair forces, wall contacts and
/// motion (dem/world.cpp, "Stage 2"); the wall force totals and wall motion; the hooks.
enum class Stage : int { Neighbours = 0, ForcesAndMotion, WallTotals, Hooks, Count };
const char* stage_name(Stage s);

struct StepProfile {
  std::array<double, static_cast<int>(Stage::Count)> seconds{};  ///< wall time per stage [s]
  std::uint64_t steps = 0;
  std::uint64_t pair_rebuilds = 0;
  std::uint64_t wall_rebuilds = 0;
  std::uint64_t resorts = 0;
};

/// Equilibrium and state measures (SPEC §5, §6). Stresses are compression positive.
struct Measures {
  double unbalanced_max_ratio = 0;   ///< max_k |F_k| / mean contact force (the study's ratio)
  double unbalanced_mean_ratio = 0;  ///< mean_k |F_k| / mean contact force (YADE's unbalancedForce)
  double mean_contact_force = 0;     ///< mean |F| over sphere–sphere and sphere–wall contacts [N]
  double kinetic_translational = 0;  ///< ½Σm|v|² from the half-step velocities [J]
  double kinetic_rotational = 0;     ///< ½ΣI|ω|² [J]
  double elastic_energy = 0;         ///< energy stored in contact springs, walls included [J]
  double rolling_elastic_energy = 0; ///< the rolling springs' share of elastic_energy, ½Σ|M_r|²/k_r [J]
  std::size_t contacts = 0;          ///< touching sphere–sphere pairs
  std::size_t wall_contacts = 0;     ///< touching sphere–wall pairs
  double coordination = 0;           ///< Z = 2C/N (sphere–sphere contacts)
  double coordination_no_rattlers = 0;  ///< (2C − N1)/(N − N0 − N1), N0/N1: spheres with 0/1 contacts
  std::size_t rattlers = 0;          ///< spheres with fewer than 2 contacts
  /// Share of the touching sphere–sphere contacts whose tangential force was at the Coulomb
  /// limit (|F_s| = μ·F_n, the spring capped) in the last force evaluation [-]. A packing at
  /// rest has ≈ 0; a network that creeps under a constant stress has a lasting share of sliding
  /// contacts (docs/specimens.md §3). 0 before the first step.
  double sliding_fraction = 0;
  Mat3 love_weber_stress;            ///< (1/V)Σ f⊗l over all contacts, V = box or cell volume [Pa]
  /// (1/V)Σ m·u⊗u [Pa], u the velocity (the fluctuation in a periodic cell): the kinetic part of
  /// the mean stress, reported beside the contact part (negligible in a quasi-static test).
  Mat3 kinetic_stress;
  Vec3 wall_stress;                  ///< normal stress on each axis from the wall forces [Pa] (0 in a periodic cell)
  /// The normal stress the boundary carries on each axis [Pa]: wall_stress in the wall box, the
  /// diagonal of the cell's contact stress (Love–Weber over the cell) in a periodic cell. The
  /// stress a servo controls and a test reports as σ_xx, σ_yy, σ_zz.
  Vec3 boundary_stress;
  double solid_volume = 0;           ///< Σ 4/3πr³ [m³]
  double box_volume = 0;             ///< wall box or periodic cell volume [m³]
  double void_ratio = 0;             ///< (V − V_s)/V_s
};

/// Solid fraction and void ratio inside a spherical region (PFC's "measurement sphere"): the
/// exact volume of every sphere's intersection with the region (lens formula), divided by the
/// region's volume. Away from the walls it excludes the looser layers next to them, which the
/// box void ratio (SPEC §5) includes.
struct RegionPorosity {
  double solid_fraction = 0;
  double void_ratio = 0;
};
RegionPorosity porosity_in_sphere(const class World& w, const Vec3& centre, double radius);
/// Volume of the intersection of two spheres of radii R and r whose centres are d apart [m³].
double sphere_intersection_volume(double R, double r, double d);

/// Number-mean radius [m] and effective solid density (total mass / solid volume, density and
/// mass scaling included) [kg/m³] of the spheres: the scales of the inertial number.
struct MeanSizeAndDensity {
  double r_mean = 0;
  double density = 0;
};
MeanSizeAndDensity mean_size_and_density(const class World& w);
/// Inertial time t_i = d̄·sqrt(ρ/σ) at the stress σ [s] (d̄ the number-mean diameter): the time a
/// grain takes to rearrange under σ, the natural unit for how long a packing must be watched.
double inertial_time(const class World& w, double stress);

/// One touching contact as seen from outside (for stress/fabric analysis and snapshots).
struct ContactView {
  std::uint32_t a, b;  ///< particle slots; b = wall face index when is_wall
  bool is_wall;
  Vec3 point;          ///< contact point [m]
  Vec3 normal;         ///< unit normal from a to b
  Vec3 force;          ///< force on b (the wall) from a [N]
  Vec3 branch;         ///< x_b − x_a (sphere pair) or contact point − x_a (wall) [m]
  bool sliding = false;  ///< sphere pair at the Coulomb limit in the last force evaluation
};

/// Version of the checkpoint format this build writes and reads.
std::uint32_t checkpoint_format_version();

/// A pair whose reaction is scattered into sphere j directly (no slot in the gather arrays).
inline constexpr std::uint32_t no_gather_slot = 0xffffffffu;

/// A callback run at the end of every step (servo controllers, recorders).
using EndOfStepHook = std::function<void(class World&)>;

class World {
 public:
  /// Validates everything (parameters, radii, positions inside the box, finiteness, Δt below
  /// the critical step) and builds the engine.
  static Expected<World> create(const WorldDef& def, std::span<const SphereInit> spheres,
                                const WallBox& box);
  /// The same in a periodic cell (no walls): centres anywhere (wrapped into the cell), `v` the
  /// fluctuating velocity; every width of the cell at least 2·(2·r_max + skin).
  static Expected<World> create(const WorldDef& def, std::span<const SphereInit> spheres,
                                const PeriodicCell& cell);

  /// Advances `n` steps. Fails (and stops) if the state becomes non-finite.
  Expected<void> step(std::uint64_t n = 1);

  const WorldDef& def() const { return def_; }
  const ParticleStore& particles() const { return p_; }
  /// Mutable access for callers that set positions/velocities directly (tests, protocols);
  /// call notify_moved() afterwards so that the neighbour list is rebuilt.
  ParticleStore& particles_mutable() { return p_; }
  void notify_moved() { force_rebuild_ = true; }

  WallBox& walls() { return walls_; }
  const WallBox& walls() const { return walls_; }
  /// A periodic cell instead of walls (then walls() is an empty box that nothing touches).
  bool periodic() const { return periodic_; }
  /// The cell of a periodic world; set its velocity_gradient to deform it.
  PeriodicCell& cell() { return cell_; }
  const PeriodicCell& cell() const { return cell_; }
  /// The volume the spheres fill: the wall box's or the cell's [m³].
  double volume() const { return periodic_ ? cell_.volume() : walls_.volume(); }

  double time_step() const { return dt_; }
  double time() const { return time_; }
  std::uint64_t step_count() const { return steps_; }
  double skin() const { return skin_; }
  /// Number-mean sphere radius [m] (kept with the masses: changes with the radii only).
  double mean_radius() const { return r_mean_; }
  /// Number-mean sphere mass [kg] (density scaling included).
  double mean_mass() const { return m_mean_; }
  const StepProfile& profile() const { return profile_; }
  void reset_profile() { profile_ = {}; }

  /// The critical time step of the current spheres: min over spheres of sqrt(m/(2k_n)) and of
  /// sqrt(I/(2k_s r²)) (two-body bounds, SPEC §4), with the largest stiffness of either law.
  double critical_time_step() const;

  /// Multiplies every radius by `factor` (radius expansion); masses follow at fixed density.
  Expected<void> scale_radii(double factor);
  /// Scales the whole scene about the origin by `factor`: positions, radii, walls, velocities,
  /// and the shear springs and normal forces (forces of a linear law scale with length), so
  /// that the contact network is kept. Masses follow at fixed density.
  Expected<void> scale_scene(double factor);
  /// Replaces the contact laws (e.g. friction changed between preparation and shearing).
  Expected<void> set_particle_law(const ContactLaw& law);
  Expected<void> set_wall_law(const ContactLaw& law);
  /// Changes the local damping coefficient α in [0, 1).
  Expected<void> set_local_damping(double alpha);
  /// Changes the time step Δt for the following steps (0 < Δt ≤ critical_time_step()); the
  /// half-step velocities are kept as they are. For convergence checks in Δt on one state.
  Expected<void> set_time_step(double dt);
  /// Changes the thread count (results stay identical in deterministic mode). Re-partitions the
  /// thread blocks only: no neighbour rebuild, so the rebuild and re-sort schedule, and with it
  /// every later sum, is that of a run that never changed its thread count.
  void set_threads(int threads);
  /// Switches between deterministic (any thread count) and block-scatter accumulation; like
  /// set_threads, without a neighbour rebuild.
  void set_deterministic(bool on);
  /// Candidate pairs in the Verlet list (touching or within the skin).
  std::size_t neighbour_pairs() const { return pair_j_.size(); }

  void add_end_of_step_hook(EndOfStepHook hook) { hooks_.push_back(std::move(hook)); }
  void clear_hooks() { hooks_.clear(); }

  Measures measure() const;
  /// Calls `fn` for every touching contact in the fixed contact order.
  void for_each_contact(const std::function<void(const ContactView&)>& fn) const;

  /// 64-bit hash of the full dynamic state (particles, contact history, walls, clock).
  std::uint64_t state_hash() const;

  /// Saves / restores the full state, contact history and settings included. Continuing a
  /// restored world is bit-identical to continuing the original.
  Expected<void> save_checkpoint(const std::filesystem::path& path) const;
  static Expected<World> load_checkpoint(const std::filesystem::path& path);

 private:
  World() = default;
  Expected<void> init_spheres(const WorldDef& def, std::span<const SphereInit> spheres);
  Expected<void> update_neighbours_if_needed();
  Expected<void> rebuild_pairs();
  void wrap_into_cell();
  /// Branch vector of pair q of sphere i: x_j − x_i (+ h·n in a periodic cell).
  Vec3 branch(std::uint32_t i, std::uint32_t q) const {
    Vec3 d = p_.x[pair_j_[q]] - p_.x[i];
    if (periodic_ && !image_[q].is_zero())
      d += cell_.h * Vec3{double(image_[q].n[0]), double(image_[q].n[1]), double(image_[q].n[2])};
    return d;
  }
  void sum_cell_stress();
  void rebuild_walls();
  void resort_particles();
  void partition_blocks();
  void repartition();  // new thread count or mode: blocks and gather lists only, no rebuild
  template <bool Periodic, bool Rolling, class Law, class WallLaw>
  void forces_and_motion(const Law& law, const WallLaw& wall_law);
  void sum_wall_forces();
  Expected<void> check_finite() const;
  void recompute_masses();

  WorldDef def_;
  ParticleStore p_;
  std::vector<double> density_;  // solid density × density_scale, by slot
  WallBox walls_;
  double dt_ = 0, time_ = 0, skin_ = 0, r_mean_ = 0, m_mean_ = 0;
  std::uint64_t steps_ = 0;

  // Verlet pair list = persistent contact table (CSR by the lower index i, j ascending).
  std::vector<std::uint32_t> pair_start_;  // size N + 1
  std::vector<std::uint32_t> pair_j_;
  std::vector<Vec3> shear_;                // shear spring force on j from i [N] (history)
  std::vector<double> fn_;                 // normal force magnitude at t [N]
  std::vector<Vec3> roll_;                 // rolling spring moment on j from i [N·m] (history); empty without rolling resistance
  std::vector<std::uint8_t> touching_;     // ≠ 0 while a pair's history/reaction may be non-zero; 2: sliding at the last force evaluation
  // The gather: the force / moment on j of each gathered pair, stored in gather order (sphere j's
  // incoming pairs at rev_start_[j] … rev_start_[j + 1], in ascending pair order), and each
  // pair's slot there (no_gather_slot: scattered directly). Only gathered pairs have a slot, so
  // one thread allocates none (48 B per pair saved; docs/performance.md).
  std::vector<Vec3> pf_, pt_;
  std::vector<std::uint32_t> rev_start_;
  std::vector<std::uint32_t> gather_slot_;
  std::vector<std::uint8_t> gathers_;      // deterministic mode: 1 = sphere j gathers all its incoming pairs
  std::vector<std::uint32_t> block_start_; // thread blocks of spheres, size threads + 1

  // Sphere–wall candidates (sorted by particle, then face) with their history.
  std::vector<std::uint32_t> wall_start_;  // size N + 1
  std::vector<std::uint8_t> wc_face_;
  std::vector<Vec3> wc_shear_, wc_force_;  // history; force on the wall from the sphere [N]
  std::vector<Vec3> wc_torque_;            // moment on the sphere from the wall [N·m]
  std::vector<double> wc_fn_;
  std::vector<std::uint8_t> wc_active_;    // 1 while the wall contact is closed

  // Rebuild bookkeeping.
  std::vector<Vec3> x_ref_;                // positions at the last pair rebuild
  Vec3 wall_lo_ref_, wall_hi_ref_;         // wall positions at the last wall rebuild
  double max_disp_ = 0;                    // max |x − x_ref| since the last pair rebuild [m]
  double growth_ = 0;                      // radius growth since the last pair rebuild [m]
  std::uint64_t rebuilds_ = 0;
  bool force_rebuild_ = true;

  // Periodic cell (periodic_ = true): the cell, its shape at the last pair rebuild, the image of
  // each pair, and each sphere's share of Σ f⊗d and of the stiffness sum (its own pairs, in j
  // order), summed in slot order after the force pass so the cell stress is the same at any
  // thread count.
  bool periodic_ = false;
  PeriodicCell cell_;
  Mat3 h_ref_;
  std::vector<PairImage> image_;
  std::vector<Mat3> sphere_stress_;
  std::vector<Mat3> sphere_stiffness_;
  std::vector<std::uint32_t> sphere_contacts_;
  std::vector<PairImage> scratch_images_;

  std::vector<EndOfStepHook> hooks_;
  StepProfile profile_;
  std::vector<PairKey> scratch_keys_;
};

}  // namespace grainlab::dem
