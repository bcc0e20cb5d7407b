#include "control/stress_servo.hpp"

#include <algorithm>
#include <cmath>

#include "control/cell_servo.hpp"
#include "control/wall_servo.hpp"

namespace grainlab::control {

using namespace grainlab::dem;  // the engine types this module drives

Vec3 boundary_stress(const World& w) {
  Vec3 s;
  for (int a = 0; a < 3; ++a) s[a] = w.periodic() ? w.cell().contact_stress(a, a) : w.walls().normal_stress(a);
  return s;
}

double boundary_length(const World& w, int axis) {
  return w.periodic() ? w.cell().width(axis) : w.walls().length(axis);
}

void hold_boundary(World& w) {
  if (w.periodic()) w.cell().velocity_gradient = Mat3{};
  else w.walls().velocity = {};
}

void StressServo::apply(World& w) {
  const double dt = w.time_step();
  const ServoGains& g = gains_;
  if (!w.periodic()) {
    // Each face of a stress-controlled axis: the face law (servo_inward_speed) plus the
    // integral part, capped at max_wall_speed.
    WallBox& b = w.walls();
    for (int fc = 0; fc < face_count; ++fc) {
      const Face f = static_cast<Face>(fc);
      const AxisControl& ax = axes_[axis_of(f)];
      if (!ax.stress_controlled) continue;
      // What one step sees of one of the face's contacts at their mean force (the linear law:
      // k_n; Hertz: its tangent stiffness at that load, for a sphere of the mean radius and
      // mass; plus the normal dashpot over Δt, which answers the wall's speed at once).
      const double f_mean = b.contacts[fc] > 0 ? std::abs(b.force[fc][axis_of(f)]) / b.contacts[fc] : 0.0;
      double kn = one_step_stiffness_at_force(w.def().wall_law, f_mean, w.mean_radius(), w.mean_mass(), dt);
      if (!(kn > 0)) kn = 1e-300;  // touching at no load (Hertz: zero stiffness): move at the cap
      const double vp = servo_inward_speed(b, f, ax.target, g.relaxation, g.max_wall_speed, kn, dt);
      if (g.integral_steps > 0)
        integral_[fc] = std::clamp(integral_[fc] + vp / g.integral_steps, -g.max_wall_speed, g.max_wall_speed);
      const double inward = std::clamp(vp + integral_[fc], -g.max_wall_speed, g.max_wall_speed);
      b.velocity[fc] = is_plus(f) ? -inward : inward;
    }
    return;
  }
  PeriodicCell& c = w.cell();
  const Vec3 cap = cell_max_strain_rates(c, g.max_wall_speed);
  std::array<CellAxisCommand, 3> cmd;
  for (int a = 0; a < 3; ++a) cmd[a] = {axes_[a].stress_controlled, axes_[a].target, axes_[a].rate};
  Vec3 rate = cell_servo_rates(c, cmd, g.relaxation, cap, dt);
  for (int a = 0; a < 3; ++a) {
    if (!axes_[a].stress_controlled) continue;
    if (g.integral_steps > 0) integral_[a] = std::clamp(integral_[a] + rate[a] / g.integral_steps, -cap[a], cap[a]);
    rate[a] = std::clamp(rate[a] + integral_[a], -cap[a], cap[a]);
  }
  set_axial_rates(c, rate);
}

double StressServo::max_relative_error(const World& w) const {
  const Vec3 s = boundary_stress(w);
  double e = 0;
  for (int a = 0; a < 3; ++a)
    if (axes_[a].stress_controlled && axes_[a].target > 0)
      e = std::max(e, std::abs(s[a] - axes_[a].target) / axes_[a].target);
  return e;
}

}  // namespace grainlab::control
