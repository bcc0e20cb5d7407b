// Measures of a World state (SPEC §5–6) and the contact view used by analysis and output.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/hash.hpp"
#include "dem/region_measures.hpp"
#include "dem/world.hpp"

namespace grainlab::dem {

std::string_view to_string(Boundary b) { return b == Boundary::Periodic ? "periodic" : "walls"; }

Expected<Boundary> parse_boundary(std::string_view s) {
  if (s == "walls") return Boundary::Walls;
  if (s == "periodic") return Boundary::Periodic;
  return make_error("unknown boundary '{}' (expected \"walls\" or \"periodic\")", s);
}

void World::for_each_contact(const std::function<void(const ContactView&)>& fn) const {
  const std::size_t n = p_.size();
  if (pair_start_.size() != n + 1) return;
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t q = pair_start_[i]; q < pair_start_[i + 1]; ++q) {
      const std::uint32_t j = pair_j_[q];
      const Vec3 d = branch(i, q);
      const double dist = norm(d);
      const double delta = p_.r[i] + p_.r[j] - dist;
      if (!(delta > 0)) continue;
      const Vec3 nrm = d * (1.0 / dist);
      ContactView c{i, j, false, p_.x[i] + (p_.r[i] - 0.5 * delta) * nrm, nrm,
                    fn_[q] * nrm + shear_[q], d, touching_[q] == 2};
      fn(c);
    }
    for (std::uint32_t q = wall_start_[i]; q < wall_start_[i + 1]; ++q) {
      if (!(wc_fn_[q] > 0) && norm2(wc_force_[q]) == 0) continue;
      const Face fc = static_cast<Face>(wc_face_[q]);
      const int a = axis_of(fc);
      const double dist = is_plus(fc) ? walls_.hi[a] - p_.x[i][a] : p_.x[i][a] - walls_.lo[a];
      Vec3 nrm{};
      nrm[a] = is_plus(fc) ? 1.0 : -1.0;
      // Midpoint of the overlap, the point where the engine applies the wall force.
      const Vec3 point = p_.x[i] + 0.5 * (p_.r[i] + dist) * nrm;
      fn(ContactView{i, static_cast<std::uint32_t>(fc), true, point, nrm, wc_force_[q], point - p_.x[i]});
    }
  }
}

double sphere_intersection_volume(double R, double r, double d) {
  const double pi = std::numbers::pi;
  if (d >= R + r) return 0.0;
  const double small = std::min(R, r), big = std::max(R, r);
  if (d <= big - small) return 4.0 / 3.0 * pi * small * small * small;
  // Lens: two spherical caps cut by the radical plane.
  return pi * (R + r - d) * (R + r - d) * (d * d + 2 * d * r - 3 * r * r + 2 * d * R + 6 * r * R - 3 * R * R) /
         (12.0 * d);
}

MeanSizeAndDensity mean_size_and_density(const World& w) {
  const auto& p = w.particles();
  double r_sum = 0, mass = 0, solid = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    r_sum += p.r[k];
    if (p.inv_m[k] > 0) mass += 1.0 / p.inv_m[k];
    solid += 4.0 / 3.0 * std::numbers::pi * p.r[k] * p.r[k] * p.r[k];
  }
  return {r_sum / static_cast<double>(std::max<std::size_t>(1, p.size())), solid > 0 ? mass / solid : 0};
}

double inertial_time(const World& w, double stress) {
  const auto [r_mean, rho] = mean_size_and_density(w);
  return stress > 0 ? 2 * r_mean * std::sqrt(rho / stress) : 0;
}

RegionPorosity porosity_in_sphere(const World& w, const Vec3& centre, double radius) {
  const auto& p = w.particles();
  double solid = 0;
  for (std::size_t k = 0; k < p.size(); ++k) solid += sphere_intersection_volume(radius, p.r[k], norm(p.x[k] - centre));
  const double region = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
  RegionPorosity out;
  out.solid_fraction = solid / region;
  out.void_ratio = solid > 0 ? (region - solid) / solid : 0.0;
  return out;
}

SphereRegion central_sphere_region(const World& w) {
  if (w.periodic()) return {};  // no walls, no wall layer to leave out: the whole cell is the interior
  const WallBox& b = w.walls();
  const auto& r = w.particles().r;
  const double d_max = r.empty() ? 0.0 : 2.0 * *std::max_element(r.begin(), r.end());
  const double radius = 0.5 * std::min({b.length(0), b.length(1), b.length(2)}) - d_max;
  if (!(radius > 0)) return {};
  return {0.5 * (b.lo + b.hi), radius};
}

RegionMeasures measure_in_sphere(const World& w, const SphereRegion& region) {
  RegionMeasures out;
  if (!(region.radius > 0)) return out;
  const auto& p = w.particles();
  const double r2 = region.radius * region.radius;
  std::vector<char> inside(p.size(), 0);
  double v_inside = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (norm2(p.x[k] - region.centre) < r2) {
      inside[k] = 1;
      ++out.spheres;
      v_inside += 4.0 / 3.0 * std::numbers::pi * p.r[k] * p.r[k] * p.r[k];
    }
  const RegionPorosity por = porosity_in_sphere(w, region.centre, region.radius);
  out.solid_fraction = por.solid_fraction;
  out.void_ratio = por.void_ratio;
  if (out.spheres == 0) return out;
  // view.force is the force a exerts on b: a's term is F ⊗ (x_c − x_a), b's is (−F) ⊗ (x_c − x_b).
  Mat3 s;
  w.for_each_contact([&](const ContactView& c) {
    if (inside[c.a]) s += outer(c.force, c.point - p.x[c.a]);
    if (!c.is_wall && inside[c.b]) s += outer(c.force, p.x[c.b] - c.point);
  });
  s *= out.solid_fraction / v_inside;
  out.stress = s;
  return out;
}

Measures World::measure() const {
  Measures m;
  const std::size_t n = p_.size();
  std::vector<int> contacts_of(n, 0);
  double force_sum = 0;
  std::size_t force_count = 0, sliding = 0;
  Mat3 lw;
  for_each_contact([&](const ContactView& c) {
    force_sum += norm(c.force);
    ++force_count;
    lw += outer(c.force, c.branch);
    if (c.is_wall) {
      ++m.wall_contacts;
    } else {
      ++m.contacts;
      sliding += c.sliding;
      ++contacts_of[c.a];
      ++contacts_of[c.b];
    }
  });
  m.mean_contact_force = force_count ? force_sum / static_cast<double>(force_count) : 0.0;
  double fmax = 0, fsum = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double fk = norm(p_.f[k]);
    fmax = std::max(fmax, fk);
    fsum += fk;
    m.kinetic_translational += 0.5 * norm2(p_.v[k]) / p_.inv_m[k];
    m.kinetic_rotational += 0.5 * norm2(p_.w[k]) / p_.inv_I[k];
    m.solid_volume += 4.0 / 3.0 * std::numbers::pi * p_.r[k] * p_.r[k] * p_.r[k];
  }
  if (m.mean_contact_force > 0 && n > 0) {
    m.unbalanced_max_ratio = fmax / m.mean_contact_force;
    m.unbalanced_mean_ratio = (fsum / static_cast<double>(n)) / m.mean_contact_force;
  }
  std::size_t n0 = 0, n1 = 0;
  for (int c : contacts_of) {
    n0 += c == 0;
    n1 += c == 1;
  }
  m.rattlers = n0 + n1;
  if (m.contacts > 0) m.sliding_fraction = static_cast<double>(sliding) / static_cast<double>(m.contacts);
  if (n > 0) m.coordination = 2.0 * static_cast<double>(m.contacts) / static_cast<double>(n);
  if (n > n0 + n1)
    m.coordination_no_rattlers = (2.0 * static_cast<double>(m.contacts) - static_cast<double>(n1)) /
                                 static_cast<double>(n - n0 - n1);
  m.box_volume = volume();
  lw *= 1.0 / m.box_volume;
  m.love_weber_stress = lw;
  for (std::size_t k = 0; k < n; ++k) m.kinetic_stress += outer((1.0 / p_.inv_m[k]) * p_.v[k], p_.v[k]);
  m.kinetic_stress *= 1.0 / m.box_volume;
  if (periodic_) {
    for (int a = 0; a < 3; ++a) m.boundary_stress[a] = cell_.contact_stress(a, a);
  } else {
    for (int a = 0; a < 3; ++a) m.wall_stress[a] = walls_.normal_stress(a);
    m.boundary_stress = m.wall_stress;
  }
  m.void_ratio = m.solid_volume > 0 ? (m.box_volume - m.solid_volume) / m.solid_volume : 0.0;
  // Elastic energy of every touching contact.
  std::visit(
      [&](const auto& law) {
        for (std::uint32_t i = 0; i + 1 < pair_start_.size(); ++i)
          for (std::uint32_t q = pair_start_[i]; q < pair_start_[i + 1]; ++q) {
            const double delta = p_.r[i] + p_.r[pair_j_[q]] - norm(branch(i, q));
            const double ri = p_.r[i], rj = p_.r[pair_j_[q]];
            if (!(delta > 0)) continue;
            const double r_eff = ri * rj / (ri + rj);
            m.elastic_energy += law.elastic_energy(delta, r_eff, shear_[q]);
            if (!roll_.empty())
              m.rolling_elastic_energy += law.rolling.elastic_energy(roll_[q], law.tangential_stiffness(delta, r_eff), r_eff);
          }
      },
      def_.particle_law);
  std::visit(
      [&](const auto& law) {
        for (std::uint32_t i = 0; i + 1 < wall_start_.size(); ++i)
          for (std::uint32_t q = wall_start_[i]; q < wall_start_[i + 1]; ++q) {
            const Face fc = static_cast<Face>(wc_face_[q]);
            const int a = axis_of(fc);
            const double dist = is_plus(fc) ? walls_.hi[a] - p_.x[i][a] : p_.x[i][a] - walls_.lo[a];
            const double delta = p_.r[i] - dist;
            if (delta > 0) m.elastic_energy += law.elastic_energy(delta, p_.r[i], wc_shear_[q]);
          }
      },
      def_.wall_law);
  m.elastic_energy += m.rolling_elastic_energy;
  return m;
}

std::uint64_t World::state_hash() const {
  StateHasher h;
  h.add(std::span<const Vec3>(p_.x));
  h.add(std::span<const Vec3>(p_.v));
  h.add(std::span<const Vec3>(p_.w));
  h.add(std::span<const Vec3>(p_.f));
  h.add(std::span<const Vec3>(p_.t));
  h.add(std::span<const double>(p_.r));
  h.add(std::span<const std::uint32_t>(p_.id));
  h.add(std::span<const std::uint32_t>(pair_start_));
  h.add(std::span<const std::uint32_t>(pair_j_));
  h.add(std::span<const Vec3>(shear_));
  h.add(std::span<const double>(fn_));
  h.add(std::span<const std::uint32_t>(wall_start_));
  h.add(std::span<const std::uint8_t>(wc_face_));
  h.add(std::span<const Vec3>(wc_shear_));
  h.add_value(walls_.lo);
  h.add_value(walls_.hi);
  h.add_value(walls_.velocity);
  h.add_value(walls_.force);
  h.add_value(time_);
  h.add_value(steps_);
  if (!roll_.empty()) h.add(std::span<const Vec3>(roll_));  // (only with rolling resistance: earlier hashes hold)
  if (periodic_) {  // (not added for the wall box, whose hashes stay those of earlier builds)
    h.add_value(cell_.h);
    h.add_value(cell_.velocity_gradient);
    h.add(std::span<const PairImage>(image_));
  }
  return h.value();
}

}  // namespace grainlab::dem
