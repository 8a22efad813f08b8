#pragma once
// `volren view --script FILE`: a list of timed actions the viewer performs as if a user did, for tests and demos.
//
// The file is a JSON array of objects {"action": NAME, "at": SECONDS (optional), ...}. Actions run in order; one
// with "at" waits until that many seconds since the window opened. Paths are relative to the current directory.
//   orbit {"azimuth", "elevation"} degrees      zoom {"factor"}            pan {"right", "up"} view heights
//   reset_view                                  set_tf_point {"index", "value"?, "rgb"?, "alpha"?}
//   add_tf_point {"value", "rgb"?, "alpha"?}    delete_tf_point {"index"}
//   renderer {"name"}  cpu, gl2d, gl3d          classification {"name"}  pre, pre_grey, post, preintegrated
//   shading {"on"}                              set {"key", "value"} any scene key, as `volren render --set`
//   help {"on"}   show or hide the help panel
//   load_scene {"path"}                         import_preset {"path", "name"?}   export_preset {"path", "name"?}
//   resize {"width", "height"} window units     wait {"seconds"}
//   drag {"button", "from", "to", "frames"?, "shift"?}   a mouse drag through ImGui's input, as a user's: button
//        left, right or middle; from/to [x, y] in window units; over frames UI frames (default 10)
//   click {"button", "position", "double"?}     a click (or double-click) at [x, y]
//   key {"key", "ctrl"?, "shift"?}              a key press through ImGui's input: A..Z, Tab, F1, Escape
//   screenshot {"path"}   the volume image once refined to full quality (what `volren render` of the saved scene
//                         gives), PNG
//   screenshot_window {"path"}   the whole window, panels included, PNG (also after the full-quality frame)
//   save_scene {"path"}   expect_error {"contains"}: the last action's error (shown in the UI) must contain it
//   quit
// Unknown actions or keys are errors naming the file and the action's index.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace volren::viewer {

struct ScriptAction {
    std::string action;
    std::optional<double> at;
    double a = 0.0, b = 0.0;  ///< orbit: azimuth, elevation; pan: right, up; zoom: factor; wait: seconds
    int index = -1;           ///< set_tf_point, delete_tf_point
    std::optional<double> value, alpha;
    std::optional<glm::dvec3> rgb;
    std::string text;               ///< path, name (renderer, classification), key (set), contains (expect_error)
    std::string name;               ///< preset name (import_preset, export_preset)
    std::string json_value;         ///< set: the value as JSON text
    bool on = true;                 ///< shading
    int width = 0, height = 0;      ///< resize
    int button = 0;                 ///< drag, click: 0 left, 1 right, 2 middle (ImGui's numbering)
    glm::dvec2 from{0.0}, to{0.0};  ///< drag: window units; click: from
    int frames = 10;                ///< drag
    bool shift = false;             ///< drag with Shift held
    bool double_click = false;      ///< click
    int key = 0;                    ///< key: the GLFW key code
    bool ctrl = false;              ///< key with Ctrl held (shift: with Shift)
};

/// Reads and checks a script. Throws volren::Error naming the file and the action.
std::vector<ScriptAction> read_script(const std::filesystem::path& path);

}  // namespace volren::viewer
