#pragma once
// `granshear sweep --aggregate DIR`: every finished run analysed with the reproduction's own rule
// (analysis::analyse_run), with its evidence and the theory at its point, into DIR/analysis.json;
// then python/granshear/sweep_aggregate.py writes the tables, the boundary brackets, report.md and
// the plots from it (docs/sweeps.md). C++ because the analysis and the theory are.
#include <filesystem>
#include <string>

namespace granshear::apps::sweep {

int aggregate_command(const std::filesystem::path& dir_arg, const std::string& report_dir);

}  // namespace granshear::apps::sweep
