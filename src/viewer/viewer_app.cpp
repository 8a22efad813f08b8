#include "viewer_window.h"

#include <algorithm>
#include <cmath>
#include <variant>

#include <volren/core/error.h>
#include <volren/core/scene_file.h>
#include <volren/core/renderer_capabilities.h>
#include <volren/renderers/make_renderer.h>
#include <volren/core/paraview_preset.h>
#include <volren/core/scene_writer.h>
#include <volren/core/volume_io.h>

namespace volren::viewer {

namespace {
// The viewer's histograms, editors and GL renderers need the volume in memory; one over the memory budget (read in
// place, bricked_volume.h) renders with `volren render` only.
Scene in_memory(Scene scene) {
    if (scene.bricked_volume)
        throw Error(scene.source.string() +
                    ": volume: larger than the memory budget, so it would be read in place, which the viewer does not "
                    "do yet (render it with volren render)");
    return scene;
}
}  // namespace

// ---------------------------------------------------------------------------------------------------------------
// The scene and its renderer

void ViewerApp::install_scene(Scene scene, bool initial) {
    const std::string label = scene.source.string();
    // The CPU raycaster sets up on the worker; a refusal (e.g. a step too small for the volume) is found here
    // instead, so that a bad scene never replaces the one shown.
    if (const auto unsupported = unsupported_setting(scene, scene.renderer)) {
        if (initial) throw Error(label + ": " + unsupported->message());
        return show_error(label + ": " + unsupported->message());
    }
    auto camera = std::make_unique<CameraController>(scene);
    if (!change_scene(std::move(scene), label)) {
        if (initial) throw Error(error_.value_or(label));
        return;  // the error is shown and the previous scene stays
    }
    camera_ = std::move(camera);
    good_scene_ = scene_;
}

bool ViewerApp::change_scene(Scene candidate, const std::string& what) {
    if (const auto unsupported = unsupported_setting(candidate, candidate.renderer)) {
        show_error(unsupported->message());  // it names the key
        return false;
    }
    if (candidate.renderer == RendererKind::cpu) {
        gl_view_.renderer.reset();
        scene_ = std::move(candidate);
        progressive_.set_scene(std::make_shared<const Scene>(scene_));
        // The CPU raycaster is set up on the worker: a refusal arrives later (render_volume goes back then).
    } else {
        try {
            auto renderer = make_renderer(candidate, &window_);
            gl_view_.renderer = std::move(renderer);
        } catch (const Error& e) {
            window_.make_current();
            show_error(what + ": " + e.what());
            return false;
        }
        scene_ = std::move(candidate);
        good_scene_ = scene_;
        gl_view_.dirty = true;
    }
    last_change_ = Clock::now();
    return true;
}

bool ViewerApp::change_transfer_functions(Scene candidate, const std::string& what) {
    const bool same_kind = candidate.transfer_function_2d.has_value() == scene_.transfer_function_2d.has_value();
    if (!same_kind || (candidate.renderer != RendererKind::cpu && !gl_view_.renderer))
        return change_scene(std::move(candidate), what);
    if (const auto unsupported = unsupported_setting(candidate, candidate.renderer)) {
        show_error(unsupported->message());  // it names the key
        return false;
    }
    if (candidate.renderer == RendererKind::cpu) {
        scene_ = std::move(candidate);
        progressive_.set_transfer_functions(std::make_shared<const Scene>(scene_));
    } else {
        try {
            gl_view_.renderer->set_transfer_functions(candidate.transfer_function, candidate.transfer_function_2d,
                                                      candidate.gradient_opacity);
        } catch (const Error& e) {
            window_.make_current();
            show_error(what + ": " + e.what());
            return false;
        }
        window_.make_current();
        scene_ = std::move(candidate);
        good_scene_ = scene_;
        gl_view_.dirty = true;
    }
    last_change_ = Clock::now();
    return true;
}

// The script's `set`, with `volren render --set`'s meaning for any key: through the scene parser, the one place
// that knows every key and its checks (the panel's and the keys' own edits change the scene directly).
Scene ViewerApp::scene_with_override(const std::string& key, const std::string& json_value) const {
    // Through the writer and the parser: every check the scene file gets applies to the edit too.
    const std::vector<std::string> overrides{key + "=" + json_value};
    Scene candidate = parse_scene(scene_to_json(scene_, scene_.source), scene_.source, overrides);
    if (key.rfind("volume", 0) == 0)
        candidate.volume = std::make_shared<const Volume>(load_scene_volume(candidate.volume_source));
    else candidate.volume = scene_.volume;
    return candidate;
}

void ViewerApp::refresh_volume_facts() {
    if (facts_.volume == scene_.volume && facts_.gradient == scene_.gradient) return;
    facts_.histograms = compute_histograms(*scene_.volume, scene_.gradient);
    facts_.time_frames = 1;
    if (const auto* file = std::get_if<VolumeFromFile>(&scene_.volume_source)) {
        try {
            facts_.time_frames = time_frame_count(file->path);
        } catch (const Error& e) {
            show_error(e.what());  // the file was read a moment ago: changed since, or gone
        }
    }
    facts_.volume = scene_.volume;
    facts_.gradient = scene_.gradient;
}

Scene ViewerApp::saved_scene() const {
    Scene saved = scene_;
    saved.camera = camera_->setting();
    const Viewport view = viewport();
    saved.image.width = view.pixel_width;
    saved.image.height = view.pixel_height;
    return saved;
}

// ---------------------------------------------------------------------------------------------------------------
// Commands

void ViewerApp::set_renderer(const std::string& name) {
    const auto kind = parse_renderer_kind(name);
    if (!kind) return show_error("renderer: unknown renderer '" + name + "' (use cpu, gl2d, gl3d or glray)");
    Scene candidate = scene_;
    candidate.renderer = *kind;
    change_scene(std::move(candidate), "renderer " + name);
}

void ViewerApp::set_classification(const std::string& name) {
    const auto classification = parse_classification(name);
    if (!classification) return show_error("classification: unknown pipeline '" + name + "'");
    if (*classification == Classification::preintegrated && scene_.transfer_function_2d)
        return show_error("classification preintegrated: needs a 1d transfer function");
    Scene candidate = scene_;
    candidate.classification = *classification;
    change_scene(std::move(candidate), "classification " + name);
}

void ViewerApp::cycle_classification() {
    const Classification order[] = {Classification::pre, Classification::pre_grey, Classification::post,
                                    Classification::preintegrated};
    int n = 0;
    while (order[n] != scene_.classification)
        ++n;
    Classification next = order[(n + 1) % 4];
    if (next == Classification::preintegrated && scene_.transfer_function_2d) next = order[0];
    set_classification(std::string(to_string(next)));
}

void ViewerApp::set_shading(bool on) {
    Scene candidate = scene_;
    if (on && !candidate.shading) candidate.shading = shading_switched_off_.value_or(PhongShading{});
    if (!on && candidate.shading) {
        shading_switched_off_ = candidate.shading;  // switched on again, it comes back as it was
        candidate.shading.reset();
    }
    change_scene(std::move(candidate), on ? "shading on" : "shading off");
}

void ViewerApp::set_scene_key(const std::string& key, const std::string& json_value) {
    try {
        change_scene(scene_with_override(key, json_value), "set " + key);
    } catch (const Error& e) {
        show_error(e.what());
    }
}

void ViewerApp::save_scene(const std::filesystem::path& path) {
    try {
        write_scene(saved_scene(), path);
    } catch (const Error& e) {
        show_error(std::string("save scene: ") + e.what());
    }
}

void ViewerApp::import_preset(const std::filesystem::path& path, const std::string& name) {
    try {
        const auto presets = read_paraview_presets(path);
        Scene candidate = scene_;
        const double unit = candidate.transfer_function.opacity_unit_distance;
        candidate.transfer_function =
            to_transfer_function(find_paraview_preset(presets, name, path.string()), path.string());
        candidate.transfer_function.opacity_unit_distance = unit;
        candidate.transfer_function_2d.reset();
        change_scene(std::move(candidate), "import preset");
    } catch (const Error& e) {
        show_error(std::string("import preset: ") + e.what());
    }
}

void ViewerApp::export_preset(const std::filesystem::path& path, const std::string& name) {
    if (scene_.transfer_function_2d) return show_error("export preset: a ParaView preset holds 1d functions only");
    try {
        write_paraview_presets({to_paraview_preset(scene_.transfer_function, name.empty() ? "volren" : name)}, path);
    } catch (const Error& e) {
        show_error(std::string("export preset: ") + e.what());
    }
}

void ViewerApp::screenshot_volume(const std::filesystem::path& path) {
    try {
        write_image(shown_.image, path);
    } catch (const Error& e) {
        show_error(std::string("screenshot: ") + e.what());
    }
}

void ViewerApp::load_scene_file(const std::filesystem::path& path) {
    try {
        install_scene(in_memory(load_scene(path)), false);
    } catch (const Error& e) {
        // The previous scene stays.
        show_error(e.what());
    }
}

std::filesystem::path ViewerApp::next_screenshot_path(const char* kind) {
    return options_.screenshot_directory /
           ("volren-" + std::string(kind) + "-" + std::to_string(++screenshots_taken_) + ".png");
}

// ---------------------------------------------------------------------------------------------------------------
// A frame

Viewport ViewerApp::viewport() const {
    int window_width = 1, window_height = 1, framebuffer_width = 1, framebuffer_height = 1;
    glfwGetWindowSize(window_.window(), &window_width, &window_height);
    glfwGetFramebufferSize(window_.window(), &framebuffer_width, &framebuffer_height);
    // HiDPI: the framebuffer may have more pixels than the window has units; the volume is drawn at pixel size.
    const float pixels_per_unit_x = float(framebuffer_width) / std::max(1, window_width);
    const float pixels_per_unit_y = float(framebuffer_height) / std::max(1, window_height);
    Viewport view;
    view.x = show_panel_ ? std::min(panel_width * ui_scale_, window_width * 0.6f) : 0.0f;
    view.width = std::max(1.0f, window_width - view.x);
    view.height = float(std::max(1, window_height));
    view.pixel_width = std::max(1, int(std::lround(view.width * pixels_per_unit_x)));
    view.pixel_height = std::max(1, int(std::lround(view.height * pixels_per_unit_y)));
    return view;
}

void ViewerApp::handle_input(const Viewport& view) {
    ImGuiIO& io = ImGui::GetIO();
    const ImVec2 mouse = io.MousePos;
    const bool over_volume = mouse.x >= view.x && mouse.x < view.x + view.width && mouse.y >= view.y &&
                             mouse.y < view.y + view.height && !io.WantCaptureMouse;
    for (int button : {0, 1, 2})
        if (ImGui::IsMouseClicked(button) && over_volume && drag_button_ < 0) drag_button_ = button;
    if (drag_button_ >= 0 && !ImGui::IsMouseDown(drag_button_)) drag_button_ = -1;
    const ImVec2 delta = io.MouseDelta;
    if (drag_button_ >= 0 && (delta.x != 0 || delta.y != 0)) {
        const bool pan = drag_button_ == 2 || (drag_button_ == 0 && io.KeyShift);
        if (pan) camera_->pan(delta.x / view.height, -delta.y / view.height);
        else if (drag_button_ == 0) camera_->orbit(-delta.x * 0.4, delta.y * 0.4);
        else camera_->zoom(std::exp(-delta.y * 0.01));
        last_change_ = Clock::now();
    }
    if (over_volume && io.MouseWheel != 0) {
        camera_->zoom(std::pow(1.1, io.MouseWheel));
        last_change_ = Clock::now();
    }

    if (io.WantCaptureKeyboard) return;
    const bool ctrl = io.KeyCtrl, shift = io.KeyShift;
    if (ImGui::IsKeyPressed(GLFW_KEY_ESCAPE) || ImGui::IsKeyPressed(GLFW_KEY_Q)) quit_ = true;
    if (ImGui::IsKeyPressed(GLFW_KEY_R)) {
        camera_->reset();
        last_change_ = Clock::now();
    }
    if (ImGui::IsKeyPressed(GLFW_KEY_P)) {
        if (shift) window_screenshot_ = next_screenshot_path("window");
        else screenshot_volume(next_screenshot_path("volume"));
    }
    if (ImGui::IsKeyPressed(GLFW_KEY_L)) set_shading(!scene_.shading);
    if (ImGui::IsKeyPressed(GLFW_KEY_C)) cycle_classification();
    if (ImGui::IsKeyPressed(GLFW_KEY_N)) {
        // The next renderer that can render the scene as it is.
        const std::size_t count = all_renderer_kinds.size();
        std::size_t n = 0;
        while (all_renderer_kinds[n] != scene_.renderer)
            ++n;
        for (std::size_t step = 1; step < count; ++step) {
            const RendererKind next = all_renderer_kinds[(n + step) % count];
            if (!unsupported_setting(scene_, next)) {
                set_renderer(std::string(to_string(next)));
                break;
            }
        }
    }
    if (ImGui::IsKeyPressed(GLFW_KEY_S) && ctrl) save_scene(save_path_);
    if (ImGui::IsKeyPressed(GLFW_KEY_TAB)) show_panel_ = !show_panel_;
    if (ImGui::IsKeyPressed(GLFW_KEY_H) || ImGui::IsKeyPressed(GLFW_KEY_F1)) show_help_ = !show_help_;
}

void ViewerApp::render_volume(const Viewport& view) {
    const Camera camera = camera_->camera();
    ImageSettings settings = scene_.image;
    settings.width = view.pixel_width;
    settings.height = view.pixel_height;
    if (scene_.renderer == RendererKind::cpu) {
        // Interacting: a mouse button held and the view or scene changed within the last 0.2 s.
        const bool interacting = ImGui::IsAnyMouseDown() && seconds_since(last_change_) < 0.2;
        shown_.wanted_generation = progressive_.request(camera, settings, interacting);
        if (auto frame = progressive_.take_frame()) {
            shown_.image = std::move(frame->image);
            shown_.divisor = frame->divisor;
            shown_.generation = frame->generation;
            shown_.render_seconds = frame->seconds;
            shown_.setup_seconds = frame->setup_seconds;
            good_scene_ = scene_;
            presenter_.upload(shown_.image);
        }
        if (auto failure = progressive_.error()) {
            // The CPU raycaster refused the scene: back to the last one that rendered.
            if (!good_scene_.volume) throw Error(scene_.source.string() + ": " + *failure);
            show_error("cpu: " + *failure);
            scene_ = good_scene_;
            progressive_.set_scene(std::make_shared<const Scene>(scene_));
        }
        return;
    }
    if (!gl_view_.renderer) return;
    if (!gl_view_.dirty && gl_view_.camera == camera && gl_view_.width == settings.width &&
        gl_view_.height == settings.height)
        return;
    try {
        RenderStats stats;
        shown_.image = gl_view_.renderer->render(camera, settings, {}, &stats);
        shown_.render_seconds = stats.seconds;
        shown_.setup_seconds = gl_view_.renderer->setup_seconds();
        shown_.divisor = 1;
    } catch (const Error& e) {
        // A renderer that fails to draw (e.g. out of GL memory) is dropped; the scene is shown with the CPU one.
        show_error(std::string(to_string(scene_.renderer)) + ": " + e.what() + " (switched to the cpu renderer)");
        gl_view_.renderer.reset();
        window_.make_current();
        Scene candidate = scene_;
        candidate.renderer = RendererKind::cpu;
        change_scene(std::move(candidate), "renderer cpu");
        return;
    }
    window_.make_current();
    gl_view_.dirty = false;
    gl_view_.camera = camera;
    gl_view_.width = settings.width;
    gl_view_.height = settings.height;
    presenter_.upload(shown_.image);
}

bool ViewerApp::volume_ready(const Viewport& view) const {
    if (shown_.image.width() != view.pixel_width || shown_.image.height() != view.pixel_height) return false;
    if (scene_.renderer == RendererKind::cpu)
        return progressive_.finished() && shown_.divisor == 1 && shown_.generation == shown_.wanted_generation;
    return !gl_view_.dirty;
}

int ViewerApp::run() {
    playback_.start = Clock::now();
    while (!quit_ && !glfwWindowShouldClose(window_.window())) {
        // Idle without a script: wait for events instead of spinning, but wake to show refined frames.
        if (script_.empty() || playback_.next_action >= script_.size()) glfwWaitEventsTimeout(0.03);
        else glfwPollEvents();
        if (auto lost = presenter_.context_lost()) throw Error(*lost);
        int framebuffer_width = 0, framebuffer_height = 0;
        glfwGetFramebufferSize(window_.window(), &framebuffer_width, &framebuffer_height);
        if (framebuffer_width <= 0 || framebuffer_height <= 0) continue;  // minimised: nothing to draw into

        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        apply_synthetic_input();
        ImGui::NewFrame();
        if (show_panel_) draw_panel();
        if (show_help_) draw_help();
        const Viewport view = viewport();
        handle_input(view);
        if (options_.script) step_script(view);
        render_volume(view);

        presenter_.begin_frame(framebuffer_width, framebuffer_height, window_colour);
        if (presenter_.texture())
            ImGui::GetBackgroundDrawList()->AddImage(
                reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(presenter_.texture())), ImVec2(view.x, view.y),
                ImVec2(view.x + view.width, view.y + view.height));
        ImGui::Render();
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        if (window_screenshot_) {
            try {
                write_image(presenter_.read_framebuffer(framebuffer_width, framebuffer_height), *window_screenshot_);
            } catch (const Error& e) {
                show_error(std::string("window screenshot: ") + e.what());
            }
            window_screenshot_.reset();
        }
        glfwSwapBuffers(window_.window());
    }
    if (options_.script && error_unconsumed_)
        throw Error(options_.script->string() + ": the script ended with an error shown: " + error_.value_or("?"));
    return 0;
}

int run_viewer(const ViewerOptions& options) {
    // Everything that can be checked before a window opens is: a bad scene or script is one line and exit 1.
    std::vector<ScriptAction> script;
    if (options.script) script = read_script(*options.script);
    Scene scene = in_memory(load_scene(options.scene, options.overrides));
    ViewerApp app(options, std::move(scene), std::move(script));
    return app.run();
}

}  // namespace volren::viewer
