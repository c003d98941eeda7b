#include "sweep_snakemake.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <thread>

#include "child_process.hpp"

#ifndef GRANSHEAR_PYTHON_DIR
#define GRANSHEAR_PYTHON_DIR "python"
#endif

namespace granshear::apps::sweep {

fs::path repo_root() {
  return fs::path(GRANSHEAR_PYTHON_DIR).parent_path();
}

std::optional<fs::path> find_in_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::string p = path;
  for (std::size_t pos = 0;;) {
    const std::size_t c = p.find(':', pos);
    const std::string dir = p.substr(pos, c == std::string::npos ? std::string::npos : c - pos);
    const fs::path cand = fs::path(dir.empty() ? "." : dir) / name;
    if (access(cand.c_str(), X_OK) == 0 && fs::is_regular_file(cand)) return cand;
    if (c == std::string::npos) break;
    pos = c + 1;
  }
  return std::nullopt;
}

std::string resolve_profile(const std::string& profile) {
  std::error_code ec;
  if (fs::is_directory(profile, ec)) return fs::absolute(profile).lexically_normal().string();
  const fs::path shipped = repo_root() / "workflow" / "profiles" / profile;
  if (fs::is_directory(shipped / "", ec)) return shipped.string();
  return profile;  // snakemake looks in ~/.config/snakemake and /etc/xdg/snakemake
}

std::vector<std::string> snakemake_command(const SweepArgs& a, const fs::path& snakemake,
                                           const fs::path& dir) {
  const fs::path snakefile = repo_root() / "workflow" / "Snakefile";
  std::vector<std::string> argv = {snakemake.string(), "--snakefile", snakefile.string(),
                                   "--directory", dir.string()};
  if (a.unlock) {
    argv.push_back("--unlock");
    return argv;
  }
  if (!a.profile.empty()) {
    argv.insert(argv.end(), {"--profile", resolve_profile(a.profile)});
  }
  if (a.cores > 0) {
    argv.insert(argv.end(), {"--cores", std::to_string(a.cores)});
  } else if (a.profile.empty()) {
    argv.insert(argv.end(),
                {"--cores", std::to_string(std::max(1u, std::thread::hardware_concurrency()))});
  }
  if (a.dry_run) argv.push_back("--dry-run");
  // Finished runs are never redone: a job is due only when its runs/<id>/done marker is missing
  // (no rule inputs, and only modification times and input sets trigger reruns, not a changed
  // executable path or Snakefile). Runs are independent: one failure does not stop the others.
  argv.insert(argv.end(), {"--keep-going", "--rerun-incomplete", "--rerun-triggers", "mtime",
                           "input", "--config", "granshear=" + self_executable().string()});
  return argv;
}

std::string quoted_command(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) {
    const bool plain =
        a.find_first_not_of(
            "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-./=:+,@%") ==
        std::string::npos;
    if (!s.empty()) s += ' ';
    if (plain && !a.empty()) {
      s += a;
    } else {
      s += '\'';
      for (char c : a) s += c == '\'' ? std::string("'\\''") : std::string(1, c);
      s += '\'';
    }
  }
  return s;
}
}  // namespace granshear::apps::sweep
