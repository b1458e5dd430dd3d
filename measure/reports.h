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

// Runs gnuplot on a script in `dir` (cd there); false when gnuplot is missing or fails.
bool run_gnuplot(const std::string& dir, const std::string& script_name);

}  // namespace fluid
