#pragma once
// Particle data, stored per quantity (structure of arrays): one contiguous array per field, no
// heap object per particle. Index k is a particle's current slot; the engine reorders slots
// along a space-filling curve (see World) so that neighbours are near in memory, and `id` keeps
// each particle's original index for output.
#include <cstdint>
#include <span>
#include <vector>

#include "core/vec3.hpp"

namespace grainlab::dem {

struct ParticleStore {
  std::vector<Vec3> x;        ///< centre position [m]
  std::vector<Vec3> v;        ///< velocity at the half step t − Δt/2 [m/s]
  std::vector<Vec3> w;        ///< angular velocity at t − Δt/2 [rad/s]
  std::vector<Vec3> f;        ///< total force at t (contacts + walls, before damping) [N]
  std::vector<Vec3> t;        ///< total moment about the centre at t [N·m]
  std::vector<double> r;      ///< radius [m]
  std::vector<double> inv_m;  ///< 1 / mass [1/kg] (0 = fixed)
  std::vector<double> inv_I;  ///< 1 / moment of inertia [1/(kg·m²)]
  std::vector<std::uint32_t> id;  ///< original index (order of insertion)

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n) {
    x.resize(n); v.resize(n); w.resize(n); f.resize(n); t.resize(n);
    r.resize(n); inv_m.resize(n); inv_I.resize(n); id.resize(n);
  }
  /// Applies a permutation: new slot k takes old slot perm[k].
  void permute(std::span<const std::uint32_t> perm);
};

}  // namespace grainlab::dem
