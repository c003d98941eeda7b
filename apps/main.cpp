// granshear: event-driven simulation of sheared inelastic hard spheres.
#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "granshear/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"granshear: event-driven simulation of sheared granular flows"};
  app.set_version_flag("--version",
                       std::string(granshear::kVersion) + " (" + granshear::kGitDescribe + ")");
  app.require_subcommand(1);
  granshear::apps::register_run_command(app);
  granshear::apps::register_theory_command(app);
  granshear::apps::register_reproduce_command(app);
  granshear::apps::register_plot_command(app);
  granshear::apps::register_sweep_command(app);
  granshear::apps::register_modes_command(app);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
