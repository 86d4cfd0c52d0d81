// The figures and the HTML report of a run directory.
#pragma once

#include <filesystem>

namespace skillab::pipeline {

/// Runs scripts/plot_run.py on the run directory with /usr/bin/python3 (figures/*.png). When
/// Python, the script or matplotlib is missing, or the script fails, logs a warning and returns
/// false.
bool draw_figures(const std::filesystem::path& run_dir);

/// Writes report.html: the summary table (from summary.json) and every figure in figures/.
void write_report(const std::filesystem::path& run_dir);

}  // namespace skillab::pipeline
