#include "viewer_window.h"

#include <algorithm>

#include <volren/core/error.h>

namespace volren::viewer {

void ViewerApp::apply_synthetic_input() {
    ImGuiIO& io = ImGui::GetIO();
    if (!playback_.keys.empty()) {
        const ScriptPlayback::KeyFrame frame = playback_.keys.front();
        playback_.keys.erase(playback_.keys.begin());
        io.KeysDown[frame.key] = frame.down;
        io.KeyCtrl = frame.ctrl;
        io.KeyShift = frame.shift;
    }
    if (playback_.mouse.empty()) return;
    const ScriptPlayback::MouseFrame frame = playback_.mouse.front();
    playback_.mouse.erase(playback_.mouse.begin());
    io.MousePos = frame.position;
    for (bool& down : io.MouseDown)
        down = false;
    io.MouseDown[playback_.button] = frame.down;
    io.KeyShift = playback_.shift;
}

void ViewerApp::step_script(const Viewport& view) {
    if (playback_.next_action >= script_.size()) return;
    if (!playback_.mouse.empty() || !playback_.keys.empty()) return;  // input still being played
    const ScriptAction& action = script_[playback_.next_action];
    const std::string where =
        options_.script->string() + ": [" + std::to_string(playback_.next_action) + "] " + action.action;
    if (action.at && seconds_since(playback_.start) < *action.at) return;
    if (error_unconsumed_ && action.action != "expect_error")
        throw Error(where + ": an earlier action failed: " + error_.value_or("?"));
    if (action.action == "wait") {
        if (!playback_.action_started) playback_.action_started = Clock::now();
        if (seconds_since(*playback_.action_started) < action.a) return;
    }
    if (action.action == "screenshot" || action.action == "screenshot_window" || action.action == "save_scene") {
        // Deterministic output: wait for the full-quality frame of the current view and size.
        if (!playback_.action_started) playback_.action_started = Clock::now();
        if (!volume_ready(view)) {
            if (seconds_since(*playback_.action_started) > screenshot_timeout_seconds)
                throw Error(where + ": the full-quality frame did not arrive in " +
                            std::to_string(int(screenshot_timeout_seconds)) + " s");
            return;
        }
    }
    if (action.action == "expect_error" && !error_unconsumed_) {
        // The CPU raycaster's refusals arrive from its worker thread: wait for the error a while.
        if (!playback_.action_started) playback_.action_started = Clock::now();
        if (seconds_since(*playback_.action_started) < error_timeout_seconds) return;
    }
    playback_.action_started.reset();
    ++playback_.next_action;
    run_action(action, view);
    if (action.action == "expect_error") {
        if (!error_ || error_->find(action.text) == std::string::npos)
            throw Error(where + ": expected an error containing '" + action.text + "', got " +
                        (error_ ? "'" + *error_ + "'" : "none"));
        error_unconsumed_ = false;
    }
}

void ViewerApp::run_action(const ScriptAction& a, const Viewport&) {
    const std::string& name = a.action;
    auto& points = scene_.transfer_function.points;
    if (name == "orbit") camera_->orbit(a.a, a.b);
    else if (name == "zoom") camera_->zoom(a.a);
    else if (name == "pan") camera_->pan(a.a, a.b);
    else if (name == "reset_view") camera_->reset();
    else if (name == "set_tf_point" || name == "delete_tf_point" || name == "add_tf_point") {
        if (scene_.transfer_function_2d) return show_error(name + ": the scene's transfer function is not 1d");
        Scene candidate = scene_;
        auto& edited = candidate.transfer_function.points;
        if (name != "add_tf_point" && (a.index < 0 || a.index >= int(points.size())))
            return show_error(name + ": no point " + std::to_string(a.index) + " (the function has " +
                              std::to_string(points.size()) + ")");
        if (name == "delete_tf_point") {
            if (edited.size() == 1) return show_error("delete_tf_point: the last point stays");
            edited.erase(edited.begin() + a.index);
        } else {
            TransferFunctionPoint point =
                name == "add_tf_point" ? TransferFunctionPoint{*a.value, glm::dvec3(1.0), 0.0} : edited[a.index];
            if (name == "add_tf_point") {
                const glm::dvec4 at = candidate.transfer_function.evaluate(*a.value);
                point.rgb = glm::dvec3(at);
                point.alpha = at.a;
            }
            if (a.value) point.value = *a.value;
            if (a.alpha) point.alpha = *a.alpha;
            if (a.rgb) point.rgb = *a.rgb;
            if (name == "add_tf_point") {
                const auto position =
                    std::upper_bound(edited.begin(), edited.end(), point.value,
                                     [](double v, const TransferFunctionPoint& p) { return v < p.value; });
                edited.insert(position, point);
            } else {
                const double lo = a.index > 0 ? edited[a.index - 1].value : -1e300;
                const double hi = a.index + 1 < int(edited.size()) ? edited[a.index + 1].value : 1e300;
                if (point.value < lo || point.value > hi)
                    return show_error("set_tf_point: value " + std::to_string(point.value) +
                                      " would pass a neighbour (points stay sorted)");
                edited[a.index] = point;
            }
        }
        change_transfer_functions(std::move(candidate), name);
    } else if (name == "renderer") set_renderer(a.text);
    else if (name == "classification") set_classification(a.text);
    else if (name == "shading") set_shading(a.on);
    else if (name == "help") show_help_ = a.on;
    else if (name == "set") set_scene_key(a.text, a.json_value);
    else if (name == "load_scene") load_scene_file(a.text);
    else if (name == "import_preset") import_preset(a.text, a.name);
    else if (name == "export_preset") export_preset(a.text, a.name);
    else if (name == "resize") glfwSetWindowSize(window_.window(), a.width, a.height);
    else if (name == "screenshot") screenshot_volume(a.text);
    else if (name == "screenshot_window") window_screenshot_ = a.text;
    else if (name == "save_scene") save_scene(a.text);
    else if (name == "quit") quit_ = true;
    else if (name == "key") {
        playback_.keys = {
            {a.key, true, a.ctrl, a.shift}, {a.key, false, a.ctrl, a.shift}, {a.key, false, false, false}};
        return;  // what the key does is the change
    } else if (name == "drag" || name == "click") {
        // Frame by frame, as ImGui sees a hand on the mouse: hover, press, move (drag), release, then rest.
        const ImVec2 from(float(a.from.x), float(a.from.y)), to(float(a.to.x), float(a.to.y));
        playback_.button = a.button;
        playback_.shift = a.shift;
        playback_.mouse = {{from, false}, {from, true}};
        if (name == "drag") {
            for (int n = 1; n <= a.frames; ++n) {
                const float t = float(n) / a.frames;
                playback_.mouse.push_back({ImVec2(from.x + t * (to.x - from.x), from.y + t * (to.y - from.y)), true});
            }
            playback_.mouse.push_back({to, false});
        } else {
            playback_.mouse.push_back({from, false});
            if (a.double_click) playback_.mouse.insert(playback_.mouse.end(), {{from, true}, {from, false}});
        }
        playback_.mouse.push_back({name == "drag" ? to : from, false});
        return;  // not a change by itself: what the mouse does is
    }
    last_change_ = Clock::now() - std::chrono::seconds(1);  // a scripted change is not a drag
}

}  // namespace volren::viewer
