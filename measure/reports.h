// reports.h - the files of a sweep or a validation: CSV, markdown and a gnuplot picture.
#pragma once

#include "accuracy_sweep.h"
#include "validations.h"

#include <string>

namespace fluid {

// accuracy.csv, accuracy.md, accuracy.png (gnuplot; skipped, and said so in the .md and the
// return value, when gnuplot is not installed). Returns whether the plot was written.
bool write_accuracy_report(const std::string& dir, const AccuracyResult& result);
// validation.md, validation.csv, validation.png; returns whether the plot was written.
bool write_validation_report(const std::string& dir, const ValidationReport& report);
// A check's measured value (%.4g) and what it allows ("at most 0.01", "[0.99, 1.01]", "0"), as the
// report's table and fluidsim validate's print them.
std::string check_value(double v);
std::string check_range(const ValidationCheck& c);

// Runs gnuplot on a script in `dir` (cd there); false when gnuplot is missing or fails.
bool run_gnuplot(const std::string& dir, const std::string& script_name);

}  // namespace fluid
