#pragma once
// FNV-1a 64-bit hash over raw bytes: used to compare full engine states bit for bit.
#include <cstddef>
#include <cstdint>
#include <span>

namespace grainlab {

class StateHasher {
 public:
  void add_bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h_ ^= p[i];
      h_ *= 1099511628211ULL;
    }
  }
  template <class T>
  void add(std::span<const T> s) { add_bytes(s.data(), s.size_bytes()); }
  template <class T>
  void add_value(const T& v) { add_bytes(&v, sizeof(T)); }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 1469598103934665603ULL;
};

}  // namespace grainlab
