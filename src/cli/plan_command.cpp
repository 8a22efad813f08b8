// volren plan: the stages a scene's render will run, why, and their estimated memory (docs/effects.md).

#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <volren/core/render_plan.h>
#include <volren/core/scene_file.h>
#include <volren/cpu/raycaster.h>

#include "commands.h"
#include "memory_option.h"
#include "sampling_json.h"

namespace volren::cli {

namespace {
struct PlanArguments {
    std::string scene;
    std::vector<std::string> overrides;
    bool json = false;
    std::string max_memory;
};

int run_plan(const PlanArguments& arguments) {
    LoadOptions load_options;
    if (!arguments.max_memory.empty()) load_options.max_memory_bytes = parse_memory_size(arguments.max_memory);
    const Scene scene = load_scene(arguments.scene, arguments.overrides, load_options);
    // With sampling.max_error the CPU raycaster measures the step (its sampling pilot): the plan printed is the one
    // a render would follow, so the raycaster is prepared (set-up and pilot run, no frame is rendered).
    const RenderPlan plan = scene.sampling_max_error && scene.renderer == RendererKind::cpu ? CpuRaycaster(scene).plan()
                                                                                            : make_render_plan(scene);
    if (!arguments.json) {
        std::cout << arguments.scene << ": optics " << to_string(scene.optics) << ", renderer "
                  << to_string(scene.renderer) << "\n"
                  << describe(plan);
        return 0;
    }
    nlohmann::json stages = nlohmann::json::array();
    for (const PlannedStage& stage : plan.stages)
        stages.push_back({{"name", stage.name},
                          {"runs", stage.runs},
                          {"per_frame", stage.per_frame},
                          {"why", stage.why},
                          {"estimated_bytes", stage.estimated_bytes}});
    nlohmann::json line = {{"scene", arguments.scene},
                           {"optics", std::string(to_string(scene.optics))},
                           {"classification", std::string(to_string(plan.classification))},
                           {"step", plan.step},
                           {"step_reason", plan.step_reason},
                           {"colour_channels", plan.colour_channels},
                           {"stages", stages}};
    if (plan.sampling_choice) line["sampling"] = sampling_choice_json(*plan.sampling_choice);
    std::cout << line.dump() << std::endl;
    return 0;
}
}  // namespace

Action add_plan_command(CLI::App& app) {
    auto arguments = std::make_shared<PlanArguments>();
    CLI::App* command =
        app.add_subcommand("plan", "Print the render plan of a scene: each stage, whether it runs, why, its memory");
    command->add_option("scene", arguments->scene, "Scene JSON file (docs/scene-format.md)")->required();
    command
        ->add_option("--set", arguments->overrides,
                     "Override one scene value, key.path=value (value as JSON or a bare word); repeatable")
        ->take_all();
    command->add_flag("--json", arguments->json,
                      "One JSON line: scene, optics, classification, step, step_reason, colour_channels, stages "
                      "(name, runs, per_frame, why, estimated_bytes), and with sampling.max_error a sampling object "
                      "(the chosen step and classification, the estimated error and the reason)");
    command->add_option("--max-memory", arguments->max_memory,
                        "Largest volume to load, bytes or with a K/M/G suffix (default: half of physical memory)");
    return [arguments] { return run_plan(*arguments); };
}

}  // namespace volren::cli
