// The `accuracy` and `validate` commands: error against run time over a sweep of backends,
// spacings, steps and surface cells; physical validation scenes with their reports.
#include "exit_codes.h"
#include "scene_arg.h"
#include "fluid/scene.h"
#include "validation.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace fluid {

int accuracy_command(const std::string& scene_path, const AccuracyOptions& options, const std::string& out_dir) {
  return with_exit_codes([&] {
    const Scene scene = load_scene_arg(scene_path);
    const std::string dir =
        out_dir.empty() ? (std::filesystem::path("out") / (scene.name + "_accuracy")).string() : out_dir;
    const AccuracyResult r = run_accuracy(scene, options);
    const bool plotted = write_accuracy_report(dir, r);
    std::size_t failed = 0;
    for (const auto& row : r.rows) failed += row.failed ? 1 : 0;
    std::printf(
        "%s: %zu runs against the cpu %s reference at spacing %g, dt %g s (%llu particles, %.3g s wall per "
        "simulated s); %zu failed; accuracy.csv, accuracy.md%s in %s\n",
        scene.name.c_str(), r.rows.size(), solver_name(r.reference.solver), r.reference.spacing, r.reference.dt,
        static_cast<unsigned long long>(r.reference.particles), r.reference.wall_per_sim_s, failed,
        plotted ? ", accuracy.png" : " (plot skipped: gnuplot not found, Debian package gnuplot-nox)", dir.c_str());
    return 0;
  });
}

int validate_command(const std::string& scene_path, const std::string& kind_name, const ValidationOptions& options,
                     const std::string& out_dir) {
  return with_exit_codes([&] {
    const Scene scene = load_scene_arg(scene_path);
    std::optional<ValidationKind> kind;
    if (kind_name.empty()) {
      kind = validation_kind_from_name(scene.name);
      if (!kind)
        throw std::invalid_argument("cannot tell the validation from the scene's name '" + scene.name +
                                    "': pass --kind hydrostatic, dam_break, still_tank or sloshing");
    } else {
      kind = validation_kind_from_name(kind_name);
      if (!kind) throw std::invalid_argument("unknown --kind " + kind_name);
    }
    const std::string dir =
        out_dir.empty() ? (std::filesystem::path("out") / (scene.name + "_validation")).string() : out_dir;
    ValidationOptions o = options;
    if (o.data_dir.empty()) {  // the published data: data/ beside the scene file
      const std::filesystem::path parent = std::filesystem::path(scene_path).parent_path();
      o.data_dir = (parent.empty() ? std::filesystem::path("data") : parent / "data").string();
    }
    const ValidationReport rep = run_validation(scene, *kind, o);
    const bool plotted = write_validation_report(dir, rep);
    std::printf("%s\n", rep.title.c_str());
    std::size_t width = 0;
    for (const ValidationCheck& c : rep.checks) width = std::max(width, c.target.size());
    for (const ValidationCheck& c : rep.checks)
      std::printf("  %-*s  %10s  (%s: %s)  %s\n", static_cast<int>(width), c.target.c_str(),
                  check_value(c.value).c_str(), c.figure.c_str(), check_range(c).c_str(), c.pass() ? "pass" : "FAIL");
    std::printf("all figures:");
    for (const auto& [name, value] : rep.figures) std::printf(" %s %.4g", name.c_str(), value);
    std::printf("\nvalidation.md, validation.csv%s in %s\n",
                plotted ? ", validation.png" : " (plot skipped: gnuplot not found, Debian package gnuplot-nox)",
                dir.c_str());
    if (!rep.passed()) {
      std::fprintf(stderr, "fluidsim: validate: a target is missed (FAIL above; exit %d)\n", kExitTargetMissed);
      return kExitTargetMissed;
    }
    return 0;
  });
}

}  // namespace fluid
