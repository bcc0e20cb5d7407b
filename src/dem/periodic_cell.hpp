#pragma once
// A periodic cell: the boundary of an element test without walls (PFC's periodic space, YADE's
// Cell, LAMMPS's triclinic box with fix deform). docs/periodic_cell.md has the equations.
//
// The cell is the parallelepiped {h·s : s ∈ [0, 1)³}, h's columns being its three edge vectors;
// space is tiled by its images h·(s + n), n ∈ ℤ³. The cell's shape is a state variable: h and
// the velocity gradient L of the homogeneous (affine) deformation, the cell advancing
// h ← (I + L·Δt)·h per step. A sphere's velocity is split into the affine part L·x and its
// fluctuation u; the engine stores u (ParticleStore::v) and moves a centre by
// x ← x + (u + L·x)·Δt, so that the reduced coordinate s = h⁻¹x changes by the fluctuation
// alone. Everything velocity-dependent but the affine kinematics (local damping, dashpots through
// the relative velocity) sees u; the relative velocity of a pair gains L·d, d the branch vector
// to the image in contact.
//
// The engine writes the contact stress and the servo's stiffness estimate at every step, as it
// writes the wall forces of a WallBox; the caller sets L.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/vec3.hpp"

namespace grainlab::dem {

struct PeriodicCell {
  Mat3 h;                  ///< edge vectors as columns [m]; determinant(h) > 0
  Mat3 velocity_gradient;  ///< L [1/s]: the affine velocity field L·x (diagonal: axial strain rates)

  // Written by the engine at every step, from the force evaluation at t:
  Mat3 contact_stress;     ///< (1/V)·Σ f ⊗ d over the touching pairs [Pa], compression positive
  /// K_ab = (1/V)·Σ k_c·|d|²·n_a²·n_b² over the touching pairs [Pa], k_c each contact's tangent
  /// normal stiffness: how σ_aa changes with an affine strain ε_bb if every contact were a normal
  /// spring (no rearrangement), the servo's estimate (control/cell_servo.hpp). 0 without contacts.
  Mat3 stiffness;
  int contacts = 0;        ///< touching pairs at t

  double volume() const { return determinant(h); }
  /// Width of the cell across the faces spanned by the other two edges [m]: V / |h_b × h_c|.
  /// For an orthorhombic cell (diagonal h) the edge length h(a, a).
  double width(int axis) const {
    const Vec3 b = column(h, (axis + 1) % 3), c = column(h, (axis + 2) % 3);
    return volume() / norm(cross(b, c));
  }
  double min_width() const { return std::min({width(0), width(1), width(2)}); }
  /// An orthorhombic cell of edges l (the wall box's analogue).
  static PeriodicCell box(const Vec3& l) {
    PeriodicCell c;
    for (int a = 0; a < 3; ++a) c.h(a, a) = l[a];
    return c;
  }
};

/// Integer image of a pair: the branch vector is d = x_j + h·n − x_i.
struct PairImage {
  std::int8_t n[3] = {0, 0, 0};
  std::int8_t pad = 0;
  bool is_zero() const { return (n[0] | n[1] | n[2]) == 0; }
};

}  // namespace grainlab::dem
