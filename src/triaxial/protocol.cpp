#include "triaxial/protocol.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <numbers>

#include <fmt/core.h>

#include "dem/region_measures.hpp"
#include "control/stress_servo.hpp"
#include "control/stop_rules.hpp"
#include "grading/grading.hpp"
#include "labdata/history.hpp"

namespace grainlab::triaxial {

std::string_view to_string(Drainage d) { return d == Drainage::Drained ? "CIDC" : "CIUC"; }

Expected<Drainage> parse_drainage(std::string_view s) {
  if (s == "CIDC" || s == "cidc" || s == "drained") return Drainage::Drained;
  if (s == "CIUC" || s == "ciuc" || s == "undrained") return Drainage::Undrained;
  return make_error("unknown loading '{}' (expected CIDC or CIUC)", s);
}

Expected<void> ServoSettings::validate() const {
  if (!(relaxation > 0 && relaxation <= 1)) return make_error("servo relaxation must be in (0, 1], got {}", relaxation);
  if (!(max_wall_speed > 0) || !std::isfinite(max_wall_speed))
    return make_error("servo max_wall_speed must be > 0 m/s, got {}", max_wall_speed);
  if (!(integral_steps == 0 || integral_steps >= 1))
    return make_error("servo integral_steps must be 0 (off) or >= 1, got {}", integral_steps);
  return {};
}

Expected<void> ConsolidationDef::validate() const {
  if (!(p0 > 0) || !std::isfinite(p0)) return make_error("p0 must be > 0 Pa, got {}", p0);
  if (!(stress_tolerance > 0 && stress_tolerance < 1))
    return make_error("stress_tolerance must be in (0, 1), got {}", stress_tolerance);
  if (!(unbalanced_tolerance > 0)) return make_error("unbalanced_tolerance must be > 0, got {}", unbalanced_tolerance);
  if (check_every == 0) return make_error("check_every must be >= 1");
  if (!(settle_inertial_times >= 0)) return make_error("settle_inertial_times must be >= 0, got {}", settle_inertial_times);
  if (!(settle_e_change > 0)) return make_error("settle_e_change must be > 0, got {}", settle_e_change);
  if (!(relax_inertial_times >= 0)) return make_error("relax_inertial_times must be >= 0, got {}", relax_inertial_times);
  if (!(relax_damping >= 0 && relax_damping < 1)) return make_error("relax_damping must be in [0, 1), got {}", relax_damping);
  return servo.validate();
}

Expected<void> ShearDef::validate() const {
  if (!(p0 > 0) || !std::isfinite(p0)) return make_error("p0 must be > 0 Pa, got {}", p0);
  if (!(strain_rate >= 0) || !std::isfinite(strain_rate)) return make_error("strain_rate must be >= 0 1/s, got {}", strain_rate);
  if (!(inertial_number >= 0)) return make_error("inertial_number must be >= 0, got {}", inertial_number);
  if (strain_rate == 0 && inertial_number == 0) return make_error("give a strain rate or a target inertial number");
  if (strain_rate > 0 && inertial_number > 0) return make_error("give a strain rate or an inertial number, not both");
  if (!(final_strain > 0 && final_strain < 0.9)) return make_error("final_strain must be in (0, 0.9), got {}", final_strain);
  if (!(output_interval > 0 && output_interval <= final_strain))
    return make_error("output_interval must be in (0, final_strain], got {}", output_interval);
  return servo.validate();
}

// ---- Consolidation -------------------------------------------------------------------------

namespace {
control::ServoGains gains(const ServoSettings& sv) { return {sv.relaxation, sv.max_wall_speed, sv.integral_steps}; }
}  // namespace

control::ConsolidationDef ConsolidationDef::servo_phase() const {
  control::ConsolidationDef d;
  d.target_stress = p0;
  d.stress_tolerance = stress_tolerance;
  d.unbalanced_tolerance = unbalanced_tolerance;
  d.servo = gains(servo);
  d.max_steps = max_steps;
  d.check_every = check_every;
  d.settle_inertial_times = settle_inertial_times;
  d.settle_e_change = settle_e_change;
  d.servo_before_first_step = true;  // the boundary moves from the first step
  d.stop = stop;
  return d;
}

Expected<ConsolidationReport> consolidate(dem::World& world, const ConsolidationDef& def,
                                          const ConsolidationProgress& progress) {
  if (auto v = def.validate(); !v) return v.error();
  control::ConsolidationProgress each_check;
  if (progress)
    each_check = [&progress](std::uint64_t s, const dem::Measures& m) { progress(control::consolidation_point(s, m)); };
  return control::consolidate(world, def.servo_phase(), each_check);
}

// ---- History -------------------------------------------------------------------------------

namespace {
// A finite value as the shortest text that reads back exactly; a non-finite one as an empty cell
// (never "nan", docs/analysis.md).
std::string cell(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string(); }
}  // namespace

std::string history_csv(const std::vector<HistoryRow>& rows) {
  std::string s;
  const auto& cols = labdata::history_columns();  // the format's one definition, shared with its readers
  for (std::size_t k = 0; k < cols.size(); ++k) s += (k ? "," : "") + cols[k];
  s += '\n';
  for (const HistoryRow& r : rows) {
    const double v[] = {r.t,           r.eps_a,        r.eps_v,        r.eps_d,          r.sigma1 / 1e3,
                        r.sigma2 / 1e3, r.sigma3 / 1e3, r.q / 1e3,      r.p / 1e3,        r.du / 1e3,
                        r.e,           r.z,            r.unbalanced_max, r.unbalanced_mean, r.inertial,
                        r.kinetic,     r.q_lw / 1e3,   r.p_lw / 1e3,   r.sliding,
                        r.q_ms / 1e3,  r.p_ms / 1e3,   r.e_ms};
    for (std::size_t k = 0; k < std::size(v); ++k) {
      if (k) s += ',';
      s += cell(v[k]);
    }
    s += '\n';
  }
  return s;
}

// ---- Shear ---------------------------------------------------------------------------------

double mass_d50(const dem::World& w) {
  const auto& r = w.particles().r;
  std::vector<double> d(r.size());
  for (std::size_t k = 0; k < r.size(); ++k) d[k] = 2.0 * r[k];
  return grading::realised_characteristics(d).d50;
}

double mean_density(const dem::World& w) {
  const auto& p = w.particles();
  double m = 0, v = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!(p.inv_m[k] > 0)) continue;
    m += 1.0 / p.inv_m[k];
    v += 4.0 / 3.0 * std::numbers::pi * p.r[k] * p.r[k] * p.r[k];
  }
  return v > 0 ? m / v : 0.0;
}

double rate_from_inertial_number(double inertial, double d50, double density, double p0) {
  return inertial / (d50 * std::sqrt(density / p0));
}

namespace {
// q = σ_zz − (σ_xx + σ_yy)/2 and p' = tr σ / 3 of a stress tensor (SPEC §7, axis z axial).
struct QandP {
  double q, p;
};
QandP q_and_p(const Mat3& s) { return {s(2, 2) - 0.5 * (s(0, 0) + s(1, 1)), s.trace() / 3.0}; }
}  // namespace

HistoryRow ShearTest::measure_row(const dem::World& w, const ShearState& s) {
  const dem::Measures m = w.measure();
  HistoryRow r;
  r.t = w.time() - s.t0;
  r.eps_a = (s.lz0 - control::boundary_length(w, 2)) / s.lz0;
  r.eps_v = (s.v0 - w.volume()) / s.v0;
  r.eps_d = r.eps_a - r.eps_v / 3.0;
  r.sigma1 = m.boundary_stress.z;
  r.sigma2 = m.boundary_stress.y;
  r.sigma3 = m.boundary_stress.x;
  const double s3 = 0.5 * (m.boundary_stress.x + m.boundary_stress.y);
  r.q = r.sigma1 - s3;
  r.p = (r.sigma1 + 2.0 * s3) / 3.0;
  r.du = s.drainage == 1 ? s.p0 - s3 : 0.0;
  r.e = m.void_ratio;
  r.z = m.coordination;
  r.unbalanced_max = m.unbalanced_max_ratio;
  r.unbalanced_mean = m.unbalanced_mean_ratio;
  r.inertial = r.p > 0 ? s.rate * s.d50 * std::sqrt(s.density / r.p) : std::numeric_limits<double>::quiet_NaN();
  r.kinetic = m.kinetic_translational + m.kinetic_rotational;
  const QandP lw = q_and_p(m.love_weber_stress);
  r.q_lw = lw.q;
  r.p_lw = lw.p;
  r.sliding = m.sliding_fraction;
  const dem::SphereRegion region = dem::central_sphere_region(w);
  if (region.radius > 0) {
    const dem::RegionMeasures ms = dem::measure_in_sphere(w, region);
    const QandP qp = q_and_p(ms.stress);
    r.q_ms = qp.q;
    r.p_ms = qp.p;
    r.e_ms = ms.void_ratio;
  } else {
    r.q_ms = r.p_ms = r.e_ms = std::numeric_limits<double>::quiet_NaN();
  }
  return r;
}

namespace {

// Sets the lateral walls of a constant-volume test to their exact positions for the current L_z
// and gives them the velocities that carry them to the exact positions after the next step.
void constant_volume_walls(dem::WallBox& b, const ShearState& s, double dt) {
  const double lz = b.length(2);
  const double k = std::sqrt(s.v0 / (s.lx0 * s.ly0 * lz));
  b.lo.x = s.cx - 0.5 * s.lx0 * k;
  b.hi.x = s.cx + 0.5 * s.lx0 * k;
  b.lo.y = s.cy - 0.5 * s.ly0 * k;
  b.hi.y = s.cy + 0.5 * s.ly0 * k;
  const double lz_next = (b.hi.z + b.velocity[5] * dt) - (b.lo.z + b.velocity[4] * dt);
  const double kn = std::sqrt(s.v0 / (s.lx0 * s.ly0 * lz_next));
  b.velocity[0] = ((s.cx - 0.5 * s.lx0 * kn) - b.lo.x) / dt;
  b.velocity[1] = ((s.cx + 0.5 * s.lx0 * kn) - b.hi.x) / dt;
  b.velocity[2] = ((s.cy - 0.5 * s.ly0 * kn) - b.lo.y) / dt;
  b.velocity[3] = ((s.cy + 0.5 * s.ly0 * kn) - b.hi.y) / dt;
}

// The same for a periodic cell: h_xx, h_yy set to their exact values for the current h_zz, and
// L_xx, L_yy such that the engine's advance h ← (I + L·Δt)·h lands on the next exact values.
void constant_volume_cell(dem::PeriodicCell& c, const ShearState& s, double dt) {
  const double lz = c.h(2, 2);
  const double k = std::sqrt(s.v0 / (s.lx0 * s.ly0 * lz));
  c.h(0, 0) = s.lx0 * k;
  c.h(1, 1) = s.ly0 * k;
  const double lz_next = (1.0 + c.velocity_gradient(2, 2) * dt) * lz;
  const double kn = std::sqrt(s.v0 / (s.lx0 * s.ly0 * lz_next));
  c.velocity_gradient(0, 0) = (s.lx0 * kn / c.h(0, 0) - 1.0) / dt;
  c.velocity_gradient(1, 1) = (s.ly0 * kn / c.h(1, 1) - 1.0) / dt;
}

// The axial compressive strain rate of the cell for the next step: the platens of the wall box
// move at the constant speed ε̇·L_z0/2 each, so ε_a = (L_z0 − L_z)/L_z0 grows at ε̇ exactly; the
// cell matches it with −L_zz = ε̇·L_z0/L_z.
double cell_axial_rate(const dem::PeriodicCell& c, const ShearState& s) { return s.rate * s.lz0 / c.h(2, 2); }

// The lateral stress servo of a drained test (σ_xx = σ_yy = p0', axis z strain-controlled), with
// its integral parts kept in the shear state (faces x−, x+, y−, y+ of the walls; axes x, y of a
// cell) so that a resumed test continues bit-identically.
void lateral_servo(dem::World& w, ShearState& s) {
  const double axial = w.periodic() ? cell_axial_rate(w.cell(), s) : 0.0;
  control::StressServo servo({{{true, s.p0}, {true, s.p0}, {false, 0.0, axial}}},
                         {s.relaxation, s.max_wall_speed, s.integral_steps});
  std::copy(std::begin(s.v_integral), std::end(s.v_integral), servo.integral().begin());
  servo.apply(w);
  std::copy(servo.integral().begin(), servo.integral().begin() + 4, std::begin(s.v_integral));
}

double row_target(const ShearState& s, std::uint64_t k) {
  return std::min(static_cast<double>(k) * s.output_interval, s.final_strain);
}

void record(ShearState& s, std::vector<HistoryRow>& rows, const HistoryRow& r) {
  rows.push_back(r);
  s.max_inertial = std::max(s.max_inertial, std::isfinite(r.inertial) ? r.inertial : 0.0);
  if (r.p > 0) s.max_lw_deviation = std::max(s.max_lw_deviation, std::abs(r.p_lw - r.p) / r.p);
  if (s.drainage == 0 && r.eps_a >= 1e-3) {
    const double e = std::max(std::abs(r.sigma2 - s.p0), std::abs(r.sigma3 - s.p0)) / s.p0;
    s.max_sigma3_error = std::max(s.max_sigma3_error, e);
    s.sum_sigma3_error += e;
    ++s.n_sigma3;
  }
}

}  // namespace

void ShearTest::install(dem::World& world) {
  world.clear_hooks();
  auto st = state_;
  auto rows = rows_;
  world.add_end_of_step_hook([st, rows](dem::World& w) {
    if (st->drainage == 1) {
      if (w.periodic()) {
        w.cell().velocity_gradient(2, 2) = -cell_axial_rate(w.cell(), *st);
        constant_volume_cell(w.cell(), *st, w.time_step());
      } else {
        constant_volume_walls(w.walls(), *st, w.time_step());
      }
      st->max_abs_eps_v = std::max(st->max_abs_eps_v, std::abs((st->v0 - w.volume()) / st->v0));
    } else {
      lateral_servo(w, *st);
    }
    const double eps = (st->lz0 - control::boundary_length(w, 2)) / st->lz0;
    const bool final_done = !rows->empty() && rows->back().eps_a >= st->final_strain;
    if (!final_done && eps >= row_target(*st, st->next_row)) {
      record(*st, *rows, measure_row(w, *st));
      ++st->next_row;
    }
  });
}

Expected<ShearTest> ShearTest::start(dem::World& world, const ShearDef& def) {
  if (auto v = def.validate(); !v) return v.error();
  ShearTest t;
  t.state_ = std::make_shared<ShearState>();
  t.rows_ = std::make_shared<std::vector<HistoryRow>>();
  ShearState& s = *t.state_;
  s.drainage = def.drainage == Drainage::Drained ? 0 : 1;
  s.p0 = def.p0;
  s.final_strain = def.final_strain;
  s.output_interval = def.output_interval;
  s.relaxation = def.servo.relaxation;
  s.max_wall_speed = def.servo.max_wall_speed;
  s.integral_steps = def.servo.integral_steps;
  s.wall_kn = dem::normal_stiffness(world.def().wall_law, 0.0, 0.0);  // recorded only (linear: k_n; Hertz: 0)
  s.lx0 = control::boundary_length(world, 0);
  s.ly0 = control::boundary_length(world, 1);
  s.lz0 = control::boundary_length(world, 2);
  s.v0 = world.volume();
  const dem::WallBox& b = world.walls();  // (a periodic world's is empty: cx, cy unused there)
  s.cx = 0.5 * (b.lo.x + b.hi.x);
  s.cy = 0.5 * (b.lo.y + b.hi.y);
  s.t0 = world.time();
  s.step0 = world.step_count();
  s.d50 = mass_d50(world);
  s.density = mean_density(world);
  if (!(s.d50 > 0) || !(s.density > 0)) return make_error("the specimen has no spheres with mass");
  s.rate = def.strain_rate > 0 ? def.strain_rate
                               : rate_from_inertial_number(def.inertial_number, s.d50, s.density, def.p0);
  const double vz = 0.5 * s.rate * s.lz0;
  if (vz * world.time_step() > 1e-3 * s.lz0)
    return make_error("strain rate {} 1/s moves the platens more than 0.1 % of the height per step", s.rate);
  if (world.periodic()) {
    if (world.cell().h(0, 1) != 0 || world.cell().h(0, 2) != 0 || world.cell().h(1, 0) != 0 ||
        world.cell().h(1, 2) != 0 || world.cell().h(2, 0) != 0 || world.cell().h(2, 1) != 0)
      return make_error("a triaxial test needs an orthorhombic periodic cell (h diagonal)");
    world.cell().velocity_gradient = Mat3{};
    world.cell().velocity_gradient(2, 2) = -cell_axial_rate(world.cell(), s);
  } else {
    world.walls().velocity = {};
    world.walls().velocity[4] = vz;   // bottom platen up
    world.walls().velocity[5] = -vz;  // top platen down
  }
  t.install(world);
  if (s.drainage == 1) {
    if (world.periodic()) constant_volume_cell(world.cell(), s, world.time_step());
    else constant_volume_walls(world.walls(), s, world.time_step());
  }
  record(s, *t.rows_, measure_row(world, s));
  return t;
}

double ShearTest::eps_a(const dem::World& w) const {
  return (state_->lz0 - control::boundary_length(w, 2)) / state_->lz0;
}

std::uint64_t ShearTest::remaining_steps(const dem::World& w) const {
  const double left = state_->final_strain - eps_a(w);
  if (left <= 0) return 0;
  return static_cast<std::uint64_t>(std::ceil(left / (state_->rate * w.time_step())));
}

Expected<bool> ShearTest::advance(dem::World& world, double stop_strain, std::uint64_t max_steps) {
  std::uint64_t done_steps = 0;
  const auto finished = [&] { return !rows_->empty() && rows_->back().eps_a >= state_->final_strain; };
  while (!finished() && done_steps < max_steps) {
    const double stop = std::min(stop_strain, state_->final_strain);
    const double left = stop - eps_a(world);
    if (left <= 0 && stop < state_->final_strain) break;
    std::uint64_t n = left > 0 ? static_cast<std::uint64_t>(std::ceil(left / (state_->rate * world.time_step()))) : 1;
    n = std::clamp<std::uint64_t>(n, 1, max_steps - done_steps);
    if (auto r = world.step(n); !r) return r.error();
    done_steps += n;
  }
  return finished();
}

ShearSummary ShearTest::summary(const dem::World& w) const {
  const ShearState& s = *state_;
  ShearSummary r;
  r.max_abs_eps_v = s.max_abs_eps_v;
  r.max_sigma3_error = s.max_sigma3_error;
  r.mean_sigma3_error = s.n_sigma3 ? s.sum_sigma3_error / static_cast<double>(s.n_sigma3) : 0.0;
  r.max_inertial = s.max_inertial;
  r.max_lw_deviation = s.max_lw_deviation;
  r.strain_rate = s.rate;
  r.steps = w.step_count() - s.step0;
  return r;
}

namespace {
constexpr char state_magic[16] = "GRAINLAB-TRIAX";
constexpr std::uint32_t state_version = 4;  // 3: HistoryRow::sliding; 4: q_ms, p_ms, e_ms
constexpr std::uint32_t state_version_v3 = 3;
// A version-3 row is a HistoryRow without its last three doubles (all members are doubles, the
// new ones appended), so a test saved by an older build resumes: its earlier rows get NaN there.
constexpr std::size_t row_doubles = sizeof(HistoryRow) / sizeof(double);
constexpr std::size_t row_doubles_v3 = row_doubles - 3;
static_assert(sizeof(HistoryRow) == row_doubles * sizeof(double), "HistoryRow must hold doubles only");
}  // namespace

Expected<void> ShearTest::save(const std::filesystem::path& path) const {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
    if (!o) return make_error("cannot write '{}'", tmp.string());
    o.write(state_magic, sizeof state_magic);
    o.write(reinterpret_cast<const char*>(&state_version), sizeof state_version);
    o.write(reinterpret_cast<const char*>(state_.get()), sizeof(ShearState));
    const std::uint64_t n = rows_->size();
    o.write(reinterpret_cast<const char*>(&n), sizeof n);
    o.write(reinterpret_cast<const char*>(rows_->data()), static_cast<std::streamsize>(n * sizeof(HistoryRow)));
    if (!o) return make_error("cannot write '{}'", tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return make_error("cannot rename '{}' to '{}': {}", tmp.string(), path.string(), ec.message());
  return {};
}

Expected<ShearTest> ShearTest::resume(dem::World& world, const std::filesystem::path& path) {
  std::ifstream i(path, std::ios::binary);
  if (!i) return make_error("cannot read '{}'", path.string());
  char magic[16];
  std::uint32_t version = 0;
  ShearTest t;
  t.state_ = std::make_shared<ShearState>();
  t.rows_ = std::make_shared<std::vector<HistoryRow>>();
  std::uint64_t n = 0;
  if (!i.read(magic, sizeof magic) || std::memcmp(magic, state_magic, sizeof magic) != 0)
    return make_error("'{}' is not a triaxial state file", path.string());
  if (!i.read(reinterpret_cast<char*>(&version), sizeof version) || (version != state_version && version != state_version_v3))
    return make_error("'{}': unsupported state version {} (this build reads {} and {})", path.string(), version,
                      state_version_v3, state_version);
  if (!i.read(reinterpret_cast<char*>(t.state_.get()), sizeof(ShearState)) ||
      !i.read(reinterpret_cast<char*>(&n), sizeof n) || n > 100'000'000)
    return make_error("'{}' is truncated", path.string());
  t.rows_->resize(n);
  const std::size_t per_row = version == state_version_v3 ? row_doubles_v3 : row_doubles;
  std::vector<double> raw(n * per_row);
  if (n && !i.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size() * sizeof(double))))
    return make_error("'{}' is truncated", path.string());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < n; ++k) {
    double v[row_doubles];
    std::fill(std::begin(v), std::end(v), nan);
    std::copy_n(raw.data() + k * per_row, per_row, v);
    std::memcpy(&(*t.rows_)[k], v, sizeof v);
  }
  t.install(world);
  return t;
}

}  // namespace grainlab::triaxial
