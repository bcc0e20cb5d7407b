#include "dem/particle_store.hpp"

namespace grainlab::dem {
namespace {
template <class T>
void apply(std::vector<T>& a, std::span<const std::uint32_t> perm) {
  std::vector<T> out(a.size());
  for (std::size_t k = 0; k < perm.size(); ++k) out[k] = a[perm[k]];
  a.swap(out);
}
}  // namespace

void ParticleStore::permute(std::span<const std::uint32_t> perm) {
  apply(x, perm); apply(v, perm); apply(w, perm); apply(f, perm); apply(t, perm);
  apply(r, perm); apply(inv_m, perm); apply(inv_I, perm); apply(id, perm);
}

}  // namespace grainlab::dem
