#include "io/vtk_writer.hpp"

#include <array>

#include <fmt/core.h>

#include "core/output_dir.hpp"

namespace grainlab::io {
namespace {

void header(std::string& s, std::size_t points, std::size_t verts, std::size_t lines, std::size_t polys) {
  s += "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n";
  s += fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" NumberOfPolys=\"{}\">\n",
                   points, verts, lines, polys);
}
void footer(std::string& s) { s += "</Piece>\n</PolyData>\n</VTKFile>\n"; }

void vec_array(std::string& s, const char* name, const std::vector<Vec3>& v) {
  s += fmt::format("<DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"3\" format=\"ascii\">\n", name);
  for (const Vec3& a : v) s += fmt::format("{} {} {}\n", a.x, a.y, a.z);
  s += "</DataArray>\n";
}
void scalar_array(std::string& s, const char* name, const std::vector<double>& v) {
  s += fmt::format("<DataArray type=\"Float64\" Name=\"{}\" format=\"ascii\">\n", name);
  for (double a : v) s += fmt::format("{}\n", a);
  s += "</DataArray>\n";
}
void cells(std::string& s, const char* kind, const std::vector<std::size_t>& conn, const std::vector<std::size_t>& offsets) {
  s += fmt::format("<{}>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n", kind);
  for (std::size_t c : conn) s += fmt::format("{} ", c);
  s += "\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t o : offsets) s += fmt::format("{} ", o);
  s += fmt::format("\n</DataArray>\n</{}>\n", kind);
}

}  // namespace

std::string spheres_vtp(const dem::World& world) {
  const auto& p = world.particles();
  const std::size_t n = p.size();
  std::string s;
  header(s, n, n, 0, 0);
  s += "<PointData Scalars=\"radius\">\n";
  scalar_array(s, "radius", p.r);
  std::vector<double> id(n);
  for (std::size_t k = 0; k < n; ++k) id[k] = p.id[k];
  scalar_array(s, "id", id);
  vec_array(s, "velocity", p.v);
  vec_array(s, "force", p.f);
  s += "</PointData>\n<Points>\n";
  vec_array(s, "points", p.x);
  s += "</Points>\n";
  std::vector<std::size_t> conn(n), off(n);
  for (std::size_t k = 0; k < n; ++k) {
    conn[k] = k;
    off[k] = k + 1;
  }
  cells(s, "Verts", conn, off);
  footer(s);
  return s;
}

std::string walls_vtp(const dem::World& world) {
  const dem::WallBox& b = world.walls();
  std::vector<Vec3> pts;
  // Periodic: the cell's parallelepiped h·s, s ∈ {0, 1}³, each face with the force the contact
  // stress puts on it (±σ·n·A, the wall box's convention: the force the spheres exert outward).
  std::array<Vec3, 6> face_force{};
  if (world.periodic()) {
    const dem::PeriodicCell& c = world.cell();
    for (int k = 0; k < 8; ++k) pts.push_back(c.h * Vec3{double(k & 1), double((k >> 1) & 1), double((k >> 2) & 1)});
    for (int a = 0; a < 3; ++a) {
      const Vec3 area = cross(column(c.h, (a + 1) % 3), column(c.h, (a + 2) % 3));  // outward on the + face
      face_force[2 * a + 1] = c.contact_stress * area;
      face_force[2 * a] = -face_force[2 * a + 1];
    }
  } else {
    for (int k = 0; k < 8; ++k) pts.push_back({(k & 1) ? b.hi.x : b.lo.x, (k & 2) ? b.hi.y : b.lo.y, (k & 4) ? b.hi.z : b.lo.z});
    for (int fc = 0; fc < 6; ++fc) face_force[fc] = b.force[fc];
  }
  // Faces x−, x+, y−, y+, z−, z+ (corner index bits: x = 1, y = 2, z = 4).
  const std::size_t quads[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
  std::vector<std::size_t> conn, off;
  for (const auto& q : quads) {
    conn.insert(conn.end(), std::begin(q), std::end(q));
    off.push_back(conn.size());
  }
  std::string s;
  header(s, 8, 0, 0, 6);
  s += "<CellData>\n";
  std::vector<Vec3> f(face_force.begin(), face_force.end());
  vec_array(s, "force", f);
  std::vector<double> fn(6);
  for (int fc = 0; fc < 6; ++fc) fn[fc] = std::abs(face_force[fc][fc / 2]);
  scalar_array(s, "normal_force", fn);
  s += "</CellData>\n<Points>\n";
  vec_array(s, "points", pts);
  s += "</Points>\n";
  cells(s, "Polys", conn, off);
  footer(s);
  return s;
}

std::string contacts_vtp(const dem::World& world) {
  std::vector<Vec3> pts, force;
  std::vector<double> fn;
  const auto& p = world.particles();
  world.for_each_contact([&](const dem::ContactView& c) {
    if (c.is_wall) return;
    pts.push_back(p.x[c.a]);
    pts.push_back(p.x[c.a] + c.branch);  // the image in contact (across a face of a periodic cell)
    force.push_back(c.force);
    fn.push_back(dot(c.force, c.normal));
  });
  std::vector<std::size_t> conn(pts.size()), off(fn.size());
  for (std::size_t k = 0; k < conn.size(); ++k) conn[k] = k;
  for (std::size_t k = 0; k < off.size(); ++k) off[k] = 2 * (k + 1);
  std::string s;
  header(s, pts.size(), 0, fn.size(), 0);
  s += "<CellData Scalars=\"normal_force\">\n";
  scalar_array(s, "normal_force", fn);
  vec_array(s, "force", force);
  s += "</CellData>\n<Points>\n";
  vec_array(s, "points", pts);
  s += "</Points>\n";
  cells(s, "Lines", conn, off);
  footer(s);
  return s;
}

Expected<SnapshotFiles> write_snapshot(const dem::World& world, const std::filesystem::path& dir,
                                       const std::string& stem, bool contacts) {
  SnapshotFiles out;
  out.files = {stem + "_spheres.vtp", stem + "_walls.vtp"};
  if (contacts) out.files.push_back(stem + "_contacts.vtp");
  if (auto d = prepare_output_dir(dir, out.files); !d) return d.error();
  if (auto r = write_text_file_atomic(dir / out.files[0], spheres_vtp(world)); !r) return r.error();
  if (auto r = write_text_file_atomic(dir / out.files[1], walls_vtp(world)); !r) return r.error();
  if (contacts)
    if (auto r = write_text_file_atomic(dir / out.files[2], contacts_vtp(world)); !r) return r.error();
  return out;
}

Expected<void> write_pvd(const std::filesystem::path& path, const std::vector<std::pair<double, std::string>>& entries) {
  std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& [t, f] : entries) s += fmt::format("<DataSet timestep=\"{}\" part=\"0\" file=\"{}\"/>\n", t, f);
  s += "</Collection>\n</VTKFile>\n";
  return write_text_file_atomic(path, s);
}

}  // namespace grainlab::io
