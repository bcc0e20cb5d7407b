// Checkpoint: the complete World in one versioned binary file (native endianness, doubles as
// raw bits), so that continuing a restored world is bit-identical to never having stopped.
// Written to a temporary file and renamed, so an interrupted save never truncates a checkpoint.
#include <cstring>
#include <fstream>
#include <type_traits>

#include "dem/world.hpp"

namespace grainlab::dem {
namespace {

constexpr char magic[16] = "GRAINLAB-CKPT";
// 3: a periodic block appended (flag, cell, reference cell, pair images).
// 4: the laws carry their rolling resistance, and the rolling springs are appended.
// Versions 2 (walls only) and 3 still read (their laws without rolling resistance).
constexpr std::uint32_t format_version = 4;
constexpr std::uint32_t format_version_oldest = 2;

// The laws as versions 2 and 3 wrote them (before RollingResistance was a member).
struct LinearSpringCoulombV3 {
  double k_n, k_s, mu, damping_normal, damping_shear;
  DashpotMode dashpot_mode;
};
struct HertzMindlinV3 {
  double youngs_modulus, poisson_ratio, mu, restitution;
};

class Writer {
 public:
  explicit Writer(std::ofstream& o) : o_(o) {}
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    o_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    pod(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) o_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  }

 private:
  std::ofstream& o_;
};

class Reader {
 public:
  explicit Reader(std::ifstream& i) : i_(i) {}
  template <class T>
  bool pod(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    return static_cast<bool>(i_.read(reinterpret_cast<char*>(&v), sizeof(T)));
  }
  template <class T>
  bool vec(std::vector<T>& v) {
    std::uint64_t n = 0;
    if (!pod(n) || n > (1ull << 34) / sizeof(T)) return false;
    v.resize(n);
    return n == 0 || static_cast<bool>(i_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T))));
  }

 private:
  std::ifstream& i_;
};

void write_law(Writer& w, const ContactLaw& law) {
  w.pod(static_cast<std::uint32_t>(law.index()));
  std::visit([&](const auto& l) { w.pod(l); }, law);
}
bool read_law(Reader& r, ContactLaw& law, std::uint32_t version) {
  std::uint32_t index = 0;
  if (!r.pod(index)) return false;
  if (index == 0) {
    LinearSpringCoulomb l;
    if (version >= 4) {
      if (!r.pod(l)) return false;
    } else {
      LinearSpringCoulombV3 o;
      if (!r.pod(o)) return false;
      l = {.k_n = o.k_n, .k_s = o.k_s, .mu = o.mu, .damping_normal = o.damping_normal,
           .damping_shear = o.damping_shear, .dashpot_mode = o.dashpot_mode};
    }
    law = l;
    return true;
  }
  if (index == 1) {
    HertzMindlin l;
    if (version >= 4) {
      if (!r.pod(l)) return false;
    } else {
      HertzMindlinV3 o;
      if (!r.pod(o)) return false;
      l = {.youngs_modulus = o.youngs_modulus, .poisson_ratio = o.poisson_ratio, .mu = o.mu,
           .restitution = o.restitution};
    }
    law = l;
    return true;
  }
  return false;
}

}  // namespace

std::uint32_t checkpoint_format_version() { return format_version; }

Expected<void> World::save_checkpoint(const std::filesystem::path& path) const {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
    if (!o) return make_error("cannot write checkpoint '{}'", tmp.string());
    Writer w(o);
    o.write(magic, sizeof(magic));
    w.pod(format_version);
    write_law(w, def_.particle_law);
    write_law(w, def_.wall_law);
    w.pod(def_.time_step);
    w.pod(def_.time_step_safety);
    w.pod(def_.local_damping);
    w.pod(def_.density_scale);
    w.pod(def_.skin);
    w.pod(def_.threads);
    w.pod(def_.deterministic);
    w.pod(def_.resort_every);
    w.pod(def_.finite_check_every);
    w.vec(p_.x); w.vec(p_.v); w.vec(p_.w); w.vec(p_.f); w.vec(p_.t);
    w.vec(p_.r); w.vec(p_.inv_m); w.vec(p_.inv_I); w.vec(p_.id);
    w.vec(density_);
    w.pod(walls_);
    w.pod(dt_); w.pod(time_); w.pod(skin_); w.pod(steps_);
    w.vec(pair_start_); w.vec(pair_j_); w.vec(shear_); w.vec(fn_); w.vec(touching_);
    w.vec(wall_start_); w.vec(wc_face_); w.vec(wc_shear_); w.vec(wc_force_); w.vec(wc_torque_); w.vec(wc_fn_);
    w.vec(x_ref_);
    w.pod(wall_lo_ref_); w.pod(wall_hi_ref_);
    w.pod(max_disp_); w.pod(growth_); w.pod(rebuilds_); w.pod(force_rebuild_);
    w.pod(periodic_); w.pod(cell_); w.pod(h_ref_); w.vec(image_);
    w.vec(roll_);
    o.flush();
    if (!o) return make_error("write failed for checkpoint '{}'", tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return make_error("cannot rename '{}' to '{}': {}", tmp.string(), path.string(), ec.message());
  return {};
}

Expected<World> World::load_checkpoint(const std::filesystem::path& path) {
  std::ifstream i(path, std::ios::binary);
  if (!i) return make_error("cannot open checkpoint '{}'", path.string());
  char m[sizeof(magic)] = {};
  i.read(m, sizeof(m));
  if (!i || std::memcmp(m, magic, sizeof(magic)) != 0)
    return make_error("'{}' is not a grainlab checkpoint", path.string());
  Reader r(i);
  std::uint32_t version = 0;
  if (!r.pod(version) || version < format_version_oldest || version > format_version)
    return make_error("checkpoint '{}' has format version {}, this grainlab reads {} to {}", path.string(),
                      version, format_version_oldest, format_version);
  World w;
  bool ok = read_law(r, w.def_.particle_law, version) && read_law(r, w.def_.wall_law, version);
  ok = ok && r.pod(w.def_.time_step) && r.pod(w.def_.time_step_safety) && r.pod(w.def_.local_damping) &&
       r.pod(w.def_.density_scale) && r.pod(w.def_.skin) && r.pod(w.def_.threads) &&
       r.pod(w.def_.deterministic) && r.pod(w.def_.resort_every) && r.pod(w.def_.finite_check_every);
  ok = ok && r.vec(w.p_.x) && r.vec(w.p_.v) && r.vec(w.p_.w) && r.vec(w.p_.f) && r.vec(w.p_.t) &&
       r.vec(w.p_.r) && r.vec(w.p_.inv_m) && r.vec(w.p_.inv_I) && r.vec(w.p_.id) && r.vec(w.density_);
  ok = ok && r.pod(w.walls_) && r.pod(w.dt_) && r.pod(w.time_) && r.pod(w.skin_) && r.pod(w.steps_);
  ok = ok && r.vec(w.pair_start_) && r.vec(w.pair_j_) && r.vec(w.shear_) && r.vec(w.fn_) && r.vec(w.touching_);
  ok = ok && r.vec(w.wall_start_) && r.vec(w.wc_face_) && r.vec(w.wc_shear_) && r.vec(w.wc_force_) &&
       r.vec(w.wc_torque_) && r.vec(w.wc_fn_) && r.vec(w.x_ref_);
  ok = ok && r.pod(w.wall_lo_ref_) && r.pod(w.wall_hi_ref_) && r.pod(w.max_disp_) && r.pod(w.growth_) &&
       r.pod(w.rebuilds_) && r.pod(w.force_rebuild_);
  if (ok && version >= 3) ok = r.pod(w.periodic_) && r.pod(w.cell_) && r.pod(w.h_ref_) && r.vec(w.image_);
  if (ok && version >= 4) ok = r.vec(w.roll_);
  if (!ok) return make_error("checkpoint '{}' is truncated or corrupt", path.string());
  const std::size_t n = w.p_.x.size();
  if (w.p_.v.size() != n || w.p_.r.size() != n || w.p_.id.size() != n || w.density_.size() != n ||
      (!w.pair_start_.empty() && w.pair_start_.size() != n + 1))
    return make_error("checkpoint '{}' is inconsistent (array sizes differ)", path.string());
  if (auto v = w.def_.validate(); !v) return make_error("checkpoint '{}': {}", path.string(), v.error().message);
  if (w.touching_.size() != w.pair_j_.size() || (w.periodic_ && w.image_.size() != w.pair_j_.size()))
    return make_error("checkpoint '{}' is inconsistent (contact flags)", path.string());
  if (rolling_resistance(w.def_.particle_law).on() ? w.roll_.size() != w.pair_j_.size() : !w.roll_.empty())
    return make_error("checkpoint '{}' is inconsistent (rolling springs)", path.string());
  w.def_.boundary = w.periodic_ ? Boundary::Periodic : Boundary::Walls;
  {
    double r_sum = 0, m_sum = 0;
    for (std::size_t k = 0; k < n; ++k) {
      r_sum += w.p_.r[k];
      m_sum += w.density_[k] * 4.0 / 3.0 * 3.14159265358979323846 * w.p_.r[k] * w.p_.r[k] * w.p_.r[k];
    }
    w.r_mean_ = n ? r_sum / static_cast<double>(n) : 0.0;
    w.m_mean_ = n ? m_sum / static_cast<double>(n) : 0.0;
  }
  if (w.periodic_) {
    w.sphere_stress_.resize(n);
    w.sphere_stiffness_.resize(n);
    w.sphere_contacts_.resize(n);
  }
  // The per-pair reactions are recomputed for touching pairs at the next step; for the others
  // they must be zero, as after a rebuild (partition_blocks).
  w.wc_active_.assign(w.wc_face_.size(), 0);
  w.partition_blocks();
  return w;
}

}  // namespace grainlab::dem
