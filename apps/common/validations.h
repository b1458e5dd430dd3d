// validations.h - physical validation against analytic solutions (fluidsim validate): the
// hydrostatic column, the dam break's surge front, the still tank. Definitions in
// docs/results.md, "Physical validation".
#pragma once

#include "fluid/backends.h"
#include "fluid/scene.h"

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace fluid {

enum class ValidationKind { Hydrostatic, DamBreakFront, StillTank };
// From the scene's name: "hydrostatic*", "dam_break_front*" / "dam_break*", "still_tank*".
std::optional<ValidationKind> validation_kind_from_name(const std::string& name);

struct ValidationReport {
  std::string title;
  std::string markdown;  // the report's body (figures measured in this run)
  std::vector<std::string> csv_header;
  std::vector<std::vector<double>> csv_rows;
  std::string gnuplot;  // the plot script's body (data file "validation.csv")
  // The headline figures, by name, for tests and the summary line.
  std::vector<std::pair<std::string, double>> figures;
  double figure(const std::string& name) const;  // throws if absent
};

struct ValidationOptions {
  std::string backend = "cpu";
  std::optional<double> time;  // default: the scene's duration
  BackendOptions backend_options;
};

ValidationReport run_validation(const Scene& scene, ValidationKind kind, const ValidationOptions& options);

}  // namespace fluid
