// vtk.cpp - ParaView's formats (outputs.h): VTK XML PolyData (.vtp) with the arrays raw in an
// appended block, and the .pvd time-series index.
#include "fluid/atomic_file.h"
#include "fluid/outputs.h"
#include "little_endian.h"

#include <charconv>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace fluid {
namespace {

static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559, "VTK Float32 is IEEE-754 binary32");

std::string number(double v) {
  char buf[64];
  return {buf, std::to_chars(buf, buf + sizeof buf, v).ptr};
}

using le::append32;
void append_f32(std::string& out, double v) { le::append_f32(out, static_cast<float>(v)); }

// One array of the appended block: its XML element (with its offset into the block) and its bytes.
struct Array {
  std::string type, name;
  int components = 1;
  std::string bytes;
};

// <DataArray .../> elements for `arrays`, each at its offset in the appended block.
class Appended {
 public:
  std::string element(const Array& a) {
    std::string e = "<DataArray type=\"" + a.type + "\" Name=\"" + a.name + "\"";
    if (a.components != 1) e += " NumberOfComponents=\"" + std::to_string(a.components) + "\"";
    e += " format=\"appended\" offset=\"" + std::to_string(offset_) + "\"/>\n";
    offset_ += 8 + a.bytes.size();
    return e;
  }

 private:
  std::uint64_t offset_ = 0;
};

// The end of a piece after its point data: the points, then its cells (`kind`: Verts or Polys)
// as connectivity and offsets, each element in its own statement so that the appended offsets
// follow the order of the blocks.
std::string points_and_cells(Appended& ap, const Array& points, const char* kind, const Array& conn,
                             const Array& offsets) {
  std::string xml = "      </PointData>\n      <Points>\n        ";
  xml += ap.element(points);
  xml += std::string("      </Points>\n      <") + kind + ">\n        ";
  xml += ap.element(conn);
  xml += "        ";
  xml += ap.element(offsets);
  xml += std::string("      </") + kind + ">\n    </Piece>\n  </PolyData>\n";
  return xml;
}

std::string xml_head(double time) {
  return "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
         "  <PolyData>\n"
         "    <FieldData>\n"
         "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">" +
         number(time) +
         "</DataArray>\n"
         "    </FieldData>\n";
}

// Writes the XML (naming each array's offset), then the appended block, the arrays in `order`.
void write_vtp(const std::string& path, const std::string& xml, const std::vector<const Array*>& order) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << xml << "  <AppendedData encoding=\"raw\">\n   _";
    for (const Array* a : order) {
      std::string size;
      le::append64(size, a->bytes.size());
      out.write(size.data(), 8);
      out.write(a->bytes.data(), static_cast<std::streamsize>(a->bytes.size()));
    }
    out << "\n  </AppendedData>\n</VTKFile>\n";
  });
}

void check_int32(const std::string& path, std::size_t n) {
  if (n > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw std::invalid_argument(path + ": " + std::to_string(n) + " indices exceed VTK's Int32");
}

}  // namespace

void write_vtp_particles(const std::string& path, const Snapshot& s, double time) {
  const std::size_t n = s.particles.size();
  const bool has_density = !s.density.empty(), has_pressure = !s.pressure.empty();
  if ((has_density && s.density.size() != n) || (has_pressure && s.pressure.size() != n))
    throw std::invalid_argument("write_vtp_particles " + path + ": density/pressure arrays do not match the " +
                                std::to_string(n) + " particles");
  check_int32(path, n);
  Array points{"Float32", "Points", 3, {}}, velocity{"Float32", "velocity", 3, {}},
      density{"Float32", "density", 1, {}}, pressure{"Float32", "pressure", 1, {}}, id{"UInt32", "id", 1, {}},
      conn{"Int32", "connectivity", 1, {}}, offsets{"Int32", "offsets", 1, {}};
  points.bytes.reserve(12 * n), velocity.bytes.reserve(12 * n);
  for (Array* a : {&density, &pressure, &id, &conn, &offsets}) a->bytes.reserve(4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Particle& p = s.particles[i];
    for (int c = 0; c < 3; ++c) append_f32(points.bytes, p.position[c]), append_f32(velocity.bytes, p.velocity[c]);
    append_f32(density.bytes, has_density ? s.density[i] : 0.0);
    append_f32(pressure.bytes, has_pressure ? s.pressure[i] : 0.0);
    append32(id.bytes, p.id);
    append32(conn.bytes, static_cast<std::uint32_t>(i));
    append32(offsets.bytes, static_cast<std::uint32_t>(i + 1));
  }
  // (each element in its own statement: the offsets follow the order of the blocks)
  Appended ap;
  const std::string ns = std::to_string(n);
  std::string xml = xml_head(time) + "    <Piece NumberOfPoints=\"" + ns + "\" NumberOfVerts=\"" + ns +
                    "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
                    "      <PointData Scalars=\"density\" Vectors=\"velocity\">\n";
  for (const Array* a : {&velocity, &density, &pressure, &id}) xml += "        " + ap.element(*a);
  xml += points_and_cells(ap, points, "Verts", conn, offsets);
  write_vtp(path, xml, {&velocity, &density, &pressure, &id, &points, &conn, &offsets});
}

void write_vtp_surface(const std::string& path, const SurfaceMesh& m, double time) {
  if (m.normals.size() != m.positions.size())
    throw std::invalid_argument("write_vtp_surface " + path + ": " + std::to_string(m.normals.size()) +
                                " normals for " + std::to_string(m.positions.size()) + " vertices");
  const std::size_t nv = m.positions.size(), nt = m.triangles.size();
  check_int32(path, 3 * nt);
  Array points{"Float32", "Points", 3, {}}, normals{"Float32", "Normals", 3, {}}, conn{"Int32", "connectivity", 1, {}},
      offsets{"Int32", "offsets", 1, {}};
  points.bytes.reserve(12 * nv), normals.bytes.reserve(12 * nv), conn.bytes.reserve(12 * nt),
      offsets.bytes.reserve(4 * nt);
  for (std::size_t i = 0; i < nv; ++i)
    for (int c = 0; c < 3; ++c) append_f32(points.bytes, m.positions[i][c]), append_f32(normals.bytes, m.normals[i][c]);
  for (std::size_t t = 0; t < nt; ++t) {
    for (int c = 0; c < 3; ++c) {
      if (m.triangles[t][c] >= nv)
        throw std::invalid_argument("write_vtp_surface " + path + ": a triangle refers to vertex " +
                                    std::to_string(m.triangles[t][c]) + " of " + std::to_string(nv));
      append32(conn.bytes, m.triangles[t][c]);
    }
    append32(offsets.bytes, static_cast<std::uint32_t>(3 * (t + 1)));
  }
  Appended ap;
  std::string xml = xml_head(time) + "    <Piece NumberOfPoints=\"" + std::to_string(nv) +
                    "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"" +
                    std::to_string(nt) + "\">\n      <PointData Normals=\"Normals\">\n        ";
  xml += ap.element(normals);
  xml += points_and_cells(ap, points, "Polys", conn, offsets);
  write_vtp(path, xml, {&normals, &points, &conn, &offsets});
}

void write_pvd(const std::string& path, const std::vector<PvdEntry>& entries) {
  std::string xml =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const PvdEntry& e : entries) {
    for (char c : e.file)
      if (c == '"' || c == '<' || c == '>' || c == '&')
        throw std::invalid_argument("write_pvd " + path + ": file name '" + e.file + "' needs XML escaping");
    xml += "    <DataSet timestep=\"" + number(e.time) + "\" group=\"\" part=\"0\" file=\"" + e.file + "\"/>\n";
  }
  xml += "  </Collection>\n</VTKFile>\n";
  write_file_atomically(path, xml);
}

}  // namespace fluid
