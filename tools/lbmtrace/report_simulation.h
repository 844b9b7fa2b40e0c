#pragma once
// `lbmtrace report --scene validation` (issue 13, section 3): the simulation's error against
// wall time, for the validation cases with an independent answer, over resolution, precision
// and backend. Writes DIR/report.csv, report.md, report.png and .svg and index.html.
#include <filesystem>
#include <vector>

#include "tools/lbmtrace/commands.h"

namespace lbmtrace::cli {

struct SimulationReportOptions {
    std::filesystem::path out;
    /// Resolution multiples of each case's base (1: 8-cell Poiseuille channel, 16-cell shear
    /// wave, 16-cell cavity, the 30-cell-long dam break); the defaults are 1, 2, 4, 8.
    std::vector<int> scales;
    std::vector<std::string> backends;  ///< of "reference double", "reference float", "opencl"
    int runs = 3;  ///< each run repeated; its time the median (the error is the same every run)
};

int run_simulation_report(const SimulationReportOptions& o, const GlobalOptions& g);

}  // namespace lbmtrace::cli
