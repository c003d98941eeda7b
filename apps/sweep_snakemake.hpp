#pragma once
// Snakemake for `granshear sweep`: the shipped workflow (workflow/Snakefile), the profile, and the
// command line, printed so that the workflow can be driven by hand.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace granshear::apps::sweep {

namespace fs = std::filesystem;

struct SweepArgs {
  std::string sweep_file;
  std::string out;
  std::string aggregate;
  std::string report;
  int cores = 0;
  std::string profile;
  bool dry_run = false;
  bool unlock = false;
};

// The repository granshear was built from (the workflow and the Python package live there).
fs::path repo_root();
std::optional<fs::path> find_in_path(const std::string& name);
// A directory as it is; a shipped profile name (workflow/profiles/<name>); else the name, for
// snakemake to look up among the installed profiles.
std::string resolve_profile(const std::string& profile);
std::vector<std::string> snakemake_command(const SweepArgs& a, const fs::path& snakemake,
                                           const fs::path& dir);
// argv as a shell command line (quoted where needed).
std::string quoted_command(const std::vector<std::string>& argv);

}  // namespace granshear::apps::sweep
