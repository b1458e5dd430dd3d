// compare.cpp - `fluidsim compare SCENE REF GOT`: are two runs of one scene (on two backends) the
// same simulation? Output by output, from what `fluidsim run` wrote: the step and time, the
// particle count, the kinetic energy, the centre of mass, the bounding box, the mean density and
// the surface's triangle count. The bounds are those of the cross-backend tests (test_vulkan.cpp):
// kinetic energy within 1%, centre of mass within 1e-4 m, the bounding box within h / 4; mean
// density within 0.1% and the surface's triangles within 2%. Exit 0 when every output agrees,
// 5 when one does not (the table says which), 4 when the runs cannot be compared.
#include "exit_codes.h"
#include "scene_arg.h"
#include "fluid/outputs.h"

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fluid {

namespace {

namespace fs = std::filesystem;

struct RunOutputs {
  std::string dir;
  std::vector<std::vector<double>> stats;  // stats.csv rows, as numbers
  std::vector<std::string> columns;
};

RunOutputs read_run(const std::string& dir) {
  RunOutputs r;
  r.dir = dir;
  const fs::path csv = fs::path(dir) / "stats.csv";
  std::ifstream in(csv);
  if (!in) throw std::runtime_error("cannot compare: " + csv.string() + " is missing (not a fluidsim run folder?)");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error("cannot compare: " + csv.string() + " is empty");
  std::stringstream header(line);
  for (std::string c; std::getline(header, c, ',');) r.columns.push_back(c);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> row;
    std::stringstream ss(line);
    // (dt_bound names the step's bound: held as 0, not compared)
    for (std::string c; std::getline(ss, c, ',');)
      row.push_back(row.size() < r.columns.size() && r.columns[row.size()] == "dt_bound" ? 0.0 : std::stod(c));
    if (row.size() != r.columns.size())
      throw std::runtime_error("cannot compare: " + csv.string() + " has a row of " + std::to_string(row.size()) +
                               " fields, its header " + std::to_string(r.columns.size()));
    r.stats.push_back(std::move(row));
  }
  return r;
}

double column(const RunOutputs& r, std::size_t row, const std::string& name) {
  const auto it = std::find(r.columns.begin(), r.columns.end(), name);
  if (it == r.columns.end()) throw std::runtime_error("cannot compare: " + r.dir + "/stats.csv has no column " + name);
  return r.stats[row][static_cast<std::size_t>(it - r.columns.begin())];
}

struct Moments {
  std::size_t n = 0;
  glm::dvec3 com{0.0};
  double mean_density = 0.0;
};

Moments moments(const Snapshot& s) {
  Moments m;
  m.n = s.particles.size();
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    m.com += s.particles[i].position;
    if (i < s.density.size()) m.mean_density += s.density[i];
  }
  if (m.n) m.com /= double(m.n), m.mean_density /= double(m.n);
  return m;
}

// Triangles of an OBJ written by write_obj: its "f" lines; -1 without the file.
long long obj_triangles(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return -1;
  long long n = 0;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("f ", 0) == 0) ++n;
  return n;
}

// A string field of the run's summary.json (write_summary_json); "?" when it cannot be read.
std::string summary_field(const std::string& dir, const std::string& key) {
  std::ifstream in(fs::path(dir) / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : "?";
}

}  // namespace

int compare_command(const std::string& scene_path, const std::string& ref_dir, const std::string& got_dir) {
  return with_exit_codes([&] {
    const Scene scene = load_scene_arg(scene_path);
    const RunOutputs ref = read_run(ref_dir), got = read_run(got_dir);
    const std::string ref_name = summary_field(ref_dir, "backend"), got_name = summary_field(got_dir, "backend");
    for (const std::string& dir : {ref_dir, got_dir}) {
      const std::string run_scene = summary_field(dir, "scene");
      if (run_scene != "?" && run_scene != scene.name)
        throw std::runtime_error("cannot compare: " + dir + " is a run of scene '" + run_scene + "', not of " +
                                 scene_path + " ('" + scene.name + "'); compare two runs of the same scene");
    }
    if (ref.stats.size() != got.stats.size())
      throw std::runtime_error("cannot compare: " + ref_dir + " has " + std::to_string(ref.stats.size()) +
                               " outputs, " + got_dir + " " + std::to_string(got.stats.size()) +
                               " (the same scene and --steps/--time?)");
    if (ref.stats.empty()) throw std::runtime_error("cannot compare: the runs wrote no output");
    std::printf("%s (%s) against %s (%s)\n\n", got_dir.c_str(), got_name.c_str(), ref_dir.c_str(), ref_name.c_str());
    std::printf(
        "| output | step | time s | particles | kinetic J | rel. diff | com diff m | box diff m | density rel. diff | "
        "triangles | rel. diff |\n");
    std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    const double box_bound = 0.25 * scene.h();
    int failures = 0;
    std::vector<std::size_t> what_differs;  // the outputs that differ
    bool bad_ke = false, bad_box = false, bad_n = false, bad_com = false, bad_rho = false, bad_tri = false;
    double worst_ke = 0.0, worst_com = 0.0, worst_box = 0.0, worst_rho = 0.0, worst_tri = 0.0;
    for (std::size_t i = 0; i < ref.stats.size(); ++i) {
      const double step_a = column(ref, i, "step"), step_b = column(got, i, "step");
      const double t_a = column(ref, i, "time_s"), t_b = column(got, i, "time_s");
      // An adaptive step's dt is a float on a GPU and a double on the CPU: the outputs' times may
      // differ by rounding (1e-6 s allows thousands of steps' worth of it), their steps not.
      const auto whole = [](double v) { return std::to_string(static_cast<long long>(v)); };
      const auto exact = [](double v) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.9g", v);
        return std::string(buf);
      };
      if (step_a != step_b)
        throw std::runtime_error("cannot compare: output " + std::to_string(i) + " is step " + whole(step_a) + " in " +
                                 ref_dir + " but step " + whole(step_b) + " in " + got_dir +
                                 " (the runs took different steps: an adaptive step may, on two backends; compare "
                                 "runs of a scene with a fixed time.dt, or of --steps N)");
      if (std::abs(t_a - t_b) > 1e-6 * std::max(1.0, std::abs(t_a)))
        throw std::runtime_error("cannot compare: output " + std::to_string(i) + " (step " + whole(step_a) +
                                 ") is at t = " + exact(t_a) + " s in " + ref_dir + " but t = " + exact(t_b) +
                                 " s in " + got_dir + ", more than 1e-6 s apart (the runs' steps differ in length)");
      const double ke_a = column(ref, i, "kinetic_energy_J"), ke_b = column(got, i, "kinetic_energy_J");
      const double ke_rel = std::abs(ke_a - ke_b) / std::max(std::abs(ke_a), 1e-12);
      double box = 0.0;
      for (const char* c : {"min_x_m", "min_y_m", "min_z_m", "max_x_m", "max_y_m", "max_z_m"})
        box = std::max(box, std::abs(column(ref, i, c) - column(got, i, c)));
      char name[64];
      std::snprintf(name, sizeof name, "particles_%05zu.ply", i);
      const fs::path pa = fs::path(ref_dir) / name, pb = fs::path(got_dir) / name;
      std::string n_text = "-", com_text = "-", rho_text = "-";
      bool ok = ke_rel <= 0.01 || ke_a < 1e-9;  // at rest both are ~0: the absolute figure is rounding
      bad_ke = bad_ke || !ok;
      bad_box = bad_box || box > box_bound;
      ok = ok && box <= box_bound;
      if (fs::exists(pa) && fs::exists(pb)) {
        const Moments a = moments(read_ply(pa.string())), b = moments(read_ply(pb.string()));
        const double com = glm::length(a.com - b.com);
        const double rho = std::abs(a.mean_density - b.mean_density) / std::max(a.mean_density, 1e-12);
        ok = ok && a.n == b.n && com <= 1e-4 && rho <= 1e-3;
        bad_n = bad_n || a.n != b.n;
        bad_com = bad_com || com > 1e-4;
        bad_rho = bad_rho || rho > 1e-3;
        n_text = std::to_string(a.n) + (a.n == b.n ? "" : " vs " + std::to_string(b.n));
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.2g", com);
        com_text = buf;
        std::snprintf(buf, sizeof buf, "%.2g", rho);
        rho_text = buf;
        worst_com = std::max(worst_com, com), worst_rho = std::max(worst_rho, rho);
      }
      std::snprintf(name, sizeof name, "surface_%05zu.obj", i);
      const long long ta = obj_triangles(fs::path(ref_dir) / name), tb = obj_triangles(fs::path(got_dir) / name);
      std::string tri_text = "-", tri_rel_text = "-";
      if (ta >= 0 && tb >= 0) {
        const double rel = std::abs(double(ta - tb)) / std::max<double>(double(ta), 1.0);
        ok = ok && rel <= 0.02;
        bad_tri = bad_tri || rel > 0.02;
        tri_text = std::to_string(ta) + (ta == tb ? "" : " vs " + std::to_string(tb));
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.2g", rel);
        tri_rel_text = buf;
        worst_tri = std::max(worst_tri, rel);
      }
      worst_ke = std::max(worst_ke, ke_rel), worst_box = std::max(worst_box, box);
      if (!ok) {
        ++failures;
        what_differs.push_back(i);
      }
      std::printf("| %zu%s | %.0f | %.4f | %s | %.6g | %.2g | %s | %.2g | %s | %s | %s |\n", i,
                  ok ? "" : " **differs**", step_a, t_a, n_text.c_str(), ke_a, ke_rel, com_text.c_str(), box,
                  rho_text.c_str(), tri_text.c_str(), tri_rel_text.c_str());
    }
    std::printf(
        "\nbounds: kinetic energy 1%%, centre of mass 1e-4 m, bounding box h/4 = %.3g m, mean density 0.1%%, "
        "surface triangles 2%%\n",
        box_bound);
    std::printf(
        "largest: kinetic energy %.2g, centre of mass %.2g m, bounding box %.2g m, mean density %.2g, "
        "triangles %.2g\n",
        worst_ke, worst_com, worst_box, worst_rho, worst_tri);
    if (failures) {
      // Which quantities are over their bounds.
      std::string over;
      const auto add = [&](bool bad, const char* what) {
        if (bad) over += (over.empty() ? "" : ", ") + std::string(what);
      };
      add(bad_ke, "kinetic energy (bound 1%)");
      add(bad_n, "particle count (bound: equal)");
      add(bad_com, "centre of mass (bound 1e-4 m)");
      add(bad_box, "bounding box (bound h/4)");
      add(bad_rho, "mean density (bound 0.1%)");
      add(bad_tri, "surface triangles (bound 2%)");
      std::printf("compare: %s and %s differ at %d of %zu outputs (first: output %zu): %s\n", got_name.c_str(),
                  ref_name.c_str(), failures, ref.stats.size(), what_differs.front(), over.c_str());
      return 5;
    }
    std::printf("compare: %s agrees with %s at all %zu outputs\n", got_name.c_str(), ref_name.c_str(),
                ref.stats.size());
    return 0;
  });
}

}  // namespace fluid
