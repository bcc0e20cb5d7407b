#pragma once
// Six rigid, planar, axis-aligned walls bounding a cuboid: faces x−, x+, y−, y+, z−, z+.
// The caller sets each wall's position and/or velocity; World::step advances positions by
// velocity·Δt. The engine reports the force that the particles exert on each wall.
#include <array>

#include "core/vec3.hpp"

namespace grainlab::dem {

enum class Face : int { XMinus = 0, XPlus = 1, YMinus = 2, YPlus = 3, ZMinus = 4, ZPlus = 5 };
inline constexpr int face_count = 6;
constexpr int axis_of(Face f) { return static_cast<int>(f) / 2; }
constexpr bool is_plus(Face f) { return static_cast<int>(f) % 2 == 1; }

struct WallBox {
  Vec3 lo, hi;                          ///< positions of the minus and plus faces [m]
  std::array<double, face_count> velocity{};  ///< normal velocity of each face along +axis [m/s]
  std::array<Vec3, face_count> force{};       ///< force exerted by particles on each face at t [N]
  std::array<int, face_count> contacts{};     ///< touching particles per face at t

  double position(Face f) const { return is_plus(f) ? hi[axis_of(f)] : lo[axis_of(f)]; }
  void set_position(Face f, double p) { (is_plus(f) ? hi : lo)[axis_of(f)] = p; }
  double length(int axis) const { return hi[axis] - lo[axis]; }
  double volume() const { return length(0) * length(1) * length(2); }
  /// Current area of a face [m²].
  double area(Face f) const {
    const int a = axis_of(f);
    return length((a + 1) % 3) * length((a + 2) % 3);
  }
  /// Compressive normal stress on the two faces normal to `axis`: mean of their outward normal
  /// forces over the current face area [Pa], compression positive.
  double normal_stress(int axis) const {
    const double f_minus = -force[2 * axis][axis];  // particles push the minus face towards −axis
    const double f_plus = force[2 * axis + 1][axis];
    return 0.5 * (f_minus + f_plus) / area(static_cast<Face>(2 * axis));
  }
};

}  // namespace grainlab::dem
