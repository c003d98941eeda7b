#pragma once
// Each subcommand registers itself on the top-level CLI11 app; main.cpp calls these in order.
namespace CLI {
class App;
}

namespace granshear::apps {

void register_run_command(CLI::App& app);
void register_theory_command(CLI::App& app);
void register_reproduce_command(CLI::App& app);
void register_plot_command(CLI::App& app);
void register_sweep_command(CLI::App& app);
void register_modes_command(CLI::App& app);

}  // namespace granshear::apps
