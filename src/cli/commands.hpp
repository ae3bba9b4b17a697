#pragma once
// Subcommands that live in their own files. Each registers itself on the app and runs from its
// callback; errors propagate as exceptions to main(), which maps them to exit codes.
#include <CLI/CLI.hpp>

namespace granseg::cli {

void add_flux_command(CLI::App& app);
void add_model_command(CLI::App& app);
void add_sweep_command(CLI::App& app);
void add_reproduce_command(CLI::App& app);
void add_design_command(CLI::App& app);

}  // namespace granseg::cli
