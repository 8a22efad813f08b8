#pragma once
// The CLI's subcommands: each registers its options on the app and returns the action to run when chosen.

#include <functional>

#include <CLI/CLI.hpp>

namespace volren::cli {

using Action = std::function<int()>;

Action add_render_command(CLI::App& app);
Action add_info_command(CLI::App& app);
Action add_generate_command(CLI::App& app);
Action add_plan_command(CLI::App& app);
Action add_convert_command(CLI::App& app);
#if VOLREN_WITH_VIEWER
Action add_view_command(CLI::App& app);  ///< view_command.cpp, built with the viewer
#endif

}  // namespace volren::cli
