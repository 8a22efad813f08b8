#pragma once
// The render plan: the stages a scene needs, derived from the scene before anything is computed
// (docs/effects.md). A stage the scene does not call for does not run and allocates nothing.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <volren/core/sampling_budget.h>
#include <volren/core/scene.h>

namespace volren {

/// One stage of the plan: whether it runs, why (or why not), and the memory it is expected to hold.
struct PlannedStage {
    std::string name;  ///< "load", "value_range", "float_conversion", "gradients", "classification_table",
                       ///< "preclassification", "macrocells", "preintegration_table", "light_volume",
                       ///< "cut", "gradient_opacity_table", "shading", "compositing"
    bool runs = false;
    bool per_frame = false;  ///< recomputed every frame (it depends on the view)
    std::string why;         ///< why the scene needs it, or why it does not run
    std::uint64_t estimated_bytes = 0;
};

/// Stages to run even though the scene does not need them: for tests that show a skipped stage changes nothing.
struct StageForcing {
    bool gradients = false;
    bool macrocells = false;       ///< build them even when the transfer function has no transparent range
    bool light_volume = false;     ///< build one (headlight, or the shading's light) even without shadows
    bool shading = false;          ///< shade samples although the optical model has no emission
    bool colour_channels = false;  ///< composite three channels although every colour is grey
    /// Not a stage: march with the CPU's scalar reference kernel where its SIMD packet kernel would (tests compare
    /// the two).
    bool scalar_kernel = false;
};

struct RenderPlan {
    std::vector<PlannedStage> stages;  ///< in the order they run
    double step = 0.5;                 ///< voxels
    std::string step_reason;
    double early_termination = 0.99;  ///< the scene's, or (sampling.max_error) the choice's
    Classification classification = Classification::post;
    /// Set when the scene gives sampling.max_error: the step and classification above are its choice.
    std::optional<SamplingChoice> sampling_choice;
    // The decisions the renderers follow.
    bool gradients = false;
    bool macrocells = false;
    bool light_volume = false;
    bool light_volume_per_frame = false;  ///< a headlight moves with the camera
    bool shading = false;                 ///< per sample, or (pre-classified) per voxel
    int colour_channels = 3;              ///< composited colour channels: 3, 1 (grey) or 0 (absorption, opacity only)

    const PlannedStage* stage(std::string_view name) const;
};

/// The plan for a scene whose volume is loaded.
RenderPlan make_render_plan(const Scene& scene, const StageForcing& forcing = {});

/// The plan as `volren plan` prints it: one line per stage.
std::string describe(const RenderPlan& plan);

}  // namespace volren
