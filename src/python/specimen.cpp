// Specimens: grainlab.prepare (study::prepare_and_save, the code of `grainlab prepare`: a
// grading and a state, e0 or relative_density, built, consolidated and saved), Specimen.load /
// save, and the "x y z r" text packings (packing/text_packing.hpp).
#include <fstream>
#include <sstream>

#include <fmt/core.h>

#include "core/output_dir.hpp"
#include "packing/specimen.hpp"
#include "packing/text_packing.hpp"
#include "python/common.hpp"
#include "study/prepare.hpp"

namespace grainlab::python {
namespace {

namespace fs = std::filesystem;

/// A saved (or just prepared) specimen: its World, its record (specimen.json) and folder.
struct Specimen {
  std::shared_ptr<packing::Specimen> spec;
  nlohmann::json record;
  fs::path dir;
};

Specimen prepare(const py::object& source, const py::object& output_dir, const std::vector<std::string>& overrides,
                 const py::object& cache, const py::object& progress) {
  fs::path file;
  config::Config cfg = config_from(source, overrides, "dict", &file);
  // A dict has no file: the specimen's default name is "dict" and a sieve file is relative to
  // the working directory.
  auto loaded = take(study::read_prepare_config(cfg, file.empty() ? fs::path("dict") : file, 1, max_threads()));
  const fs::path dir = as_path(output_dir);
  take(prepare_output_dir(dir, study::prepare_files()));  // refused if it holds them, as the CLI
  const fs::path cache_dir = cache.is_none() ? dir / "cache" : as_path(cache);
  auto sink = progress_sink(progress);
  const std::string command_line =
      fmt::format("python: grainlab.prepare({}, output_dir={})", file.empty() ? "dict" : file.string(), dir.string());
  // The preparation has no stop flag (packing::prepare_specimen runs to its end), so Ctrl-C is
  // raised when it returns; the folder then holds a complete specimen.
  auto r = run_interruptible([&](const std::atomic<bool>*) {
    return study::prepare_and_save(loaded, cfg, dir, cache_dir, command_line, sink);
  });
  auto p = take(std::move(r));
  return Specimen{std::make_shared<packing::Specimen>(std::move(p.specimen)), std::move(p.record), dir};
}

Specimen load(const py::object& path) {
  const fs::path dir = as_path(path);
  auto s = take(packing::load_specimen(dir));
  nlohmann::json record;
  std::ifstream in(dir / "specimen.json");
  std::stringstream text;
  text << in.rdbuf();
  record = nlohmann::json::parse(text.str(), nullptr, false);  // read already by load_specimen
  return Specimen{std::make_shared<packing::Specimen>(std::move(s)), std::move(record), dir};
}

void save(Specimen& s, const py::object& path) {
  const fs::path dir = as_path(path);
  take(prepare_output_dir(dir, {"specimen.ckpt", "specimen.json"}));  // never overwrites
  take(packing::save_specimen(*s.spec, dir));
  s.dir = dir;
}

py::dict read_packing(const py::object& path, double max_overlap) {
  packing::PackingChecks checks;
  checks.max_overlap = max_overlap;
  auto p = take(packing::read_text_packing(as_path(path), checks));
  py::dict d;
  d["centres_m"] = array_of(p.centres);
  d["radii_m"] = array_of(p.radii);
  d["box_lo_m"] = array_of(p.box.lo);
  d["box_hi_m"] = array_of(p.box.hi);
  return d;
}

}  // namespace

void bind_specimen(py::module_& m) {
  py::class_<Specimen>(m, "Specimen", "A specimen: its World (consolidated at p0'), its record and folder.")
      .def_property_readonly(
          "world", [](const Specimen& s) { return std::shared_ptr<dem::World>(s.spec, &s.spec->world); },
          "The specimen's World (the same object each time: stepping it changes the specimen).")
      .def_property_readonly("record", [](const Specimen& s) { return to_python(s.record); },
                             "specimen.json as a dict: facts (e0, Z, grading realised, box [mm], stresses [Pa]), "
                             "state (e0, D_r and the index void ratios used), rest check, numerics, provenance.")
      .def_property_readonly("facts", [](const Specimen& s) { return to_python(packing::facts_json(s.spec->facts)); },
                             "The preparation's facts (packing::facts_json): e0, e0_target, Z, box, ... (SI, "
                             "lengths in m unless a key says _mm).")
      .def_readonly("dir", &Specimen::dir, "The folder it was prepared into or loaded from.")
      .def_static("load", &load, py::arg("dir"),
                  "A specimen saved by grainlab prepare (or Specimen.save): DIR/specimen.ckpt and specimen.json.")
      .def("save", &save, py::arg("dir"),
           "Writes DIR/specimen.ckpt (the World with its contact history) and DIR/specimen.json (facts); "
           "refuses a folder that holds a specimen.")
      .def("export_packing", [](const Specimen& s, const py::object& path) {
        take(packing::write_text_packing(s.spec->world, as_path(path)));
      }, py::arg("path"), "Writes the spheres as 'x y z r' lines [m] with a '# box' line; never overwrites.");

  m.def("prepare", &prepare, py::arg("config"), py::arg("output_dir"),
        py::arg("overrides") = std::vector<std::string>{}, py::arg("cache") = py::none(), py::arg("progress") = true,
        R"(Builds a specimen as `grainlab prepare CONFIG -o output_dir` does and returns it.

config: a prepare file (TOML) or a dict with its keys (docs/specimens.md): [specimen] (name,
spheres, seed, e0 or relative_density, method "friction"|"study", box_mm, p0_kPa, ...),
[grading] (family, d50_mm, cu; or file, or d_mm + passing_percent), [material] (density_kg_per_m3,
kn_N_per_m, ks_N_per_m, mu, mu_wall, damping, ...), [numerics] threads, [preparation],
[consolidation], [index]. A relative_density target measures (or reads from `cache`, default
output_dir/cache) the grading's index void ratios at this sphere count. A state parameter ψ
needs the grading's critical state line: use a Study with [csl] (the reader says so).
Writes specimen.ckpt, specimen.json, config.resolved.toml and packing.txt into output_dir
(refused if it holds them). The GIL is released; the preparation cannot be stopped half-way, so
Ctrl-C takes effect when it ends. Errors: grainlab.Error with the CLI's message.)");
  m.def("read_packing", &read_packing, py::arg("path"), py::arg("max_overlap") = 0.05,
        "Reads an 'x y z r' text packing [m] with the CLI's checks (overlaps at most max_overlap of the smaller "
        "radius): {'centres_m': (N, 3), 'radii_m': (N,), 'box_lo_m': (3,), 'box_hi_m': (3,)} (copies).");
}

}  // namespace grainlab::python
