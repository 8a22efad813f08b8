#include "bindings.h"

#include <algorithm>
#include <array>
#include <cstring>

namespace volren::viewer {

namespace {
constexpr std::array<Binding, 17> table{{
    {"Left drag", "orbit (turntable about the volume centre: horizontal turns, vertical tilts)"},
    {"Right drag (vertical)", "zoom"},
    {"Wheel", "zoom"},
    {"Middle drag, Shift+Left drag", "pan"},
    {"R", "reset the view to the scene's camera"},
    {"P", "screenshot of the volume image at full quality (PNG)"},
    {"Shift+P", "screenshot of the whole window, panels included (PNG)"},
    {"L", "toggle shading (lighting) on/off"},
    {"C", "cycle the classification pipeline (pre, pre_grey, post, preintegrated)"},
    {"N", "cycle the renderer (cpu, gl2d, gl3d)"},
    {"Ctrl+S", "save the scene (JSON that `volren render` reproduces)"},
    {"Tab", "show/hide the control panel"},
    {"H, F1", "show/hide this help"},
    {"TF editor: left drag a point", "move it (value, opacity)"},
    {"TF editor: double-click", "add a point (a 2D widget on the 2D histogram)"},
    {"TF editor: right-click a point", "delete it"},
    {"Esc, Q", "quit"},
}};
}  // namespace

std::span<const Binding> bindings() {
    return table;
}

std::string bindings_text() {
    std::size_t width = 0;
    for (const Binding& b : table)
        width = std::max(width, std::strlen(b.input));
    std::string text;
    for (const Binding& b : table)
        text += "  " + std::string(b.input) + std::string(width + 2 - std::strlen(b.input), ' ') + b.action + "\n";
    return text;
}

}  // namespace volren::viewer
