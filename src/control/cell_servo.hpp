#pragma once
// The stress servo of a periodic cell, the analogue of the wall servo (control/wall_servo.hpp). Per
// step, the stress-controlled axes take `relaxation` of the strain that would remove their
// stress errors if the contacts were normal springs deforming affinely:
//     Σ_b K_ab·Δε_b = relaxation·(σ_target,a − σ_aa)     for every controlled axis a,
// K the cell's stiffness estimate (PeriodicCell::stiffness), the strain of the other axes (their
// imposed rates) moved to the right-hand side. The axes are solved together because they are
// coupled: compressing x alone loads y and z (K_ab ≠ 0), and a diagonal servo on all three
// axes of an isotropic packing corrects 5/3 (a face-centred cubic lattice: 2) times too much.
// The rates are compressive (L_aa = −rate), each capped at ±max_rate. The affine estimate is
// stiffer than the packing, which relaxes non-affinely, so the servo under-corrects. A cell
// without contacts compresses its controlled axes at max_rate while below the targets.
#include <algorithm>
#include <array>
#include <cmath>

#include "dem/periodic_cell.hpp"

namespace grainlab::control {

/// Per-axis command of a periodic cell for the next step.
struct CellAxisCommand {
  bool stress_controlled = true;
  double target = 0;  ///< stress-controlled: target σ_aa [Pa], compression positive
  double rate = 0;    ///< strain-controlled: compressive strain rate −L_aa [1/s]
};

/// Compressive strain rates for the next step [1/s] (set L_aa = −rate_a).
inline Vec3 cell_servo_rates(const dem::PeriodicCell& c, const std::array<CellAxisCommand, 3>& cmd, double relaxation,
                             const Vec3& max_rate, double dt) {
  Vec3 rate;
  int idx[3], m = 0;
  for (int a = 0; a < 3; ++a) {
    if (cmd[a].stress_controlled) idx[m++] = a;
    else rate[a] = cmd[a].rate;
  }
  if (m == 0) return rate;
  if (c.contacts == 0) {
    for (int k = 0; k < m; ++k) {
      const int a = idx[k];
      rate[a] = c.contact_stress(a, a) < cmd[a].target ? max_rate[a] : 0.0;
    }
    return rate;
  }
  // K_sub·Δε_sub = relaxation·err_sub − K_(sub, imposed)·Δε_imposed; Gauss elimination with
  // partial pivoting on the (at most 3×3) block.
  double A[3][4] = {};
  for (int r = 0; r < m; ++r) {
    const int a = idx[r];
    double rhs = relaxation * (cmd[a].target - c.contact_stress(a, a));
    for (int b = 0; b < 3; ++b)
      if (!cmd[b].stress_controlled) rhs -= c.stiffness(a, b) * cmd[b].rate * dt;
    for (int k = 0; k < m; ++k) A[r][k] = c.stiffness(a, idx[k]);
    A[r][m] = rhs;
  }
  for (int col = 0; col < m; ++col) {
    int piv = col;
    for (int r = col + 1; r < m; ++r)
      if (std::abs(A[r][col]) > std::abs(A[piv][col])) piv = r;
    for (int k = 0; k <= m; ++k) std::swap(A[col][k], A[piv][k]);
    if (!(std::abs(A[col][col]) > 0)) {  // no stiffness along this axis (no contact has a component on it)
      const int a = idx[col];
      for (int k = 0; k <= m; ++k) A[col][k] = k == col ? 1.0 : 0.0;
      A[col][m] = (c.contact_stress(a, a) < cmd[a].target ? max_rate[a] : 0.0) * dt;
    }
    for (int r = 0; r < m; ++r) {
      if (r == col || A[r][col] == 0.0) continue;
      const double f = A[r][col] / A[col][col];
      for (int k = col; k <= m; ++k) A[r][k] -= f * A[col][k];
    }
  }
  for (int r = 0; r < m; ++r) {
    const int a = idx[r];
    rate[a] = std::clamp(A[r][m] / (A[r][r] * dt), -max_rate[a], max_rate[a]);
  }
  return rate;
}

/// Sets the cell's diagonal velocity gradient from compressive rates (off-diagonals zero).
inline void set_axial_rates(dem::PeriodicCell& c, const Vec3& rate) {
  c.velocity_gradient = Mat3{};
  for (int a = 0; a < 3; ++a) c.velocity_gradient(a, a) = -rate[a];
}

/// The cap on a cell axis's strain rate that matches a wall servo's cap on each wall's speed:
/// two walls at max_wall_speed shorten a box of length l at 2·max_wall_speed/l.
inline Vec3 cell_max_strain_rates(const dem::PeriodicCell& c, double max_wall_speed) {
  return {2.0 * max_wall_speed / c.width(0), 2.0 * max_wall_speed / c.width(1), 2.0 * max_wall_speed / c.width(2)};
}

}  // namespace grainlab::control
