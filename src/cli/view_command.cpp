// `volren view SCENE.json`: the interactive viewer (docs/viewer.md).
#include <memory>
#include <string>
#include <vector>

#include "bindings.h"
#include "commands.h"
#include "viewer_app.h"

namespace volren::cli {

Action add_view_command(CLI::App& app) {
    auto options = std::make_shared<viewer::ViewerOptions>();
    auto script = std::make_shared<std::string>();
    CLI::App* command = app.add_subcommand(
        "view", "Open a scene in an interactive window: orbit, edit the transfer function, switch renderers");
    command->add_option("scene", options->scene, "Scene JSON file (docs/scene-format.md)")->required();
    command->add_option("--script", *script,
                        "Run a JSON list of timed actions (orbit, zoom, set_tf_point, renderer, screenshot, "
                        "save_scene, quit, ...; docs/viewer.md)");
    command
        ->add_option("--set", options->overrides,
                     "Override one scene value, key.path=value (as for render); repeatable")
        ->take_all();
    command->add_option("--save", options->save_path,
                        "Where \"Save scene\" and Ctrl+S write (default: SCENE's name + .viewer.json beside it)");
    command->add_option("--screenshot-dir", options->screenshot_directory, "Where P and Shift+P write (default: .)");
    command->add_option("--width", options->width, "Window width in screen units (default 1280)")
        ->check(CLI::Range(64, 8192));
    command->add_option("--height", options->height, "Window height in screen units (default 800)")
        ->check(CLI::Range(64, 8192));
    command->add_option("--threads", options->threads, "CPU raycaster worker threads (default: all cores)")
        ->check(CLI::Range(0, 1024));
    command->footer("Mouse and keys:\n" + viewer::bindings_text());
    return [options, script] {
        if (!script->empty()) options->script = *script;
        return viewer::run_viewer(*options);
    };
}

}  // namespace volren::cli
