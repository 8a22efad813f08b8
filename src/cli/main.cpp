// volren: render volumes to images, inspect, generate and convert volumes.
//
// Errors from the library arrive as volren::Error with a one-line message; here they become that line on stderr
// and exit status 1. Usage errors are one line too and exit with CLI11's code (106 and up).

#include <cstdio>
#include <exception>
#include <iostream>
#include <new>

#include <volren/core/error.h>

#include "commands.h"

int main(int argc, char** argv) {
    CLI::App app("volren: a direct volume renderer");
    app.require_subcommand(1);
    std::function<int()> action;
    const auto render = volren::cli::add_render_command(app);
    const auto info = volren::cli::add_info_command(app);
    const auto generate = volren::cli::add_generate_command(app);
    const auto plan = volren::cli::add_plan_command(app);
    const auto convert = volren::cli::add_convert_command(app);
#if VOLREN_WITH_VIEWER
    const auto view = volren::cli::add_view_command(app);
#endif
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // --help and --version print their text; a usage error is one line like every other error.
        if (e.get_exit_code() == 0) return app.exit(e);
        std::cerr << "volren: error: " << e.what() << " (see --help)\n";
        return e.get_exit_code();
    }
    try {
        if (app.got_subcommand("render")) return render();
        if (app.got_subcommand("info")) return info();
        if (app.got_subcommand("generate")) return generate();
        if (app.got_subcommand("plan")) return plan();
        if (app.got_subcommand("convert")) return convert();
#if VOLREN_WITH_VIEWER
        if (app.got_subcommand("view")) return view();
#endif
    } catch (const volren::Error& e) {
        std::cerr << "volren: error: " << e.what() << "\n";
        return 1;
    } catch (const std::bad_alloc&) {
        std::cerr << "volren: error: out of memory\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "volren: error: " << e.what() << "\n";
        return 1;
    }
    return 1;
}
