#include "viewer_app.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <thread>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui_stdlib.h>

#include <volren/error.h>
#include <volren/gl_presenter.h>
#include <volren/gl_renderer.h>
#include <volren/paraview_preset.h>
#include <volren/scene_writer.h>

#include "bindings.h"
#include "camera_controller.h"
#include "glfw_context.h"
#include "histogram.h"
#include "progressive_renderer.h"
#include "transfer_function_editor.h"
#include "viewer_script.h"

namespace volren::viewer {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

constexpr float panel_width = 400.0f;  // screen units, times the content scale
constexpr double screenshot_timeout_seconds = 300.0;
constexpr const char* renderers[] = {"cpu", "gl2d", "gl3d"};
const glm::vec3 window_colour(0.12f, 0.12f, 0.14f);

// The part of the window the volume image fills, in screen units and in framebuffer pixels.
struct Viewport {
    float x = 0, y = 0, width = 1, height = 1;  ///< screen units (ImGui's coordinates)
    int pixel_width = 1, pixel_height = 1;      ///< framebuffer pixels: the size the renderer draws at
};

class ViewerApp {
public:
    ViewerApp(const ViewerOptions& options, Scene scene, std::vector<ScriptAction> script)
        : options_(options), window_(options.width, options.height, "volren view: " + options.scene.string()),
          presenter_(window_), progressive_(options.threads), script_(std::move(script)) {
        IMGUI_CHECKVERSION();
        ImGui::CreateContext();
        ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini in the working directory: runs are reproducible
        float scale_x = 1, scale_y = 1;
        glfwGetWindowContentScale(window_.window(), &scale_x, &scale_y);
        ui_scale_ = std::max(1.0f, scale_x);
        ImGui::GetStyle().ScaleAllSizes(ui_scale_);
        ImGui::GetIO().FontGlobalScale = ui_scale_;
        ImGui_ImplGlfw_InitForOpenGL(window_.window(), true);
        ImGui_ImplOpenGL3_Init("#version 450 core");
        glfwSwapInterval(script_.empty() ? 1 : 0);
        save_path_ = options.save_path.empty()
                         ? (options.scene.parent_path() / (options.scene.stem().string() + ".viewer.json")).string()
                         : options.save_path.string();
        preset_path_ = "preset.json";
        install_scene(std::move(scene));
    }

    ~ViewerApp() {
        gl_renderer_.reset();
        ImGui_ImplOpenGL3_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
    }

    int run();

private:
    // --- the scene and its renderer ---
    void install_scene(Scene scene);
    bool change_scene(Scene candidate, const std::string& what);
    Scene scene_with_override(const std::string& key, const std::string& json_value) const;
    Scene saved_scene() const;
    void show_error(const std::string& message) {
        error_ = message;
        error_unconsumed_ = true;
    }

    // --- a frame ---
    Viewport viewport() const;
    void handle_input(const Viewport& view);
    void draw_panel();
    void draw_help();
    void render_volume(const Viewport& view);
    bool volume_ready(const Viewport& view) const;
    void step_script(const Viewport& view);
    void run_action(const ScriptAction& action, const Viewport& view);

    // --- commands shared by keys, panel and script ---
    void set_renderer(const std::string& name);
    void set_classification(const std::string& name);
    void set_shading(bool on);
    void cycle_classification();
    void save_scene(const std::filesystem::path& path);
    void import_preset(const std::filesystem::path& path, const std::string& name);
    void export_preset(const std::filesystem::path& path, const std::string& name);
    void screenshot_volume(const std::filesystem::path& path);
    void load_scene_file(const std::filesystem::path& path);
    std::filesystem::path next_screenshot_path(const char* kind);

    ViewerOptions options_;
    GlfwContext window_;
    GlPresenter presenter_;
    ProgressiveRenderer progressive_;
    std::unique_ptr<GlRenderer> gl_renderer_;
    std::vector<ScriptAction> script_;

    Scene scene_;        ///< what is shown (volume loaded)
    Scene good_scene_;   ///< the last scene a renderer accepted: a failing change goes back to it
    std::unique_ptr<CameraController> camera_;
    Histograms histograms_;
    TransferFunctionEditor editor_;

    // Display state.
    Image shown_;                   ///< the image in the texture
    int shown_divisor_ = 1;
    std::uint64_t shown_generation_ = 0, wanted_generation_ = 0;
    double render_seconds_ = 0.0, setup_seconds_ = 0.0;
    bool gl_dirty_ = true;          ///< the GL renderer must draw again (view, scene or size changed)
    Camera gl_camera_;
    int gl_width_ = 0, gl_height_ = 0;
    Clock::time_point last_change_ = Clock::now();
    float ui_scale_ = 1.0f;
    bool show_panel_ = true, show_help_ = false;
    std::optional<std::string> error_;
    bool error_unconsumed_ = false;
    std::string save_path_, preset_path_, preset_name_ = "volren", load_path_;
    int screenshots_taken_ = 0;
    std::optional<std::filesystem::path> window_screenshot_;

    // Mouse drag on the volume: which button started it.
    int drag_button_ = -1;

    // Script state.
    Clock::time_point start_ = Clock::now();
    std::size_t next_action_ = 0;
    std::optional<Clock::time_point> action_started_;
    bool quit_ = false;
};

// ---------------------------------------------------------------------------------------------------------------
// The scene and its renderer

void ViewerApp::install_scene(Scene scene) {
    histograms_ = compute_histograms(*scene.volume, scene.gradient);
    camera_ = std::make_unique<CameraController>(scene);
    const std::shared_ptr<const Volume> previous_volume = scene_.volume;
    Scene fallback = scene;
    if (!change_scene(std::move(scene), "scene")) {
        // A scene the chosen renderer refuses: show it with the CPU renderer and say why.
        fallback.renderer = "cpu";
        const std::string message = error_.value_or("");
        change_scene(std::move(fallback), "scene");
        show_error(message + " (shown with the cpu renderer)");
    }
}

bool ViewerApp::change_scene(Scene candidate, const std::string& what) {
    if (candidate.renderer == "cpu") {
        gl_renderer_.reset();
        scene_ = std::move(candidate);
        progressive_.set_scene(std::make_shared<const Scene>(scene_));
        // The CPU raycaster is set up on the worker: a refusal arrives later (render_volume goes back then).
    } else {
        try {
            auto renderer = std::make_unique<GlRenderer>(candidate, window_);
            gl_renderer_ = std::move(renderer);
        } catch (const Error& e) {
            window_.make_current();
            show_error(what + ": " + e.what());
            return false;
        }
        scene_ = std::move(candidate);
        good_scene_ = scene_;
        gl_dirty_ = true;
    }
    last_change_ = Clock::now();
    return true;
}

Scene ViewerApp::scene_with_override(const std::string& key, const std::string& json_value) const {
    // Through the writer and the parser: every check the scene file gets applies to the edit too.
    const std::vector<std::string> overrides{key + "=" + json_value};
    Scene candidate = parse_scene(scene_to_json(scene_, scene_.source), scene_.source, overrides);
    if (key.rfind("volume", 0) == 0) candidate.volume = std::make_shared<const Volume>(load_scene_volume(candidate.volume_source));
    else candidate.volume = scene_.volume;
    return candidate;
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
    Scene candidate = scene_;
    candidate.renderer = name;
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
    while (order[n] != scene_.classification) ++n;
    Classification next = order[(n + 1) % 4];
    if (next == Classification::preintegrated && scene_.transfer_function_2d) next = order[0];
    set_classification(std::string(to_string(next)));
}

void ViewerApp::set_shading(bool on) {
    Scene candidate = scene_;
    if (on && !candidate.shading) candidate.shading = good_scene_.shading ? good_scene_.shading : PhongShading{};
    if (!on) candidate.shading.reset();
    change_scene(std::move(candidate), on ? "shading on" : "shading off");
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
        candidate.transfer_function = to_transfer_function(find_paraview_preset(presets, name, path.string()), path.string());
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
        write_image(shown_, path);
    } catch (const Error& e) {
        show_error(std::string("screenshot: ") + e.what());
    }
}

void ViewerApp::load_scene_file(const std::filesystem::path& path) {
    try {
        install_scene(load_scene(path));
    } catch (const Error& e) {
        // The previous scene stays.
        show_error(e.what());
    }
}

std::filesystem::path ViewerApp::next_screenshot_path(const char* kind) {
    return options_.screenshot_directory / ("volren-" + std::string(kind) + "-" + std::to_string(++screenshots_taken_) + ".png");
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
        int n = 0;
        while (scene_.renderer != renderers[n]) ++n;
        set_renderer(renderers[(n + 1) % 3]);
    }
    if (ImGui::IsKeyPressed(GLFW_KEY_S) && ctrl) save_scene(save_path_);
    if (ImGui::IsKeyPressed(GLFW_KEY_TAB)) show_panel_ = !show_panel_;
    if (ImGui::IsKeyPressed(GLFW_KEY_H) || ImGui::IsKeyPressed(GLFW_KEY_F1)) show_help_ = !show_help_;
}

template <class Enum, std::size_t N>
bool combo(const char* label, Enum& value, const Enum (&choices)[N]) {
    bool changed = false;
    if (ImGui::BeginCombo(label, std::string(to_string(value)).c_str())) {
        for (Enum choice : choices)
            if (ImGui::Selectable(std::string(to_string(choice)).c_str(), choice == value)) {
                changed = choice != value;
                value = choice;
            }
        ImGui::EndCombo();
    }
    return changed;
}

bool slider(const char* label, double& value, double lo, double hi, const char* format = "%.3f", bool log = false) {
    float v = float(value);
    if (!ImGui::SliderFloat(label, &v, float(lo), float(hi), format, log ? ImGuiSliderFlags_Logarithmic : 0)) return false;
    value = std::clamp(double(v), lo, hi);
    return true;
}

void ViewerApp::draw_panel() {
    const ImGuiViewport* main = ImGui::GetMainViewport();
    ImGui::SetNextWindowPos(main->Pos);
    ImGui::SetNextWindowSize(ImVec2(viewport().x, main->Size.y));
    ImGui::Begin("volren", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
    ImGui::PushItemWidth(ImGui::GetWindowWidth() * 0.5f);  // room for the labels on the right

    // What each setting costs: the UI's frame rate and the last frame's render time at its resolution.
    ImGui::Text("UI %.0f fps | %s frame %.1f ms at 1/%d res", ImGui::GetIO().Framerate, scene_.renderer.c_str(),
                render_seconds_ * 1e3, shown_divisor_);
    ImGui::Text("image %dx%d | set-up %.0f ms%s", shown_.width(), shown_.height(), setup_seconds_ * 1e3,
                scene_.renderer == "cpu" && !progressive_.finished() ? " | refining" : "");
    if (error_) {
        ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
        ImGui::TextWrapped("%s", error_->c_str());
        ImGui::PopStyleColor();
        if (ImGui::SmallButton("dismiss")) error_.reset();
    }
    Scene candidate = scene_;
    bool changed = false;

    // The transfer function first: it is what a user spends the time on.
    if (ImGui::CollapsingHeader("Transfer function", ImGuiTreeNodeFlags_DefaultOpen)) {
        changed |= slider("opacity unit distance", candidate.transfer_function.opacity_unit_distance, 0.01, 100.0,
                          "%.3f", true);
        if (candidate.transfer_function_2d) changed |= editor_.edit(*candidate.transfer_function_2d, histograms_);
        else changed |= editor_.edit(candidate.transfer_function, histograms_);
        ImGui::InputText("preset file", &preset_path_);
        ImGui::InputText("preset name", &preset_name_);
        if (ImGui::Button("Import ParaView preset")) {
            import_preset(preset_path_, preset_name_ == "volren" ? "" : preset_name_);
            candidate = scene_;
            changed = false;
        }
        ImGui::SameLine();
        if (ImGui::Button("Export")) export_preset(preset_path_, preset_name_);
    }
    if (ImGui::CollapsingHeader("Rendering", ImGuiTreeNodeFlags_DefaultOpen)) {
        int renderer = 0;
        while (scene_.renderer != renderers[renderer]) ++renderer;
        if (ImGui::Combo("renderer", &renderer, "cpu\0gl2d\0gl3d\0")) {
            candidate.renderer = renderers[renderer];
            changed = true;
        }
        const Classification classifications[] = {Classification::pre, Classification::pre_grey, Classification::post,
                                                  Classification::preintegrated};
        changed |= combo("classification", candidate.classification, classifications);
        const Filter filters[] = {Filter::nearest, Filter::trilinear, Filter::tricubic_bspline, Filter::catmull_rom};
        changed |= combo("filter", candidate.filter, filters);
        const GradientOperator operators[] = {GradientOperator::central, GradientOperator::sobel,
                                              GradientOperator::zucker_hummel};
        changed |= combo("gradient", candidate.gradient, operators);
        changed |= slider("step (voxels)", candidate.sampling.step, 0.05, 4.0, "%.3f", true);
        changed |= slider("early termination", candidate.sampling.early_termination, 0.5, 1.0);
        changed |= ImGui::Checkbox("empty-space skipping", &candidate.sampling.empty_space_skipping);
        ImGui::SameLine();
        changed |= ImGui::Checkbox("jitter", &candidate.sampling.jitter);
        float background[3] = {float(candidate.image.background.r), float(candidate.image.background.g),
                               float(candidate.image.background.b)};
        if (ImGui::ColorEdit3("background", background, ImGuiColorEditFlags_Float)) {
            for (int c = 0; c < 3; ++c) candidate.image.background[c] = std::clamp(double(background[c]), 0.0, 1.0);
            changed = true;
        }
    }
    if (ImGui::CollapsingHeader("Lighting", ImGuiTreeNodeFlags_DefaultOpen)) {
        bool shaded = candidate.shading.has_value();
        if (ImGui::Checkbox("shading (Blinn-Phong)", &shaded)) {
            if (shaded) candidate.shading = PhongShading{};
            else candidate.shading.reset();
            changed = true;
        }
        if (candidate.shading) {
            PhongShading& s = *candidate.shading;
            changed |= slider("ambient", s.ambient, 0.0, 1.0);
            changed |= slider("diffuse", s.diffuse, 0.0, 1.0);
            changed |= slider("specular", s.specular, 0.0, 1.0);
            changed |= slider("shininess", s.shininess, 1.0, 200.0, "%.1f", true);
            changed |= ImGui::Checkbox("headlight", &s.headlight);
            if (!s.headlight) {
                float d[3] = {float(s.light_direction.x), float(s.light_direction.y), float(s.light_direction.z)};
                if (ImGui::SliderFloat3("light direction", d, -1.0f, 1.0f)) {
                    const glm::dvec3 v(d[0], d[1], d[2]);
                    const double length = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
                    if (length > 1e-6) {
                        s.light_direction = v / length;
                        changed = true;
                    }
                }
            }
        }
    }
    if (ImGui::CollapsingHeader("Scene", ImGuiTreeNodeFlags_DefaultOpen)) {
        ImGui::InputText("save to", &save_path_);
        if (ImGui::Button("Save scene")) save_scene(save_path_);
        ImGui::SameLine();
        if (ImGui::Button("Reset view")) {
            camera_->reset();
            last_change_ = Clock::now();
        }
        ImGui::InputText("load", &load_path_);
        if (ImGui::Button("Load scene")) load_scene_file(load_path_);
        ImGui::SameLine();
        if (ImGui::Button("Help (H)")) show_help_ = !show_help_;
    }
    ImGui::TextDisabled("%s", presenter_.description().c_str());
    ImGui::PopItemWidth();
    ImGui::End();
    if (changed) change_scene(std::move(candidate), "setting");
}

void ViewerApp::draw_help() {
    ImGui::SetNextWindowPos(ImVec2(viewport().x + 20 * ui_scale_, 20 * ui_scale_), ImGuiCond_Appearing);
    ImGui::Begin("Help: mouse and keys", &show_help_, ImGuiWindowFlags_AlwaysAutoResize);
    if (ImGui::BeginTable("bindings", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV)) {
        for (const Binding& b : bindings()) {
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(b.input);
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(b.action);
        }
        ImGui::EndTable();
    }
    ImGui::End();
}

void ViewerApp::render_volume(const Viewport& view) {
    const Camera camera = camera_->camera();
    ImageSettings settings = scene_.image;
    settings.width = view.pixel_width;
    settings.height = view.pixel_height;
    if (scene_.renderer == "cpu") {
        // Interacting: a mouse button held and the view or scene changed within the last 0.2 s.
        const bool interacting = ImGui::IsAnyMouseDown() && seconds_since(last_change_) < 0.2;
        wanted_generation_ = progressive_.request(camera, settings, interacting);
        if (auto frame = progressive_.take_frame()) {
            shown_ = std::move(frame->image);
            shown_divisor_ = frame->divisor;
            shown_generation_ = frame->generation;
            render_seconds_ = frame->seconds;
            setup_seconds_ = frame->setup_seconds;
            good_scene_ = scene_;
            presenter_.upload(shown_);
        }
        if (auto failure = progressive_.error()) {
            // The CPU raycaster refused the scene: back to the last one that rendered.
            show_error("cpu: " + *failure);
            scene_ = good_scene_;
            progressive_.set_scene(std::make_shared<const Scene>(scene_));
        }
        return;
    }
    if (!gl_renderer_) return;
    const bool same_view = gl_camera_.position == camera.position && gl_camera_.look_at == camera.look_at &&
                           gl_camera_.up == camera.up && gl_camera_.height == camera.height &&
                           gl_camera_.fov_y == camera.fov_y && gl_camera_.projection == camera.projection;
    if (!gl_dirty_ && same_view && gl_width_ == settings.width && gl_height_ == settings.height) return;
    try {
        RenderStats stats;
        GlRenderStats gl_stats;
        shown_ = gl_renderer_->render(camera, settings, &stats, &gl_stats);
        render_seconds_ = stats.seconds;
        setup_seconds_ = gl_stats.upload_seconds;
        shown_divisor_ = 1;
    } catch (const Error& e) {
        // A renderer that fails to draw (e.g. out of GL memory) is dropped; the scene is shown with the CPU one.
        show_error(scene_.renderer + ": " + e.what() + " (switched to the cpu renderer)");
        gl_renderer_.reset();
        window_.make_current();
        Scene candidate = scene_;
        candidate.renderer = "cpu";
        change_scene(std::move(candidate), "renderer cpu");
        return;
    }
    window_.make_current();
    gl_dirty_ = false;
    gl_camera_ = camera;
    gl_width_ = settings.width;
    gl_height_ = settings.height;
    presenter_.upload(shown_);
}

bool ViewerApp::volume_ready(const Viewport& view) const {
    if (shown_.width() != view.pixel_width || shown_.height() != view.pixel_height) return false;
    if (scene_.renderer == "cpu")
        return progressive_.finished() && shown_divisor_ == 1 && shown_generation_ == wanted_generation_;
    return !gl_dirty_;
}

void ViewerApp::step_script(const Viewport& view) {
    if (next_action_ >= script_.size()) return;
    const ScriptAction& action = script_[next_action_];
    const std::string where = options_.script->string() + ": [" + std::to_string(next_action_) + "] " + action.action;
    if (action.at && seconds_since(start_) < *action.at) return;
    if (error_unconsumed_ && action.action != "expect_error")
        throw Error(where + ": an earlier action failed: " + error_.value_or("?"));
    if (action.action == "wait") {
        if (!action_started_) action_started_ = Clock::now();
        if (seconds_since(*action_started_) < action.a) return;
    }
    if (action.action == "screenshot" || action.action == "screenshot_window" || action.action == "save_scene") {
        // Deterministic output: wait for the full-quality frame of the current view and size.
        if (!action_started_) action_started_ = Clock::now();
        if (!volume_ready(view)) {
            if (seconds_since(*action_started_) > screenshot_timeout_seconds)
                throw Error(where + ": the full-quality frame did not arrive in " +
                            std::to_string(int(screenshot_timeout_seconds)) + " s");
            return;
        }
    }
    action_started_.reset();
    ++next_action_;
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
            TransferFunctionPoint point = name == "add_tf_point" ? TransferFunctionPoint{*a.value, glm::dvec3(1.0), 0.0}
                                                                 : edited[a.index];
            if (name == "add_tf_point") {
                const glm::dvec4 at = candidate.transfer_function.evaluate(*a.value);
                point.rgb = glm::dvec3(at);
                point.alpha = at.a;
            }
            if (a.value) point.value = *a.value;
            if (a.alpha) point.alpha = *a.alpha;
            if (a.rgb) point.rgb = *a.rgb;
            if (name == "add_tf_point") {
                const auto position = std::upper_bound(edited.begin(), edited.end(), point.value,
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
        change_scene(std::move(candidate), name);
    } else if (name == "renderer") set_renderer(a.text);
    else if (name == "classification") set_classification(a.text);
    else if (name == "shading") set_shading(a.on);
    else if (name == "help") show_help_ = a.on;
    else if (name == "set") {
        try {
            change_scene(scene_with_override(a.text, a.json_value), "set " + a.text);
        } catch (const Error& e) {
            show_error(e.what());
        }
    } else if (name == "load_scene") load_scene_file(a.text);
    else if (name == "import_preset") import_preset(a.text, a.name);
    else if (name == "export_preset") export_preset(a.text, a.name);
    else if (name == "resize") glfwSetWindowSize(window_.window(), a.width, a.height);
    else if (name == "screenshot") screenshot_volume(a.text);
    else if (name == "screenshot_window") window_screenshot_ = a.text;
    else if (name == "save_scene") save_scene(a.text);
    else if (name == "quit") quit_ = true;
    last_change_ = Clock::now() - std::chrono::seconds(1);  // a scripted change is not a drag
}

int ViewerApp::run() {
    start_ = Clock::now();
    while (!quit_ && !glfwWindowShouldClose(window_.window())) {
        // Idle without a script: wait for events instead of spinning, but wake to show refined frames.
        if (script_.empty() || next_action_ >= script_.size()) glfwWaitEventsTimeout(0.03);
        else glfwPollEvents();
        if (auto lost = presenter_.context_lost()) throw Error(*lost);
        int framebuffer_width = 0, framebuffer_height = 0;
        glfwGetFramebufferSize(window_.window(), &framebuffer_width, &framebuffer_height);
        if (framebuffer_width <= 0 || framebuffer_height <= 0) continue;  // minimised: nothing to draw into

        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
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

} // namespace

int run_viewer(const ViewerOptions& options) {
    // Everything that can be checked before a window opens is: a bad scene or script is one line and exit 1.
    std::vector<ScriptAction> script;
    if (options.script) script = read_script(*options.script);
    Scene scene = load_scene(options.scene, options.overrides);
    ViewerApp app(options, std::move(scene), std::move(script));
    return app.run();
}

} // namespace volren::viewer
