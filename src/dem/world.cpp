#include "dem/world.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <omp.h>

namespace grainlab::dem {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double sphere_volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }

// 10-bit Morton code of a position in the box [lo, hi].
std::uint32_t spread_bits(std::uint32_t v) {
  v &= 0x3ff;
  v = (v | (v << 16)) & 0x030000ff;
  v = (v | (v << 8)) & 0x0300f00f;
  v = (v | (v << 4)) & 0x030c30c3;
  v = (v | (v << 2)) & 0x09249249;
  return v;
}

}  // namespace

const char* stage_name(Stage s) {
  switch (s) {
    case Stage::Neighbours: return "neighbours";
    case Stage::ForcesAndMotion: return "forces_and_motion";
    case Stage::WallTotals: return "wall_totals";
    case Stage::Hooks: return "hooks";
    default: return "?";
  }
}

Expected<void> WorldDef::validate() const {
  if (auto r = dem::validate(particle_law); !r) return make_error("particle law: {}", r.error().message);
  if (auto r = dem::validate(wall_law); !r) return make_error("wall law: {}", r.error().message);
  if (rolling_resistance(wall_law).on())
    return make_error("wall law: rolling resistance is not applied at walls (a wall is a smooth plane); "
                      "give the wall law rolling_friction = 0");
  if (!(time_step >= 0) || !std::isfinite(time_step))
    return make_error("time_step must be >= 0 s (0 = automatic), got {}", time_step);
  if (!(time_step_safety > 0 && time_step_safety <= 1))
    return make_error("time_step_safety must be in (0, 1], got {}", time_step_safety);
  if (!(local_damping >= 0 && local_damping < 1))
    return make_error("local_damping must be in [0, 1), got {}", local_damping);
  if (!(density_scale > 0) || !std::isfinite(density_scale))
    return make_error("density_scale must be > 0, got {}", density_scale);
  if (!(skin >= 0) || !std::isfinite(skin)) return make_error("skin must be >= 0 m, got {}", skin);
  if (threads < 1) return make_error("threads must be >= 1, got {}", threads);
  if (resort_every < 1) return make_error("resort_every must be >= 1, got {}", resort_every);
  if (finite_check_every < 1) return make_error("finite_check_every must be >= 1");
  return {};
}

Expected<World> World::create(const WorldDef& def, std::span<const SphereInit> spheres,
                              const WallBox& box) {
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(box.lo[a]) || !std::isfinite(box.hi[a]) || !(box.hi[a] > box.lo[a]))
      return make_error("wall box: axis {} has lo = {} >= hi = {}", "xyz"[a], box.lo[a], box.hi[a]);
  if (def.boundary == Boundary::Periodic) {
    // The box is the initial cell: same edges, centres taken relative to its lo corner.
    std::vector<SphereInit> shifted(spheres.begin(), spheres.end());
    for (SphereInit& s : shifted) s.x -= box.lo;
    return create(def, shifted, PeriodicCell::box(box.hi - box.lo));
  }
  for (std::size_t k = 0; k < spheres.size(); ++k)
    for (int a = 0; a < 3; ++a)
      if (spheres[k].x[a] < box.lo[a] || spheres[k].x[a] > box.hi[a])
        return make_error("sphere {}: centre {} = {} m is outside the wall box [{}, {}]", k, "xyz"[a],
                          spheres[k].x[a], box.lo[a], box.hi[a]);
  World w;
  w.walls_ = box;
  w.walls_.force = {};
  w.walls_.contacts = {};
  if (auto r = w.init_spheres(def, spheres); !r) return r.error();
  return w;
}

Expected<World> World::create(const WorldDef& def, std::span<const SphereInit> spheres,
                              const PeriodicCell& cell) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (!std::isfinite(cell.h(i, j)) || !std::isfinite(cell.velocity_gradient(i, j)))
        return make_error("periodic cell: non-finite cell matrix or velocity gradient");
  if (!(cell.volume() > 0))
    return make_error("periodic cell: the edge vectors (columns of h) must span a positive volume, got {} m^3",
                      cell.volume());
  World w;
  w.periodic_ = true;
  w.cell_ = cell;
  w.cell_.contact_stress = Mat3{};
  w.cell_.stiffness = Mat3{};
  w.cell_.contacts = 0;
  w.h_ref_ = cell.h;
  if (auto r = w.init_spheres(def, spheres); !r) return r.error();
  if (!w.p_.r.empty()) {
    const double r_max = *std::max_element(w.p_.r.begin(), w.p_.r.end());
    if (!periodic_widths_suffice(w.cell_, r_max, w.skin_))
      return make_error("periodic cell: its smallest width {} m is below 2·(2·r_max + skin) = {} m, so a sphere "
                        "could touch two images of another; use a larger cell (more spheres)",
                        w.cell_.min_width(), 2.0 * (2.0 * r_max + w.skin_));
  }
  w.wrap_into_cell();
  return w;
}

Expected<void> World::init_spheres(const WorldDef& def, std::span<const SphereInit> spheres) {
  if (auto r = def.validate(); !r) return r.error();
  if (spheres.size() >= 0xffffffffu) return make_error("too many spheres");
  def_ = def;
  def_.boundary = periodic_ ? Boundary::Periodic : Boundary::Walls;
  p_.resize(spheres.size());
  density_.resize(spheres.size());
  for (std::size_t k = 0; k < spheres.size(); ++k) {
    const SphereInit& s = spheres[k];
    if (!(s.r > 0) || !std::isfinite(s.r)) return make_error("sphere {}: radius must be > 0 m, got {}", k, s.r);
    if (!(s.density > 0) || !std::isfinite(s.density))
      return make_error("sphere {}: density must be > 0 kg/m^3, got {}", k, s.density);
    if (!is_finite(s.x) || !is_finite(s.v) || !is_finite(s.w))
      return make_error("sphere {}: non-finite position or velocity", k);
    p_.x[k] = s.x;
    p_.v[k] = s.v;
    p_.w[k] = s.w;
    p_.r[k] = s.r;
    p_.id[k] = static_cast<std::uint32_t>(k);
    density_[k] = s.density * def.density_scale;
  }
  recompute_masses();
  if (def.skin > 0) {
    skin_ = def.skin;
  } else if (!spheres.empty()) {
    std::vector<double> r(p_.r);
    std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2), r.end());
    skin_ = 0.2 * r[r.size() / 2];
  } else {
    skin_ = 1e-4;
  }
  const double crit = critical_time_step();
  if (def.time_step > 0) {
    if (def.time_step > crit)
      return make_error("time_step {} s is above the critical time step {} s of these spheres",
                        def.time_step, crit);
    dt_ = def.time_step;
  } else {
    dt_ = def.time_step_safety * crit;
  }
  partition_blocks();
  return {};
}

void World::wrap_into_cell() {
  // s = h⁻¹x folded into [0, 1): a sphere that left the cell re-enters at the opposite face.
  const Mat3 h_inv = inverse(cell_.h);
  for (Vec3& x : p_.x) {
    Vec3 s = h_inv * x;
    bool moved = false;
    for (int a = 0; a < 3; ++a) {
      const double f = std::floor(s[a]);
      if (f != 0.0) {
        s[a] -= f;
        moved = true;
      }
    }
    if (moved) x = cell_.h * s;
  }
}

void World::recompute_masses() {
  double r_sum = 0, m_sum = 0;
  for (std::size_t k = 0; k < p_.size(); ++k) {
    r_sum += p_.r[k];
    m_sum += density_[k] * sphere_volume(p_.r[k]);
  }
  r_mean_ = p_.r.empty() ? 0.0 : r_sum / static_cast<double>(p_.r.size());
  m_mean_ = p_.r.empty() ? 0.0 : m_sum / static_cast<double>(p_.r.size());
  for (std::size_t k = 0; k < p_.size(); ++k) {
    const double m = density_[k] * sphere_volume(p_.r[k]);
    p_.inv_m[k] = 1.0 / m;
    p_.inv_I[k] = 1.0 / (0.4 * m * p_.r[k] * p_.r[k]);
  }
}

double World::critical_time_step() const {
  // The smallest bound any sphere has under either law (a periodic world has no wall contacts,
  // but its wall law is kept, so that Δt is the same for both boundaries).
  double crit = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < p_.size(); ++k) {
    const double m = 1.0 / p_.inv_m[k], I = 1.0 / p_.inv_I[k], r = p_.r[k];
    crit = std::min({crit, dem::critical_time_step(def_.particle_law, m, I, r),
                     dem::critical_time_step(def_.wall_law, m, I, r)});
  }
  return crit;
}

Expected<void> World::scale_radii(double factor) {
  if (!(factor > 0) || !std::isfinite(factor)) return make_error("radius factor must be > 0, got {}", factor);
  double grow = 0;
  for (double& r : p_.r) {
    grow = std::max(grow, r * (factor - 1.0));
    r *= factor;
  }
  growth_ += std::max(grow, 0.0);
  recompute_masses();
  return {};
}

Expected<void> World::scale_scene(double factor) {
  if (!(factor > 0) || !std::isfinite(factor)) return make_error("scene factor must be > 0, got {}", factor);
  for (std::size_t k = 0; k < p_.size(); ++k) {
    p_.x[k] *= factor;
    p_.v[k] *= factor;
    p_.r[k] *= factor;
  }
  for (Vec3& s : shear_) s *= factor;
  for (double& f : fn_) f *= factor;
  for (Vec3& m : roll_) m *= factor * factor;  // a moment: force × length
  for (Vec3& s : wc_shear_) s *= factor;
  walls_.lo *= factor;
  walls_.hi *= factor;
  cell_.h *= factor;
  h_ref_ *= factor;
  for (double& v : walls_.velocity) v *= factor;
  recompute_masses();
  force_rebuild_ = true;
  return {};
}

Expected<void> World::set_particle_law(const ContactLaw& law) {
  if (auto r = dem::validate(law); !r) return r.error();
  def_.particle_law = law;
  // The rolling springs exist only while the law has rolling resistance: they start at zero
  // when it is switched on, and are dropped when it is switched off.
  if (!rolling_resistance(law).on()) roll_.clear();
  else if (roll_.size() != pair_j_.size()) roll_.assign(pair_j_.size(), Vec3{});
  return {};
}
Expected<void> World::set_wall_law(const ContactLaw& law) {
  if (auto r = dem::validate(law); !r) return r.error();
  if (rolling_resistance(law).on())
    return make_error("wall law: rolling resistance is not applied at walls (a wall is a smooth plane)");
  def_.wall_law = law;
  return {};
}
Expected<void> World::set_local_damping(double alpha) {
  if (!(alpha >= 0 && alpha < 1)) return make_error("local_damping must be in [0, 1), got {}", alpha);
  def_.local_damping = alpha;
  return {};
}
Expected<void> World::set_time_step(double dt) {
  const double crit = critical_time_step();
  if (!(dt > 0) || !std::isfinite(dt)) return make_error("time_step must be > 0 s, got {}", dt);
  if (dt > crit) return make_error("time_step {} s is above the critical time step {} s of these spheres", dt, crit);
  def_.time_step = dt;
  dt_ = dt;
  return {};
}
void World::set_deterministic(bool on) {
  if (def_.deterministic == on) return;
  def_.deterministic = on;
  repartition();
}
void World::set_threads(int threads) {
  threads = std::max(1, threads);
  if (threads == def_.threads) return;
  def_.threads = threads;
  repartition();
}

void World::repartition() {
  // Only the thread blocks and the gather lists follow the thread count and the mode. The pair
  // list, the rebuild bookkeeping and the slot order must not: the re-sort comes every
  // resort_every-th rebuild and sets the summation order, so a rebuild forced here (as before)
  // shifted every later re-sort and a run at 2 threads left the one at 1 thread in the last
  // bits at its next re-sort (docs/dem.md, Reproducibility). The per-pair reactions start at
  // zero, as after a rebuild or a checkpoint load: a touching pair rewrites its own before the
  // gather, an open one that the new partition gathers must read zero (partition_blocks).
  partition_blocks();
}

// ---------------------------------------------------------------------------------------------
// Stage 1: neighbours.

Expected<void> World::update_neighbours_if_needed() {
  if (periodic_) {
    // A pair's branch vector changes by its two fluctuation displacements (max_disp_ is measured
    // against the affinely moved reference) plus the affine change (h·h_ref⁻¹ − I)·d of a
    // branch no longer than the largest reach 2·r_max + skin.
    double affine = 0;
    if (!force_rebuild_ && !p_.r.empty()) {
      const double r_max = *std::max_element(p_.r.begin(), p_.r.end());
      affine = frobenius(cell_.h * inverse(h_ref_) - Mat3::identity()) * (2.0 * r_max + skin_);
    }
    if (force_rebuild_ || 2.0 * (max_disp_ + growth_) + affine > skin_) return rebuild_pairs();
    return {};
  }
  const bool pairs_stale = force_rebuild_ || 2.0 * (max_disp_ + growth_) > skin_;
  if (pairs_stale) {
    if (auto r = rebuild_pairs(); !r) return r;
    rebuild_walls();
    return {};
  }
  double wall_move = 0;
  for (int a = 0; a < 3; ++a)
    wall_move = std::max({wall_move, std::abs(walls_.lo[a] - wall_lo_ref_[a]),
                          std::abs(walls_.hi[a] - wall_hi_ref_[a])});
  if (wall_move + 2.0 * max_disp_ + growth_ > skin_) rebuild_walls();
  return {};
}

void World::resort_particles() {
  const std::size_t n = p_.size();
  Vec3 lo = p_.x.empty() ? Vec3{} : p_.x[0], hi = lo;
  for (const Vec3& x : p_.x)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], x[a]);
      hi[a] = std::max(hi[a], x[a]);
    }
  std::vector<std::uint64_t> keyed(n);
  for (std::size_t k = 0; k < n; ++k) {
    std::uint32_t code = 0;
    for (int a = 0; a < 3; ++a) {
      const double ext = hi[a] - lo[a];
      const double u = ext > 0 ? (p_.x[k][a] - lo[a]) / ext : 0.0;
      code |= spread_bits(static_cast<std::uint32_t>(std::clamp(u, 0.0, 1.0) * 1023.0)) << a;
    }
    keyed[k] = (static_cast<std::uint64_t>(code) << 32) | k;
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> perm(n), inv(n);
  for (std::size_t k = 0; k < n; ++k) {
    perm[k] = static_cast<std::uint32_t>(keyed[k] & 0xffffffffu);
    inv[perm[k]] = static_cast<std::uint32_t>(k);
  }
  p_.permute(perm);
  {
    std::vector<double> d(n);
    for (std::size_t k = 0; k < n; ++k) d[k] = density_[perm[k]];
    density_.swap(d);
  }
  // Re-key the contact history under the new slots; a pair whose order flips carries the
  // reaction, so its shear spring and its rolling moment (both on j from i) change sign.
  struct Moved {
    PairKey key;
    Vec3 shear;
    double fn;
    Vec3 roll;
  };
  const bool rolling = !roll_.empty();
  std::vector<Moved> moved;
  moved.reserve(pair_j_.size());
  for (std::uint32_t i = 0; i + 1 < pair_start_.size(); ++i)
    for (std::uint32_t q = pair_start_[i]; q < pair_start_[i + 1]; ++q) {
      const std::uint32_t a = inv[i], b = inv[pair_j_[q]];
      const Vec3 m = rolling ? roll_[q] : Vec3{};
      if (a < b) moved.push_back({make_pair_key(a, b), shear_[q], fn_[q], m});
      else moved.push_back({make_pair_key(b, a), -shear_[q], fn_[q], -m});
    }
  std::sort(moved.begin(), moved.end(), [](const Moved& u, const Moved& v) { return u.key < v.key; });
  pair_start_.assign(n + 1, 0);
  pair_j_.resize(moved.size());
  shear_.resize(moved.size());
  fn_.resize(moved.size());
  if (rolling) roll_.resize(moved.size());
  for (std::size_t q = 0; q < moved.size(); ++q) {
    ++pair_start_[key_i(moved[q].key) + 1];
    pair_j_[q] = key_j(moved[q].key);
    shear_[q] = moved[q].shear;
    fn_[q] = moved[q].fn;
    if (rolling) roll_[q] = moved[q].roll;
  }
  for (std::size_t k = 1; k <= n; ++k) pair_start_[k] += pair_start_[k - 1];
  // Wall history: remap the particle index, then sort by (particle, face).
  std::vector<std::tuple<std::uint32_t, std::uint8_t, Vec3, Vec3, double>> wc;
  for (std::uint32_t i = 0; i + 1 < wall_start_.size(); ++i)
    for (std::uint32_t q = wall_start_[i]; q < wall_start_[i + 1]; ++q)
      wc.emplace_back(inv[i], wc_face_[q], wc_shear_[q], wc_force_[q], wc_fn_[q]);
  std::sort(wc.begin(), wc.end(), [](const auto& u, const auto& v) {
    return std::tie(std::get<0>(u), std::get<1>(u)) < std::tie(std::get<0>(v), std::get<1>(v));
  });
  wall_start_.assign(n + 1, 0);
  wc_face_.resize(wc.size());
  wc_shear_.resize(wc.size());
  wc_force_.resize(wc.size());
  wc_fn_.resize(wc.size());
  for (std::size_t q = 0; q < wc.size(); ++q) {
    ++wall_start_[std::get<0>(wc[q]) + 1];
    wc_face_[q] = std::get<1>(wc[q]);
    wc_shear_[q] = std::get<2>(wc[q]);
    wc_force_[q] = std::get<3>(wc[q]);
    wc_fn_[q] = std::get<4>(wc[q]);
  }
  for (std::size_t k = 1; k <= n; ++k) wall_start_[k] += wall_start_[k - 1];
  ++profile_.resorts;
}

Expected<void> World::rebuild_pairs() {
  const std::size_t n = p_.size();
  if (periodic_ && n > 0) {
    const double r_max = *std::max_element(p_.r.begin(), p_.r.end());
    if (!periodic_widths_suffice(cell_, r_max, skin_))
      return make_error("step {}: the periodic cell's smallest width {} m fell below 2·(2·r_max + skin) = {} m "
                        "(deformed too far for its size); use more spheres",
                        steps_, cell_.min_width(), 2.0 * (2.0 * r_max + skin_));
    wrap_into_cell();
  }
  if (pair_start_.size() != n + 1) pair_start_.assign(n + 1, 0);
  if (wall_start_.size() != n + 1) wall_start_.assign(n + 1, 0);
  if (rebuilds_ % static_cast<std::uint64_t>(def_.resort_every) == 0) resort_particles();
  ++rebuilds_;
  ++profile_.pair_rebuilds;

  if (periodic_) find_pairs_periodic(p_.x, p_.r, skin_, cell_.h, def_.threads, scratch_keys_, scratch_images_);
  else find_pairs_multilevel(p_.x, p_.r, skin_, def_.threads, scratch_keys_);

  // Carry the history of pairs that persist: both lists are sorted by (i, j), so one merge.
  std::vector<std::uint32_t> new_start(n + 1, 0), new_j(scratch_keys_.size());
  std::vector<Vec3> new_shear(scratch_keys_.size());
  std::vector<double> new_fn(scratch_keys_.size(), 0.0);
  const bool rolling = rolling_resistance(def_.particle_law).on();
  std::vector<Vec3> new_roll(rolling ? scratch_keys_.size() : 0);
  const bool carry_roll = rolling && roll_.size() == pair_j_.size();
  std::uint32_t old_i = 0;
  std::size_t q_old = 0;
  const std::size_t n_old = pair_j_.size();
  auto old_key = [&](std::size_t q) {
    while (old_i + 1 < pair_start_.size() && pair_start_[old_i + 1] <= q) ++old_i;
    return make_pair_key(old_i, pair_j_[q]);
  };
  for (std::size_t q = 0; q < scratch_keys_.size(); ++q) {
    const PairKey k = scratch_keys_[q];
    ++new_start[key_i(k) + 1];
    new_j[q] = key_j(k);
    while (q_old < n_old && old_key(q_old) < k) ++q_old;
    if (q_old < n_old && old_key(q_old) == k) {
      new_shear[q] = shear_[q_old];
      new_fn[q] = fn_[q_old];
      if (carry_roll) new_roll[q] = roll_[q_old];
    }
  }
  for (std::size_t k = 1; k <= n; ++k) new_start[k] += new_start[k - 1];
  pair_start_.swap(new_start);
  pair_j_.swap(new_j);
  shear_.swap(new_shear);
  fn_.swap(new_fn);
  roll_.swap(new_roll);
  // "Touching" = history or force may be non-zero; pf/pt start at zero (partition_blocks, at the
  // end of the rebuild), so a touching pair
  // rewrites them on its next evaluation and an open pair clears its history once.
  touching_.assign(pair_j_.size(), 0);
  for (std::size_t q = 0; q < pair_j_.size(); ++q)
    touching_[q] = (fn_[q] != 0.0 || norm2(shear_[q]) != 0.0 || (rolling && norm2(roll_[q]) != 0.0)) ? 1 : 0;

  if (periodic_) {
    image_ = scratch_images_;
    h_ref_ = cell_.h;
    sphere_stress_.resize(n);
    sphere_stiffness_.resize(n);
    sphere_contacts_.resize(n);
  }
  x_ref_ = p_.x;
  max_disp_ = 0;
  growth_ = 0;
  force_rebuild_ = false;
  partition_blocks();
  return {};
}

void World::partition_blocks() {
  const std::size_t n = p_.size();
  const int nt = def_.threads;
  block_start_.assign(nt + 1, 0);
  block_start_[nt] = static_cast<std::uint32_t>(n);
  if (pair_start_.size() == n + 1 && n > 0) {
    // Balance the work (pairs + a constant per sphere for the integration) between blocks.
    const double total = static_cast<double>(pair_start_[n]) + 2.0 * static_cast<double>(n);
    std::size_t k = 0;
    for (int b = 1; b < nt; ++b) {
      const double target = total * b / nt;
      while (k < n && static_cast<double>(pair_start_[k]) + 2.0 * static_cast<double>(k) < target) ++k;
      block_start_[b] = static_cast<std::uint32_t>(k);
    }
  } else {
    for (int b = 1; b < nt; ++b) block_start_[b] = static_cast<std::uint32_t>(n * b / nt);
  }
  // The gather lists: which pairs each sphere j collects, in ascending pair order (= ascending i).
  // A pair whose j lies in a later block is always gathered (another thread owns j). In
  // deterministic mode a sphere that gathers any pair gathers all its incoming pairs
  // (gathers_[j] = 1), so that its force is summed ((b1 + b2 ...) in i order) + A_j exactly as a
  // one-thread direct scatter sums it; every other sphere is scattered into directly, which is
  // that same sum. Only spheres next to a block boundary pay for the gather.
  rev_start_.assign(n + 1, 0);
  gather_slot_.assign(pair_j_.size(), no_gather_slot);
  pf_.clear();
  pt_.clear();
  gathers_.assign(n, 0);
  if (pair_start_.size() != n + 1) return;
  if (def_.deterministic)
    for (int b = 0; b < nt; ++b)
      for (std::uint32_t i = block_start_[b]; i < block_start_[b + 1]; ++i)
        for (std::uint32_t q = pair_start_[i]; q < pair_start_[i + 1]; ++q)
          if (pair_j_[q] >= block_start_[b + 1]) gathers_[pair_j_[q]] = 1;
  std::vector<std::uint32_t> count(n + 1, 0);
  for (int b = 0; b < nt; ++b)
    for (std::uint32_t i = block_start_[b]; i < block_start_[b + 1]; ++i)
      for (std::uint32_t q = pair_start_[i]; q < pair_start_[i + 1]; ++q)
        if (gathers_[pair_j_[q]] || pair_j_[q] >= block_start_[b + 1]) ++count[pair_j_[q] + 1];
  for (std::size_t k = 1; k <= n; ++k) count[k] += count[k - 1];
  rev_start_ = count;
  for (int b = 0; b < nt; ++b)
    for (std::uint32_t i = block_start_[b]; i < block_start_[b + 1]; ++i)
      for (std::uint32_t q = pair_start_[i]; q < pair_start_[i + 1]; ++q)
        if (gathers_[pair_j_[q]] || pair_j_[q] >= block_start_[b + 1]) gather_slot_[q] = count[pair_j_[q]]++;
  // The reactions start at zero: a touching pair writes its own before the gather, an open one
  // must read zero.
  pf_.assign(rev_start_[n], Vec3{});
  pt_.assign(rev_start_[n], Vec3{});
}

void World::rebuild_walls() {
  const std::size_t n = p_.size();
  ++profile_.wall_rebuilds;
  std::vector<std::uint32_t> start(n + 1, 0);
  std::vector<std::uint8_t> face;
  std::vector<Vec3> shear, force;
  std::vector<double> fn;
  for (std::uint32_t i = 0; i < n; ++i) {
    for (int fc = 0; fc < face_count; ++fc) {
      const Face f = static_cast<Face>(fc);
      const int a = axis_of(f);
      const double dist = is_plus(f) ? walls_.hi[a] - p_.x[i][a] : p_.x[i][a] - walls_.lo[a];
      if (dist - p_.r[i] >= skin_) continue;
      face.push_back(static_cast<std::uint8_t>(fc));
      Vec3 s{}, fo{};
      double fnv = 0;
      if (wall_start_.size() == n + 1)
        for (std::uint32_t q = wall_start_[i]; q < wall_start_[i + 1]; ++q)
          if (wc_face_[q] == fc) {
            s = wc_shear_[q];
            fo = wc_force_[q];
            fnv = wc_fn_[q];
          }
      shear.push_back(s);
      force.push_back(fo);
      fn.push_back(fnv);
    }
    start[i + 1] = static_cast<std::uint32_t>(face.size());
  }
  wall_start_.swap(start);
  wc_face_.swap(face);
  wc_shear_.swap(shear);
  wc_force_.swap(force);
  wc_fn_.swap(fn);
  wc_torque_.assign(wc_face_.size(), Vec3{});
  wc_active_.assign(wc_face_.size(), 0);
  wall_lo_ref_ = walls_.lo;
  wall_hi_ref_ = walls_.hi;
}

// ---------------------------------------------------------------------------------------------
// Stage 2: forces and motion, in one parallel region over thread blocks of spheres:
//   (a) the pair forces of the block's spheres (pairs are stored at their lower index i),
//   (b) the block's sphere–wall contacts (each contact belongs to one sphere: no sharing),
//   barrier: every reaction of every block is now written,
//   (c) the block's motion: gather, damping, leapfrog.
// One region instead of three passes with a serial wall pass in between; the arithmetic and
// its order are those of a serial pass, so results are bit-identical across thread counts in
// deterministic mode. (Moving a sphere right after its own pairs, while its data is in cache,
// was tried: it made one thread 7–14 % slower and two threads no faster; docs/performance.md.)

namespace {

// What the pair loop of a periodic world needs besides the wall box's: the images, the cell and
// its velocity gradient, and the per-sphere shares of the cell stress it writes.
struct CellPass {
  const PairImage* __restrict image = nullptr;
  Mat3 h, L;
  double inv_dt = 0;
  Mat3* __restrict stress = nullptr;      // per sphere i: Σ over its pairs (i, j) of f_j ⊗ d
  Mat3* __restrict stiffness = nullptr;   // per sphere i: Σ |d|²·n_a²·n_b²
  std::uint32_t* __restrict contacts = nullptr;
};

// 1/(I + m·r²) of a sphere about a point on its surface (0 for a kinematic sphere): its share of
// the pair's rolling inertia I_r (dem/laws/rolling_resistance.hpp).
inline double inv_rolling_inertia(double inv_m, double inv_I, double r) {
  if (inv_m == 0.0 || inv_I == 0.0) return 0.0;
  return 1.0 / (1.0 / inv_I + r * r / inv_m);
}

template <bool Periodic, bool Rolling, class Law>
void block_pair_forces(const Law& law, const CellPass& cp, std::uint32_t i0, std::uint32_t i1, double dt, const Vec3* __restrict x,
                       const Vec3* __restrict v, const Vec3* __restrict w, const double* __restrict r,
                       const double* __restrict inv_m, const double* __restrict inv_I, Vec3* __restrict roll,
                       Vec3* __restrict f, Vec3* __restrict t,
                       const std::uint32_t* __restrict start, const std::uint32_t* __restrict pj,
                       Vec3* __restrict shear, double* __restrict fn_out, Vec3* __restrict pf, Vec3* __restrict pt,
                       std::uint8_t* __restrict touching, const std::uint32_t* __restrict gather_slot) {
  for (std::uint32_t i = i0; i < i1; ++i) {
    f[i] = Vec3{};
    t[i] = Vec3{};
  }
  const bool mass_needed = law.uses_effective_mass();
  for (std::uint32_t i = i0; i < i1; ++i) {
    const Vec3 xi = x[i], vi = v[i], wi = w[i];
    const double ri = r[i], inv_mi = inv_m[i];
    Vec3 fi{}, ti{};
    [[maybe_unused]] Mat3 si;
    [[maybe_unused]] double ki[6] = {0, 0, 0, 0, 0, 0};
    [[maybe_unused]] std::uint32_t ci = 0;
    for (std::uint32_t q = start[i]; q < start[i + 1]; ++q) {
      const std::uint32_t j = pj[q];
      Vec3 d = x[j] - xi;
      if constexpr (Periodic) {
        const PairImage im = cp.image[q];
        if (!im.is_zero()) d += cp.h * Vec3{double(im.n[0]), double(im.n[1]), double(im.n[2])};
      }
      const double rsum = ri + r[j];
      const double dist2 = norm2(d);
      Vec3 fj, tj;
      if (dist2 < rsum * rsum) {
        const double dist = std::sqrt(dist2);
        const Vec3 n = d * (1.0 / dist);
        const double delta = rsum - dist;
        const double arm_i = ri - 0.5 * delta, arm_j = r[j] - 0.5 * delta;
        // Velocity of j relative to i at the contact point (periodic: plus the affine velocity
        // difference L·d of the two centres, the stored velocities being the fluctuations).
        Vec3 vrel = (v[j] - vi) - cross(arm_i * wi + arm_j * w[j], n);
        if constexpr (Periodic) vrel += cp.L * d;
        const double vn = dot(vrel, n);
        // m* = 1/(1/m_i + 1/m_j) (a kinematic sphere, 1/m = 0, pairs with the other's mass), made
        // only for a law with dashpots: a division per contact.
        const double inv_sum = inv_mi + inv_m[j];
        const double m_eff = (mass_needed && inv_sum > 0) ? 1.0 / inv_sum : 0.0;
        ContactGeom g{delta, n, vn, vrel - vn * n, m_eff, dt,
                      (Law::uses_contact_radius || Rolling) ? ri * r[j] / rsum : 0.0};
        const double spin_n_dt = 0.5 * dot(wi + w[j], n) * dt;
        Vec3 fs = shear[q];
        rotate_spring(fs, n, spin_n_dt);
        const ContactForce cf = law.force(g, fs);
        shear[q] = fs;
        fn_out[q] = cf.fn;
        fj = cf.fn * n + cf.fs;
        const Vec3 nxf = cross(n, cf.fs);
        fi -= fj;
        ti -= arm_i * nxf;
        tj = -arm_j * nxf;
        if constexpr (Rolling) {
          // The rolling spring, rotated into the current tangent plane like the shear spring,
          // advanced by the relative bending angular velocity; its moment acts on j, −it on i.
          const RollingResistance& rr = law.rolling;
          Vec3 mr = roll[q];
          rotate_spring(mr, n, spin_n_dt);
          const Vec3 wrel = w[j] - wi;
          const Vec3 wb = wrel - dot(wrel, n) * n;
          double inertia_r = 0.0;
          if (rr.damping > 0.0) {
            const double s = inv_rolling_inertia(inv_mi, inv_I[i], ri) + inv_rolling_inertia(inv_m[j], inv_I[j], r[j]);
            inertia_r = s > 0.0 ? 1.0 / s : 0.0;
          }
          bool at_limit = false;
          const Vec3 m = rr.moment(mr, wb, law.tangential_stiffness(delta, g.r_eff), g.r_eff, cf.fn, inertia_r, dt, at_limit);
          roll[q] = mr;
          ti -= m;
          tj += m;
        }
        touching[q] = cf.sliding ? 2 : 1;  // 2: at the Coulomb limit (Measures::sliding_fraction)
        if constexpr (Periodic) {
          si += outer(fj, d);
          // The contact's one-step stiffness: its tangent stiffness (constant for the linear law)
          // plus its normal dashpot over Δt, which answers a change of L within the step.
          const double kc = (law.normal_stiffness(delta, g.r_eff) + law.normal_viscosity(delta, g.r_eff, g.m_eff) * cp.inv_dt) * dist2;
          // K is symmetric: its six distinct entries (xx, yy, zz, xy, xz, yz), mirrored in sum_cell_stress.
          const double nx2 = n.x * n.x, ny2 = n.y * n.y, nz2 = n.z * n.z;
          ki[0] += kc * nx2 * nx2;
          ki[1] += kc * ny2 * ny2;
          ki[2] += kc * nz2 * nz2;
          ki[3] += kc * nx2 * ny2;
          ki[4] += kc * nx2 * nz2;
          ki[5] += kc * ny2 * nz2;
          ++ci;
        }
      } else if (touching[q]) {
        // The contact has just opened: clear its history and reaction once; a pair that
        // stays apart then costs no writes at all.
        touching[q] = 0;
        shear[q] = Vec3{};
        fn_out[q] = 0.0;
        if constexpr (Rolling) roll[q] = Vec3{};
        if (const std::uint32_t gs = gather_slot[q]; gs != no_gather_slot) {
          pf[gs] = Vec3{};
          pt[gs] = Vec3{};
        }
        continue;
      } else {
        continue;
      }
      if (const std::uint32_t gs = gather_slot[q]; gs != no_gather_slot) {
        pf[gs] = fj;
        pt[gs] = tj;
      } else {
        f[j] += fj;
        t[j] += tj;
      }
    }
    f[i] += fi;
    t[i] += ti;
    if constexpr (Periodic) {
      cp.stress[i] = si;
      Mat3 k;
      k(0, 0) = ki[0];
      k(1, 1) = ki[1];
      k(2, 2) = ki[2];
      k(0, 1) = k(1, 0) = ki[3];
      k(0, 2) = k(2, 0) = ki[4];
      k(1, 2) = k(2, 1) = ki[5];
      cp.stiffness[i] = k;
      cp.contacts[i] = ci;
    }
  }
}

template <class WallLaw>
void block_wall_contacts(const WallLaw& law, std::uint32_t i0, std::uint32_t i1, double dt, const WallBox& box,
                         const Vec3* __restrict x, const Vec3* __restrict v, const Vec3* __restrict w,
                         const double* __restrict r, const double* __restrict inv_m,
                         const std::uint32_t* __restrict wall_start, const std::uint8_t* __restrict wc_face,
                         Vec3* __restrict wc_shear, Vec3* __restrict wc_force, Vec3* __restrict wc_torque,
                         double* __restrict wc_fn, std::uint8_t* __restrict wc_active) {
  const bool mass_needed = law.uses_effective_mass();
  for (std::uint32_t i = i0; i < i1; ++i) {
    for (std::uint32_t q = wall_start[i]; q < wall_start[i + 1]; ++q) {
      const Face fc = static_cast<Face>(wc_face[q]);
      const int a = axis_of(fc);
      const double dist = is_plus(fc) ? box.hi[a] - x[i][a] : x[i][a] - box.lo[a];
      const double delta = r[i] - dist;
      if (delta <= 0) {
        wc_shear[q] = Vec3{};
        wc_force[q] = Vec3{};
        wc_torque[q] = Vec3{};
        wc_fn[q] = 0;
        wc_active[q] = 0;
        continue;
      }
      Vec3 n{};
      n[a] = is_plus(fc) ? 1.0 : -1.0;  // from the sphere to the wall
      Vec3 v_wall{};
      v_wall[a] = box.velocity[static_cast<int>(fc)];
      const double arm = r[i] - 0.5 * delta;
      const Vec3 vrel = v_wall - (v[i] + cross(w[i], arm * n));
      const double vn = dot(vrel, n);
      ContactGeom g{delta, n, vn, vrel - vn * n, (mass_needed && inv_m[i] > 0) ? 1.0 / inv_m[i] : 0.0, dt,
                    WallLaw::uses_contact_radius ? r[i] : 0.0};
      Vec3 fs = wc_shear[q];
      rotate_spring(fs, n, 0.5 * dot(w[i], n) * dt);
      const ContactForce cf = law.force(g, fs);
      wc_shear[q] = fs;
      wc_fn[q] = cf.fn;
      wc_force[q] = cf.fn * n + cf.fs;        // on the wall
      wc_torque[q] = -arm * cross(n, cf.fs);  // on the sphere: (arm·n) × (−F)
      wc_active[q] = 1;
    }
  }
}

// Returns the largest |x − x_ref|² of the block (periodic: |x − A·x_ref|², A = h(t+Δt)·h_ref⁻¹ the
// affine map since the rebuild, so that only the fluctuation counts).
template <bool Periodic>
double block_motion(const Mat3& L, const Mat3& affine_since_ref, std::uint32_t i0, std::uint32_t i1, double dt, double alpha, Vec3* __restrict x,
                    Vec3* __restrict v, Vec3* __restrict w, Vec3* __restrict f, Vec3* __restrict t,
                    const double* __restrict inv_m, const double* __restrict inv_I, const Vec3* __restrict xr,
                    const std::uint32_t* __restrict rev_start, const Vec3* __restrict pf, const Vec3* __restrict pt, const std::uint32_t* __restrict wall_start,
                    const Vec3* __restrict wc_force, const Vec3* __restrict wc_torque) {
  double max_d2 = 0;
  for (std::uint32_t k = i0; k < i1; ++k) {
    // Reactions of pairs (i, k) in ascending i, then k's own pairs: in deterministic mode this is
    // exactly the association of the one-thread direct scatter, ((0 + b1) + b2 ...) + A_k.
    Vec3 fb{}, tb{};
    for (std::uint32_t q = rev_start[k]; q < rev_start[k + 1]; ++q) {
      fb += pf[q];
      tb += pt[q];
    }
    Vec3 fk = fb + f[k], tk = tb + t[k];
    for (std::uint32_t q = wall_start[k]; q < wall_start[k + 1]; ++q) {
      fk -= wc_force[q];
      tk += wc_torque[q];
    }
    f[k] = fk;
    t[k] = tk;
    Vec3 vk = v[k], wk = w[k];
    for (int c = 0; c < 3; ++c) {
      // Local non-viscous damping per degree of freedom (SPEC §4), using v(t − Δt/2).
      const double fd = fk[c] - alpha * std::abs(fk[c]) * ((vk[c] > 0) - (vk[c] < 0));
      const double td = tk[c] - alpha * std::abs(tk[c]) * ((wk[c] > 0) - (wk[c] < 0));
      vk[c] += dt * fd * inv_m[k];
      wk[c] += dt * td * inv_I[k];
    }
    v[k] = vk;
    w[k] = wk;
    if constexpr (Periodic) {
      const Vec3 xk = x[k];
      const Vec3 xn = xk + dt * (vk + L * xk);
      x[k] = xn;
      max_d2 = std::max(max_d2, norm2(xn - affine_since_ref * xr[k]));
    } else {
      const Vec3 xn = x[k] + dt * vk;
      x[k] = xn;
      max_d2 = std::max(max_d2, norm2(xn - xr[k]));
    }
  }
  return max_d2;
}

}  // namespace

template <bool Periodic, bool Rolling, class Law, class WallLaw>
void World::forces_and_motion(const Law& law, const WallLaw& wall_law) {
  const int nt = def_.threads;
  double max_d2 = 0;
  CellPass cp;
  Mat3 affine_since_ref = Mat3::identity();
  if constexpr (Periodic) {
    cp = CellPass{image_.data(), cell_.h, cell_.velocity_gradient, 1.0 / dt_, sphere_stress_.data(),
                  sphere_stiffness_.data(), sphere_contacts_.data()};
    Mat3 step_map = Mat3::identity();
    Mat3 ldt = cell_.velocity_gradient;
    ldt *= dt_;
    step_map += ldt;
    affine_since_ref = step_map * cell_.h * inverse(h_ref_);
  }
#pragma omp parallel num_threads(nt) reduction(max : max_d2)
  {
    const int b = omp_get_thread_num();
    const std::uint32_t i0 = block_start_[b], i1 = block_start_[b + 1];
    block_pair_forces<Periodic, Rolling>(law, cp, i0, i1, dt_, p_.x.data(), p_.v.data(), p_.w.data(), p_.r.data(),
                                      p_.inv_m.data(), p_.inv_I.data(), roll_.data(), p_.f.data(), p_.t.data(), pair_start_.data(), pair_j_.data(),
                                      shear_.data(), fn_.data(), pf_.data(), pt_.data(), touching_.data(), gather_slot_.data());
    block_wall_contacts(wall_law, i0, i1, dt_, walls_, p_.x.data(), p_.v.data(), p_.w.data(), p_.r.data(),
                        p_.inv_m.data(), wall_start_.data(), wc_face_.data(), wc_shear_.data(), wc_force_.data(),
                        wc_torque_.data(), wc_fn_.data(), wc_active_.data());
#pragma omp barrier
    max_d2 = block_motion<Periodic>(cp.L, affine_since_ref, i0, i1, dt_, def_.local_damping, p_.x.data(), p_.v.data(), p_.w.data(), p_.f.data(),
                          p_.t.data(), p_.inv_m.data(), p_.inv_I.data(), x_ref_.data(), rev_start_.data(),
                          pf_.data(), pt_.data(), wall_start_.data(), wc_force_.data(),
                          wc_torque_.data());
  }
  max_disp_ = std::max(max_disp_, std::sqrt(max_d2));
}

void World::sum_cell_stress() {
  // Serial, in slot order: the same sums at any thread count (the pair loop left each sphere's
  // own share, summed in j order by one thread).
  Mat3 s, k;
  std::uint64_t c = 0;
  for (std::size_t i = 0; i < sphere_stress_.size(); ++i) {
    if (sphere_contacts_[i] == 0) continue;
    s += sphere_stress_[i];
    k += sphere_stiffness_[i];
    c += sphere_contacts_[i];
  }
  const double inv_v = 1.0 / cell_.volume();
  s *= inv_v;
  cell_.contact_stress = s;
  k *= inv_v;
  cell_.stiffness = k;
  cell_.contacts = static_cast<int>(c);
}

void World::sum_wall_forces() {
  // Serial, in sphere then face order: the same sums at any thread count.
  walls_.force = {};
  walls_.contacts = {};
  for (std::size_t q = 0; q < wc_face_.size(); ++q) {
    if (!wc_active_[q]) continue;
    walls_.force[wc_face_[q]] += wc_force_[q];
    ++walls_.contacts[wc_face_[q]];
  }
}

// ---------------------------------------------------------------------------------------------

Expected<void> World::check_finite() const {
  for (std::size_t k = 0; k < p_.size(); ++k)
    if (!is_finite(p_.x[k]) || !is_finite(p_.v[k]) || !is_finite(p_.w[k]))
      return make_error("non-finite state at step {} (t = {} s): sphere {} (radius {} m); the time "
                        "step may be too large for the stiffness, or an input was invalid",
                        steps_, time_, p_.id[k], p_.r[k]);
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(walls_.lo[a]) || !std::isfinite(walls_.hi[a]))
      return make_error("non-finite wall position at step {}", steps_);
  if (periodic_ && !(std::isfinite(cell_.volume()) && cell_.volume() > 0))
    return make_error("periodic cell degenerate or non-finite at step {} (volume {} m^3)", steps_, cell_.volume());
  return {};
}

Expected<void> World::step(std::uint64_t nsteps) {
  for (std::uint64_t s = 0; s < nsteps; ++s) {
    auto t0 = Clock::now();
    if (auto r = update_neighbours_if_needed(); !r) return r;
    auto t1 = Clock::now();
    profile_.seconds[static_cast<int>(Stage::Neighbours)] += std::chrono::duration<double>(t1 - t0).count();
    std::visit(
        [&](const auto& law, const auto& wall_law) {
          using L = std::decay_t<decltype(law)>;
          using WL = std::decay_t<decltype(wall_law)>;
          // The rolling springs are sized with the pair list whenever the law has rolling
          // resistance (set_particle_law, rebuild_pairs, load_checkpoint).
          const bool rolling = law.rolling.on();
          if (periodic_) {
            if (rolling) forces_and_motion<true, true, L, WL>(law, wall_law);
            else forces_and_motion<true, false, L, WL>(law, wall_law);
          } else {
            if (rolling) forces_and_motion<false, true, L, WL>(law, wall_law);
            else forces_and_motion<false, false, L, WL>(law, wall_law);
          }
        },
        def_.particle_law, def_.wall_law);
    auto t2 = Clock::now();
    profile_.seconds[static_cast<int>(Stage::ForcesAndMotion)] += std::chrono::duration<double>(t2 - t1).count();
    if (periodic_) {
      sum_cell_stress();
      Mat3 step_map = Mat3::identity(), ldt = cell_.velocity_gradient;
      ldt *= dt_;
      step_map += ldt;
      cell_.h = step_map * cell_.h;
    } else {
      sum_wall_forces();
      for (int fc = 0; fc < face_count; ++fc) {
        const Face f = static_cast<Face>(fc);
        walls_.set_position(f, walls_.position(f) + walls_.velocity[fc] * dt_);
      }
    }
    time_ += dt_;
    ++steps_;
    ++profile_.steps;
    auto t4 = Clock::now();
    profile_.seconds[static_cast<int>(Stage::WallTotals)] += std::chrono::duration<double>(t4 - t2).count();
    for (auto& hook : hooks_) hook(*this);
    profile_.seconds[static_cast<int>(Stage::Hooks)] += seconds_since(t4);
    if (steps_ % static_cast<std::uint64_t>(def_.finite_check_every) == 0 || s + 1 == nsteps)
      if (auto r = check_finite(); !r) return r;
  }
  return {};
}

}  // namespace grainlab::dem
