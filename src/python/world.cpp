// The engine at the level a researcher scripts: grainlab.World (dem::World) built from a
// specimen, a checkpoint or a text packing; step(n) with the GIL released; the measures; the
// spheres' state as NumPy copies; the walls and a stress servo on them (control::StressServo).
#include <fmt/core.h>

#include "control/stress_servo.hpp"
#include "dem/world.hpp"
#include "packing/text_packing.hpp"
#include "python/common.hpp"
#include "schema/material.hpp"

namespace grainlab::python {
namespace {

namespace fs = std::filesystem;
using WorldPtr = std::shared_ptr<dem::World>;

// Per-sphere arrays are copies in the spheres' original order (ParticleStore::id), not views of
// the engine's storage: the engine re-sorts its slots along a space-filling curve at every
// resort_every-th neighbour rebuild, so a view would silently change which row is which sphere.
py::array_t<double> by_id(const dem::World& w, const std::vector<Vec3>& v) {
  const auto& ids = w.particles().id;
  std::vector<Vec3> out(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) out[ids[k]] = v[k];
  return array_of(out);
}
py::array_t<double> by_id(const dem::World& w, const std::vector<double>& v) {
  const auto& ids = w.particles().id;
  std::vector<double> out(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) out[ids[k]] = v[k];
  return array_of(out);
}

py::dict measures(const dem::World& w) {
  const dem::Measures m = w.measure();
  py::dict d;
  d["unbalanced_max_ratio"] = m.unbalanced_max_ratio;
  d["unbalanced_mean_ratio"] = m.unbalanced_mean_ratio;
  d["mean_contact_force_N"] = m.mean_contact_force;
  d["coordination"] = m.coordination;
  d["coordination_no_rattlers"] = m.coordination_no_rattlers;
  d["rattlers"] = m.rattlers;
  d["contacts"] = m.contacts;
  d["wall_contacts"] = m.wall_contacts;
  d["sliding_fraction"] = m.sliding_fraction;
  d["love_weber_stress_Pa"] = array_of(m.love_weber_stress);
  d["kinetic_stress_Pa"] = array_of(m.kinetic_stress);
  d["wall_stress_Pa"] = array_of(m.wall_stress);
  d["boundary_stress_Pa"] = array_of(m.boundary_stress);
  d["kinetic_translational_J"] = m.kinetic_translational;
  d["kinetic_rotational_J"] = m.kinetic_rotational;
  d["elastic_energy_J"] = m.elastic_energy;
  d["solid_volume_m3"] = m.solid_volume;
  d["volume_m3"] = m.box_volume;
  d["void_ratio"] = m.void_ratio;
  return d;
}

// step(n) in chunks, so that Ctrl-C (the stop flag) is seen between two steps: the World is
// then in a consistent state, `done` steps further on.
constexpr std::uint64_t step_chunk = 1000;

void step(dem::World& w, std::uint64_t n) {
  auto r = run_interruptible([&](const std::atomic<bool>* stop) -> Expected<void> {
    for (std::uint64_t done = 0; done < n && !stop->load();) {
      const std::uint64_t k = std::min(step_chunk, n - done);
      if (auto s = w.step(k); !s) return s;
      done += k;
    }
    return {};
  });
  take(std::move(r));
}

dem::Face face_of(const std::string& name) {
  static const char* names[] = {"x-", "x+", "y-", "y+", "z-", "z+"};
  for (int f = 0; f < dem::face_count; ++f)
    if (name == names[f]) return static_cast<dem::Face>(f);
  throw Error(fmt::format("face: expected one of x-, x+, y-, y+, z-, z+, got '{}'", name));
}

void set_servo(dem::World& w, const std::vector<std::optional<double>>& stress, double relaxation,
               double max_wall_speed, double integral_steps) {
  if (stress.size() != 3) throw Error(fmt::format("stress_Pa: expected 3 values (x, y, z; None = not servoed), got {}",
                                                  stress.size()));
  std::array<control::AxisControl, 3> axes{};
  for (int a = 0; a < 3; ++a) {
    axes[a].stress_controlled = stress[a].has_value();
    if (stress[a]) {
      if (!(*stress[a] > 0)) throw Error(fmt::format("stress_Pa[{}]: expected a stress > 0 [Pa], got {}", a, *stress[a]));
      axes[a].target = *stress[a];
    }
  }
  if (!(relaxation > 0 && relaxation <= 1)) throw Error(fmt::format("relaxation: expected a number in (0, 1], got {}", relaxation));
  if (!(max_wall_speed > 0)) throw Error(fmt::format("max_wall_speed_m_per_s: expected a number > 0, got {}", max_wall_speed));
  auto servo = std::make_shared<control::StressServo>(axes, control::ServoGains{relaxation, max_wall_speed, integral_steps});
  // The World's only end-of-step hook while it is set (what control::consolidate does too).
  w.clear_hooks();
  w.add_end_of_step_hook([servo](dem::World& world) { servo->apply(world); });
}

WorldPtr from_packing(const py::object& path, const py::object& material, int threads, double max_overlap) {
  packing::PackingChecks checks;
  checks.max_overlap = max_overlap;
  auto p = take(packing::read_text_packing(as_path(path), checks));
  // The material's keys are a study's [materials.NAME] / prepare's [material] (schema/material).
  py::dict wrapped;
  if (!material.is_none()) wrapped["material"] = material;
  config::Config c = config_from(wrapped, {}, "dict");
  const auto mat = take(schema::read_material(c, "material"));
  take(c.check_unknown());
  dem::WorldDef def;
  schema::apply_material(mat, def);
  def.threads = checked_threads("threads", threads, 1);
  std::vector<dem::SphereInit> spheres(p.radii.size());
  for (std::size_t i = 0; i < spheres.size(); ++i) spheres[i] = {p.centres[i], p.radii[i], mat.density_kg_per_m3, {}, {}};
  return std::make_shared<dem::World>(take(dem::World::create(def, spheres, p.box)));
}

}  // namespace

void bind_world(py::module_& m) {
  py::class_<dem::World, WorldPtr>(m, "World", R"(The DEM engine: spheres in six rigid walls (or a periodic cell).

Build one from a specimen (Specimen.world, a copy of nothing: the specimen's own World),
World.load(checkpoint) or World.from_packing(file, material). SI units throughout; stresses
compression positive. Per-sphere arrays (positions, velocities, radii, ...) are COPIES in the
spheres' original order (the engine re-sorts its storage, so views would change meaning); writing
to them changes nothing in the World.)")
      .def_static("load", [](const py::object& path) {
        return std::make_shared<dem::World>(take(dem::World::load_checkpoint(as_path(path))));
      }, py::arg("path"), "A World from a checkpoint (specimen.ckpt, shear-a.ckpt, World.save_checkpoint).")
      .def_static("from_packing", &from_packing, py::arg("path"), py::arg("material") = py::none(),
                  py::arg("threads") = 1, py::arg("max_overlap") = 0.05,
                  "A World from an 'x y z r' packing [m] in its box, with a material dict of a study's "
                  "[materials.NAME] keys (density_kg_per_m3, kn_N_per_m, ks_N_per_m, mu, mu_wall, damping, ...; "
                  "default: the study's glass). Not consolidated: servo it (set_servo) and step.")
      .def("step", &step, py::arg("n") = 1,
           "Advances n steps of time_step seconds, with the GIL released (the World's own threads: `threads`). "
           "Ctrl-C stops it between two steps and raises KeyboardInterrupt. grainlab.Error if the state "
           "becomes non-finite.")
      .def("measure", &measures,
           "The measures (dem::Measures) as a dict: unbalanced_max_ratio [-], coordination Z [-], "
           "coordination_no_rattlers, contacts, sliding_fraction, love_weber_stress_Pa (3x3), kinetic_stress_Pa "
           "(3x3), wall_stress_Pa (3,), boundary_stress_Pa (3,: what a servo controls), void_ratio [-], "
           "volume_m3, solid_volume_m3, energies [J]. Costs one pass over the contacts.")
      .def("boundary_stress", [](const dem::World& w) { return array_of(control::boundary_stress(w)); },
           "Normal stress on each axis from the last step [Pa], compression positive (cheap: no contact pass).")
      .def("boundary_lengths", [](const dem::World& w) {
        return array_of(Vec3{control::boundary_length(w, 0), control::boundary_length(w, 1), control::boundary_length(w, 2)});
      }, "The specimen's lengths along x, y, z [m] (wall box edges or cell widths).")
      .def_property_readonly("positions", [](const dem::World& w) { return by_id(w, w.particles().x); },
                             "Sphere centres [m], (N, 3) copy in original order.")
      .def_property_readonly("velocities", [](const dem::World& w) { return by_id(w, w.particles().v); },
                             "Sphere velocities at the half step t - dt/2 [m/s], (N, 3) copy.")
      .def_property_readonly("angular_velocities", [](const dem::World& w) { return by_id(w, w.particles().w); },
                             "Angular velocities at t - dt/2 [rad/s], (N, 3) copy.")
      .def_property_readonly("forces", [](const dem::World& w) { return by_id(w, w.particles().f); },
                             "Total force on each sphere at the last step [N], (N, 3) copy.")
      .def_property_readonly("radii", [](const dem::World& w) { return by_id(w, w.particles().r); },
                             "Sphere radii [m], (N,) copy.")
      .def("__len__", [](const dem::World& w) { return w.particles().size(); })
      .def_property_readonly("time_step", &dem::World::time_step, "dt [s].")
      .def_property_readonly("time", &dem::World::time, "Simulated time [s].")
      .def_property_readonly("step_count", &dem::World::step_count)
      .def_property_readonly("volume", &dem::World::volume, "Box or cell volume [m^3].")
      .def_property_readonly("periodic", &dem::World::periodic)
      .def_property("threads", [](const dem::World& w) { return w.def().threads; },
                    [](dem::World& w, int t) {
                      w.set_threads(checked_threads("threads", t, 1));
                    }, "OpenMP threads of step() (results are bit-identical at any count).")
      .def("state_hash", &dem::World::state_hash, "64-bit hash of the whole dynamic state (bit-identity checks).")
      .def_property_readonly("walls", [](const dem::World& w) {
        py::dict d;
        d["lo_m"] = array_of(w.walls().lo);
        d["hi_m"] = array_of(w.walls().hi);
        std::vector<double> v(w.walls().velocity.begin(), w.walls().velocity.end());
        d["velocity_m_per_s"] = array_of(v);
        std::vector<double> c(w.walls().contacts.begin(), w.walls().contacts.end());
        d["contacts"] = array_of(c);
        return d;
      }, "The walls (copies): lo_m, hi_m (3,) face positions; velocity_m_per_s (6,) each face's velocity along "
         "+axis in the order x-, x+, y-, y+, z-, z+; contacts (6,).")
      .def("set_wall_velocity", [](dem::World& w, const std::string& face, double v) {
        w.walls().velocity[static_cast<int>(face_of(face))] = v;
      }, py::arg("face"), py::arg("velocity_m_per_s"),
         "Sets one face's velocity along +axis [m/s] ('x-', 'x+', 'y-', 'y+', 'z-', 'z+'): "
         "compression of z at speed v is set_wall_velocity('z-', v/2), set_wall_velocity('z+', -v/2).")
      .def("set_servo", &set_servo, py::arg("stress_Pa"), py::arg("relaxation") = 0.5,
           py::arg("max_wall_speed_m_per_s") = 0.5, py::arg("integral_steps") = 0.0,
           "Servo targets: stress_Pa = (sx, sy, sz) [Pa], None for an axis left under strain control (its walls "
           "keep the velocity you set). Installs control::StressServo (the consolidation's and the shear's servo) "
           "as the World's end-of-step hook, replacing any other.")
      .def("clear_servo", [](dem::World& w) { w.clear_hooks(); }, "Removes the servo (the walls keep their velocities).")
      .def("hold", [](dem::World& w) { control::hold_boundary(w); }, "Stops the walls (velocities 0).")
      .def("save_checkpoint", [](const dem::World& w, const py::object& path) {
        const fs::path p = as_path(path);
        if (fs::exists(p)) throw Error(fmt::format("'{}' already exists: grainlab never overwrites results", p.string()));
        take(w.save_checkpoint(p));
      }, py::arg("path"), "Saves the full state (restoring it continues bit-identically); never overwrites.")
      .def("export_packing", [](const dem::World& w, const py::object& path) {
        take(packing::write_text_packing(w, as_path(path)));
      }, py::arg("path"), "Writes the spheres as 'x y z r' lines [m] with a '# box' line; never overwrites.");
}

}  // namespace grainlab::python
