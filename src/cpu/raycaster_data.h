#pragma once
// Internal: what a CpuRaycaster prepares once per scene, read by every frame.

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include <glm/vec3.hpp>

#include <volren/core/classification_tables.h>
#include <volren/core/cut_region.h>
#include <volren/core/prepared_volume.h>
#include <volren/core/scene.h>
#include <volren/core/transfer_function_2d.h>
#include <volren/cpu/raycaster.h>

#include "kernel_choice.h"
#include "light_volume.h"
#include "macrocells.h"
#include "reconstruction.h"

namespace volren {
namespace cpu {

/// The per-sample opacity correction of the pre-classified pipelines, 1 - (1 - alpha)^k for the step ratio
/// k = step_world / opacity_unit_distance (corrected_opacity in float, per sample; Lacroute 1995), computed
/// exactly as -expm1(k log1p(-alpha)) for every sample. A table of (1 - (1 - a)^k) / a interpolated linearly was
/// used before; for k < 1 its slope is infinite at a = 1 (k = 1/16, a = 0.9999 gave 0.756 instead of 0.438) and it
/// missed its stated 1e-6 well below that too, so it is gone: the exact form costs a log1p and an expm1 per
/// sample, 9% more instructions per pre-classified frame (docs/robustness.md).
class OpacityRatio {
public:
    OpacityRatio() = default;
    explicit OpacityRatio(double step_ratio) : step_ratio_(static_cast<float>(step_ratio)) {}
    /// The corrected opacity for alpha in (0, 1], always in [0, 1]; alpha >= 1 stays opaque (no -inf * k).
    float corrected(float alpha) const {
        if (alpha >= 1.0f) return 1.0f;
        return opacity_over(alpha, step_ratio_);
    }

private:
    float step_ratio_ = 1.0f;
};

/// Associated (opacity-weighted) colour and opacity per voxel: RGBA for "pre", (luminance, alpha) for "pre_grey".
struct PreclassifiedVolume {
    std::vector<glm::vec4> rgba;
    std::vector<glm::vec2> grey;
};

}  // namespace cpu

class CpuRaycasterData {
public:
    /// Prepares the volume (value range, float copy, gradients) and then the classification (prepare_classification).
    explicit CpuRaycasterData(const Scene& scene, const StageForcing& forcing = {});

    Scene scene;  ///< the scene as this renderer renders it (its transfer functions the latest set)
    StageForcing forcing;
    RenderPlan plan;
    Optics optics = Optics::emission_absorption;
    bool shadows = false;  ///< samples read the light volume (a forced light volume alone is built, not read)

    std::shared_ptr<const Volume> volume;  ///< null for a volume read in place (bricks)
    /// Set instead of volume for a volume read in place: the scene's bricks, or this renderer's own when it needs
    /// other ghosts (a filter or gradient operator the scene's bricks were not made for).
    std::shared_ptr<const BrickedVolume> bricks;
    const VolumeGrid* volume_grid = nullptr;  ///< the grid of volume or bricks
    cpu::SampleGrid grid;
    glm::dvec3 spacing{1.0};
    glm::dvec3 origin{0.0};
    Classification classification = Classification::post;
    cpu::FilterKind filter_kind = cpu::FilterKind::trilinear;
    const cpu::CubicKernel* cubic = nullptr;
    std::optional<PhongShading> shading;  ///< only when the plan shades (an emissive model)
    double step_world = 0.0;
    float early_termination = 0.99f;
    bool jitter = false;
    /// The scene's crop box and clip planes as index-space half-spaces (cut_region.h); empty: no cut.
    std::vector<HalfSpace> cut;

    /// Value range, float copy of 16-bit data, gradients when the plan needs them (core/prepared_volume.h).
    std::optional<PreparedVolume> prepared;

    /// The scene's tables (include/volren/core/classification_tables.h); the pointers below are into it, for the
    /// kernels (null where the pipeline reads no such table).
    std::optional<ClassificationTables> tables;
    const ClassificationTable* table_1d = nullptr;        ///< post, 1D: colour and step-corrected opacity
    const ClassificationTable2D* table_2d = nullptr;      ///< post, 2D
    const PreintegrationTable* preintegration = nullptr;  ///< preintegrated
    const ClassificationTable* base_table_1d = nullptr;   ///< pre, pre_grey, light volume: uncorrected opacity
    const ClassificationTable2D* base_table_2d = nullptr;
    /// With gradient opacity (post, pre, pre_grey): the factor each sample's or voxel's opacity is modulated by.
    const GradientOpacityTable* gradient_opacity = nullptr;
    cpu::OpacityRatio opacity_ratio;                        ///< pre, pre_grey
    std::optional<cpu::PreclassifiedVolume> preclassified;  ///< pre without shading: built once
    cpu::MacrocellGrid macrocells;                          ///< empty unless the plan builds macrocells
    std::optional<cpu::LightVolume> light_volume;           ///< shadows towards a fixed light: built once
    int light_stride = 1;
    std::vector<StageMeasurement> volume_stages;          ///< the set-up stages of the volume that ran
    std::vector<StageMeasurement> classification_stages;  ///< those of the latest classification
    std::vector<StageMeasurement> stages;                 ///< both, in order

    cpu::KernelChoice kernel;  ///< the packet kernel or the scalar one (packet_march.h)

    double setup_seconds = 0.0;
    SetupBreakdown setup_breakdown;

    const float* float_voxels() const { return prepared->float_voxels(); }
    /// When shading or classifying by gradient magnitude.
    const std::vector<glm::vec3>& gradients() const { return prepared->gradients(); }
    /// The gradients as the kernels index them: null for a volume read in place or without gradients.
    const glm::vec3* gradient_voxels() const {
        return prepared && prepared->has_gradients() ? prepared->gradients().data() : nullptr;
    }
    bool pre_classified() const {
        return classification == Classification::pre || classification == Classification::pre_grey;
    }
    /// Shaded pre-classification depends on the view (two-sided normals, the highlight), and so does one with a
    /// headlight's shadows: it runs per frame.
    bool needs_per_frame_preclassification() const {
        return pre_classified() && (shading.has_value() || (shadows && plan.light_volume_per_frame));
    }
    /// New transfer functions of the same kind (checked by CpuRaycaster): the plan is made again for them, the
    /// tables, light volume, pre-classified voxels and macrocell classification rebuilt; the values and gradients
    /// are kept (computed now only if the new plan needs gradients the old one did not).
    void set_transfer_functions(const TransferFunction1D& function,
                                const std::optional<TransferFunction2D>& function_2d,
                                const std::optional<GradientOpacity>& gradient_opacity);
    /// Re-samples a post-classified scene: a new step (voxels) and early-termination threshold (>= 1: off), with the
    /// step-corrected table rebuilt and everything else (voxels, gradients, macrocells, light volume) kept. The
    /// sampling pilot (sampling_pilot.h) renders the scene at several steps this way.
    void set_sampling(double step_voxels, double early_termination_threshold);
    /// The light volume for a light in direction to_light (unit, world), from the voxels' unit-distance opacity.
    cpu::LightVolume build_light_volume(const glm::dvec3& to_light) const;
    /// The base (uncorrected) colour and opacity of voxel n, for pre-classification.
    glm::vec4 base_classification(std::size_t n) const;

private:
    /// Value range, float copy and (when the plan needs them) gradients.
    void prepare_volume();
    /// Tables, light volume, pre-classified voxels and the macrocells' classification, for function_1d/2d.
    void prepare_classification();
    /// The kernels' pointers into tables.
    void point_at_tables();
};

}  // namespace volren
