#pragma once
// `volren view`: a GLFW window showing a scene through any renderer, with a Dear ImGui control panel and
// transfer-function editor, mouse orbit/zoom/pan, and an optional script of timed actions (viewer_script.h).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace volren::viewer {

struct ViewerOptions {
    std::filesystem::path scene;
    std::vector<std::string> overrides;           ///< key.path=value, as `volren render --set`
    std::optional<std::filesystem::path> script;  ///< run these actions (then stay open unless one quits)
    std::filesystem::path save_path;              ///< "Save scene" target; empty: <scene stem>.viewer.json beside it
    std::filesystem::path screenshot_directory = ".";  ///< where P and Shift+P write
    int width = 1280, height = 800;                    ///< the window, in screen units
    int threads = 0;                                   ///< CPU raycaster threads (0: all cores)
};

/// Loads the scene and the script (a bad one throws volren::Error before any window opens), opens the window and
/// runs until closed or the script quits. Returns the exit status. Throws volren::Error when there is no display,
/// no OpenGL 4.5 context, the context is lost, or a script action fails.
int run_viewer(const ViewerOptions& options);

}  // namespace volren::viewer
