#pragma once
// Internal to the viewer: the window's state and behaviour, one class whose methods live in three files:
// viewer_app.cpp (the scene and its renderer, commands, input, the frame loop), viewer_panel.cpp (the control and
// help panels) and viewer_script_runner.cpp (--script actions).

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <volren/core/renderer.h>
#include <volren/core/scene.h>
#include <volren/core/stopwatch.h>
#include <volren/gl/presenter.h>

#include "camera_controller.h"
#include "glfw_context.h"
#include "histogram.h"
#include "progressive_renderer.h"
#include "transfer_function_editor.h"
#include "viewer_app.h"
#include "viewer_script.h"

namespace volren::viewer {

using volren::Clock;
using volren::seconds_since;

inline constexpr float panel_width = 400.0f;  // screen units, times the content scale
inline constexpr double screenshot_timeout_seconds = 300.0;
inline constexpr double error_timeout_seconds = 60.0;
inline const glm::vec3 window_colour(0.12f, 0.12f, 0.14f);

// The part of the window the volume image fills, in screen units and in framebuffer pixels.
struct Viewport {
    float x = 0, y = 0, width = 1, height = 1;  ///< screen units (ImGui's coordinates)
    int pixel_width = 1, pixel_height = 1;      ///< framebuffer pixels: the size the renderer draws at
};
class ViewerApp {
public:
    ViewerApp(const ViewerOptions& options, Scene scene, std::vector<ScriptAction> script)
        : options_(options),
          window_(options.width, options.height, "volren view: " + options.scene.string()),
          presenter_(window_),
          progressive_(options.threads),
          script_(std::move(script)) {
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
        try {
            install_scene(std::move(scene), true);
        } catch (...) {
            shutdown();  // the destructor does not run for a constructor that throws
            throw;
        }
    }

    ~ViewerApp() { shutdown(); }

    int run();

private:
    void shutdown() {
        gl_view_.renderer.reset();
        ImGui_ImplOpenGL3_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
    }

    // --- the scene and its renderer ---
    /// A newly loaded scene: the initial one throws when its renderer refuses it; a later one shows the error.
    void install_scene(Scene scene, bool initial);
    /// Checks the candidate against its renderer's capabilities (renderer_capabilities.h) and the volume, then
    /// makes its renderer; false (the error shown, the scene kept) when refused.
    bool change_scene(Scene candidate, const std::string& what);
    /// A candidate that differs from scene_ in its transfer functions alone: the renderer takes them
    /// (Renderer::set_transfer_functions) without preparing the volume again; a change of kind makes a new one.
    bool change_transfer_functions(Scene candidate, const std::string& what);
    Scene scene_with_override(const std::string& key, const std::string& json_value) const;
    /// Rebuilds what the panel shows of the volume (its histograms, its time frame count) when scene_'s volume or
    /// gradient operator is not the one they were made from.
    void refresh_volume_facts();
    Scene saved_scene() const;
    void show_error(const std::string& message) {
        error_ = message;
        error_unconsumed_ = true;
    }

    // --- a frame ---
    Viewport viewport() const;
    void handle_input(const Viewport& view);
    void draw_panel();
    /// The panel's crop box and clip planes (world coordinates); true when the user changed them.
    bool edit_cut(CutRegion& cut) const;
    /// The gradient-opacity points' sliders; true when one moved.
    bool edit_gradient_opacity(GradientOpacity& function) const;
    /// A gradient magnitude for the sliders' scale: a quarter of the data's largest possible central difference.
    double gradient_slider_max() const;
    void draw_help();
    void render_volume(const Viewport& view);
    bool volume_ready(const Viewport& view) const;
    void step_script(const Viewport& view);
    void run_action(const ScriptAction& action, const Viewport& view);
    /// Replaces this frame's mouse and key input (after the GLFW backend set it) by the script's drag, click or
    /// key press, if any.
    void apply_synthetic_input();

    // --- commands shared by keys, panel and script ---
    void set_renderer(const std::string& name);
    void set_classification(const std::string& name);
    void set_shading(bool on);
    /// A scene key set as `volren render --set` does (the script's `set`; the panel's time slider sets volume.time):
    /// a key under "volume" loads the volume again; an error is shown and the scene stays.
    void set_scene_key(const std::string& key, const std::string& json_value);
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
    std::vector<ScriptAction> script_;

    Scene scene_;       ///< what is shown (volume loaded)
    Scene good_scene_;  ///< the last scene a renderer accepted: a failing change goes back to it
    std::unique_ptr<CameraController> camera_;
    TransferFunctionEditor editor_;

    /// What the panel shows of the volume, made again when the volume or the gradient operator changes.
    struct VolumeFacts {
        Histograms histograms;
        int time_frames = 1;                   ///< the volume file's time frames (time_frame_count); 1: no time slider
        std::shared_ptr<const Volume> volume;  ///< the volume they were made from
        GradientOperator gradient = GradientOperator::central;
    } facts_;

    /// The image in the window's texture and how it was made.
    struct ShownFrame {
        Image image;
        int divisor = 1;  ///< progressive refinement's level (1: full resolution)
        std::uint64_t generation = 0, wanted_generation = 0;
        double render_seconds = 0.0, setup_seconds = 0.0;
    } shown_;

    /// The GL renderer when scene_'s is one (the CPU's is progressive_'s), and the view it last drew.
    struct GlView {
        std::unique_ptr<Renderer> renderer;
        bool dirty = true;  ///< must draw again (view, scene or size changed)
        Camera camera;
        int width = 0, height = 0;
    } gl_view_;

    Clock::time_point last_change_ = Clock::now();
    float ui_scale_ = 1.0f;
    bool show_panel_ = true, show_help_ = false;
    std::optional<PhongShading> shading_switched_off_;  ///< the parameters shading had when last switched off
    std::optional<std::string> error_;
    bool error_unconsumed_ = false;
    std::string save_path_, preset_path_, preset_name_ = "volren", load_path_;
    int screenshots_taken_ = 0;
    std::optional<std::filesystem::path> window_screenshot_;

    // Mouse drag on the volume: which button started it.
    int drag_button_ = -1;

    /// The script being played.
    struct ScriptPlayback {
        Clock::time_point start = Clock::now();
        std::size_t next_action = 0;
        std::optional<Clock::time_point> action_started;
        /// A scripted drag or click: the mouse state of each coming frame (position, button down), consumed one
        /// per frame; the script waits until it is played.
        struct MouseFrame {
            ImVec2 position;
            bool down;
        };
        std::vector<MouseFrame> mouse;
        /// A scripted key press: down for one frame, then up (ImGui sees a press), with these modifiers.
        struct KeyFrame {
            int key;
            bool down, ctrl, shift;
        };
        std::vector<KeyFrame> keys;
        int button = 0;
        bool shift = false;
    } playback_;
    bool quit_ = false;
};

}  // namespace volren::viewer
