#include <algorithm>
#include <chrono>
#include <filesystem>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <volren/core/bricked_volume.h>
#include <volren/core/error.h>
#include <volren/core/image.h>
#include <volren/core/renderer.h>
#include <volren/core/scene_file.h>
#include <volren/core/stopwatch.h>
#include <volren/renderers/make_renderer.h>
#if VOLREN_WITH_GL
#include <volren/gl/context.h>
#endif

#include "commands.h"
#include "memory_option.h"
#include "progress_bar.h"
#include "sampling_json.h"

namespace volren::cli {

namespace {
struct RenderArguments {
    std::string scene;
    std::string output;
    std::string renderer;
    std::vector<std::string> overrides;
    bool stats = false;
    bool quiet = false;
    int threads = 0;
    int repeat = 1;
    std::string max_memory;
    std::string gl_context;
    std::string cpu_kernel = "packets";
    bool read_in_place = false;
    int brick_size = 32;
};

/// Renders `repeat` frames with one prepared renderer and keeps the median frame's statistics: one frame's time
/// is noisy on a shared machine, and the set-up is paid once, as in an interactive session.
template <typename RenderFrame>
Image render_repeated(int repeat, RenderStats& stats, std::vector<double>& frame_seconds, RenderFrame&& render_frame) {
    Image image;
    std::vector<RenderStats> runs;
    for (int run = 0; run < repeat; ++run) {
        RenderStats run_stats;
        image = render_frame(run_stats);
        runs.push_back(run_stats);
        frame_seconds.push_back(run_stats.seconds);
    }
    std::vector<RenderStats> sorted = runs;
    std::sort(sorted.begin(), sorted.end(),
              [](const RenderStats& a, const RenderStats& b) { return a.seconds < b.seconds; });
    stats = sorted[sorted.size() / 2];
    return image;
}

int run_render(const RenderArguments& arguments) {
    const auto load_start = Clock::now();
    std::vector<std::string> overrides = arguments.overrides;
    if (!arguments.renderer.empty()) overrides.push_back("renderer=" + arguments.renderer);
    LoadOptions load_options;
    if (!arguments.max_memory.empty()) load_options.max_memory_bytes = parse_memory_size(arguments.max_memory);
    load_options.read_in_place = arguments.read_in_place;
    if ((arguments.brick_size & (arguments.brick_size - 1)) != 0)
        throw Error("--brick-size: " + std::to_string(arguments.brick_size) +
                    " is not a power of two (8, 16, 32, ... 512)");
    load_options.brick_size = arguments.brick_size;
    // Checked before any work: a typo in the output name or an option should not cost a load and a render.
#if VOLREN_WITH_GL
    std::optional<GlContextKind> context_kind;
    if (!arguments.gl_context.empty()) {
        context_kind = parse_gl_context_kind(arguments.gl_context);
        if (!context_kind)
            throw Error("--gl-context: unknown context '" + arguments.gl_context + "' (use egl or osmesa)");
    }
#else
    if (!arguments.gl_context.empty())
        throw Error("--gl-context: this build has no OpenGL backend (VOLREN_WITH_GL=OFF)");
#endif
    std::string extension = std::filesystem::path(arguments.output).extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(), ::tolower);
    if (extension != ".png" && extension != ".exr")
        throw Error(arguments.output + ": unsupported image format (use .png or .exr)");
    const Scene scene = load_scene(arguments.scene, overrides, load_options);
    const double load_seconds = seconds_since(load_start);
    StageForcing cpu_forcing;
    cpu_forcing.scalar_kernel = arguments.cpu_kernel == "scalar";
    if (cpu_forcing.scalar_kernel && scene.renderer != RendererKind::cpu)
        throw Error("--cpu-kernel: the " + std::string(to_string(scene.renderer)) +
                    " renderer has no CPU kernels (only the cpu renderer has)");

    ProgressBar progress(!arguments.quiet);
    RenderOptions options;
    options.threads = arguments.threads;
    options.progress = [&progress](double fraction) { progress.update(fraction); };
    RenderStats stats;
    std::vector<double> frame_seconds;
    Image image;
    nlohmann::json gl_fields;
    nlohmann::json sampling_fields;
    try {
#if VOLREN_WITH_GL
        // The GL renderers draw into a headless context (EGL, else OSMesa), made before the renderer and outliving it.
        std::unique_ptr<GlContext> context;
        if (needs_gl_context(scene.renderer)) context = create_gl_context(context_kind);
        const std::unique_ptr<Renderer> renderer = make_renderer(scene, context.get(), cpu_forcing);
#else
        const std::unique_ptr<Renderer> renderer = make_renderer(scene, nullptr, cpu_forcing);
#endif
        const RenderPlan& plan = renderer->plan();
        sampling_fields = plan.sampling_choice
                              ? sampling_choice_json(*plan.sampling_choice)
                              : nlohmann::json{{"step", plan.step},
                                               {"classification", std::string(to_string(plan.classification))},
                                               {"reason", plan.step_reason}};
        const Camera camera = resolve_camera(scene);
        image = render_repeated(arguments.repeat, stats, frame_seconds, [&](RenderStats& run_stats) {
            return renderer->render(camera, scene.image, options, &run_stats);
        });
        if (stats.gl) {
            const GlFrameStats& gl = *stats.gl;
            gl_fields = {{"slices", gl.slices_drawn},   {"framebuffer", gl.framebuffer},
                         {"context", gl.context},       {"gl_renderer", gl.gl_renderer},
                         {"gl_version", gl.gl_version}, {"upload_seconds", gl.upload_seconds},
                         {"variant", gl.variant},       {"light_buffer", gl.light_buffer_size}};
        }
    } catch (const Error& e) {
        // Settings that only fail when rendering (a degenerate camera, an impossible step) belong to the scene.
        throw Error(arguments.scene + ": " + e.what());
    }
    write_image(image, arguments.output);

    if (arguments.stats) {
        const nlohmann::json line = {{"renderer", std::string(to_string(scene.renderer))},
                                     {"seconds", stats.seconds},
                                     {"frame_seconds", frame_seconds},
                                     {"load_seconds", load_seconds},
                                     {"setup_seconds", stats.setup_seconds},
                                     {"rays", stats.rays},
                                     {"samples", stats.samples},
                                     {"samples_skipped", stats.samples_skipped},
                                     {"rays_terminated_early", stats.rays_terminated_early},
                                     {"classify_seconds", stats.classify_seconds},
                                     {"setup",
                                      {{"gradients_seconds", stats.setup.gradients},
                                       {"tables_seconds", stats.setup.tables},
                                       {"preclassification_seconds", stats.setup.preclassification},
                                       {"macrocells_seconds", stats.setup.macrocells}}},
                                     {"classification", std::string(to_string(scene.classification))},
                                     {"width", image.width()},
                                     {"height", image.height()},
                                     {"threads", stats.threads},
                                     {"output", arguments.output}};
        nlohmann::json full = line;
        if (!stats.kernel.empty()) {
            full["kernel"] = stats.kernel;
            full["lanes"] = stats.lanes;
        }
        if (stats.bricks) {
            const BrickCacheStats& bricks = *stats.bricks;
            full["bricks"] = {{"brick_size", bricks.brick_size},
                              {"loads", bricks.loads},
                              {"hits", bricks.hits},
                              {"evictions", bricks.evictions},
                              {"peak_resident_bytes", bricks.peak_resident_bytes},
                              {"budget_bytes", bricks.budget_bytes}};
        }
        full["optics"] = std::string(to_string(scene.optics));
        nlohmann::json stages = nlohmann::json::array();
        for (const StageMeasurement& stage : stats.stages)
            stages.push_back({{"name", stage.name},
                              {"seconds", stage.seconds},
                              {"bytes", stage.bytes},
                              {"per_frame", stage.per_frame}});
        full["stages"] = stages;
        if (!gl_fields.is_null()) full["gl"] = gl_fields;
        if (!sampling_fields.is_null()) full["sampling"] = sampling_fields;
        std::cout << full.dump() << std::endl;
    }
    return 0;
}
}  // namespace

Action add_render_command(CLI::App& app) {
    auto arguments = std::make_shared<RenderArguments>();
    CLI::App* command = app.add_subcommand("render", "Render a scene file to a PNG (8-bit) or EXR (float RGBA) image");
    command->add_option("scene", arguments->scene, "Scene JSON file (docs/scene-format.md)")->required();
    command->add_option("-o,--output", arguments->output, "Output image, .png or .exr")->required();
    command->add_option("--renderer", arguments->renderer, "Override the scene's renderer: cpu, gl2d, gl3d or glray");
    command->add_option("--gl-context", arguments->gl_context,
                        "GL renderers: egl or osmesa (default: EGL when it gives a context, else OSMesa)");
    command
        ->add_option("--set", arguments->overrides,
                     "Override one scene value, key.path=value (value as JSON or a bare word); repeatable")
        ->take_all();
    command->add_flag(
        "--stats", arguments->stats,
        "Print one JSON line: renderer, classification, seconds, frame_seconds, load_seconds, setup_seconds, "
        "classify_seconds, "
        "setup (split), rays, samples, samples_skipped, rays_terminated_early, width, height, threads, output, "
        "kernel and lanes (cpu), "
        "optics, stages (each plan stage that ran: name, seconds, bytes, per_frame), "
        "and for GL renderers gl (slices, framebuffer, context, gl_renderer, gl_version, upload_seconds, variant, "
        "light_buffer)");
    command->add_option("--threads", arguments->threads, "Worker threads (default: all cores)")
        ->check(CLI::Range(0, 1024));
    command
        ->add_option("--repeat", arguments->repeat,
                     "Render the frame this many times with one prepared renderer; --stats reports the median frame "
                     "(seconds) and every frame's time (frame_seconds)")
        ->check(CLI::Range(1, 1000));
    command
        ->add_option("--cpu-kernel", arguments->cpu_kernel,
                     "cpu renderer: packets (the SIMD packet kernel wherever it renders the scene, the default) or "
                     "scalar (the reference kernel, for comparisons; the image is the same)")
        ->check(CLI::IsMember({"packets", "scalar"}));
    command->add_flag("-q,--quiet", arguments->quiet, "No progress bar");
    command->add_option("--max-memory", arguments->max_memory,
                        "Memory budget, bytes or with a K/M/G suffix (default: half of physical memory): a larger "
                        "volume is read in place, brick by brick, when its file is uncompressed (raw, NRRD, "
                        "MetaImage), else refused");
    command->add_flag("--read-in-place", arguments->read_in_place,
                      "Read an uncompressed volume file in place, in bricks cached within --max-memory, even when "
                      "it fits (the image is the same as loading it whole)");
    command
        ->add_option("--brick-size", arguments->brick_size,
                     "Voxels per axis of a brick of a volume read in place (a power of two, 8 to 512; default 32)")
        ->check(CLI::Range(8, 512));
    return [arguments] { return run_render(*arguments); };
}

}  // namespace volren::cli
