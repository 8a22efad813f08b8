#pragma once
// What a frame cost and did, as every renderer reports it (`volren render --stats`).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace volren {

/// Where a renderer's one-time set-up went, in seconds.
struct SetupBreakdown {
    double gradients = 0.0;          ///< gradient operator over the volume (shading, gradient-magnitude functions)
    double tables = 0.0;             ///< classification, 2D and pre-integration tables
    double preclassification = 0.0;  ///< pre / pre_grey without shading (shaded ones classify per frame)
    double macrocells = 0.0;         ///< empty-space skipping's min-max grid and its classification
};

/// A stage of the render plan that ran, as measured.
struct StageMeasurement {
    std::string name;  ///< as in the plan (PlannedStage::name)
    double seconds = 0.0;
    std::uint64_t bytes = 0;  ///< memory the stage's result holds
    bool per_frame = false;
};

/// What the OpenGL renderers report beside the common figures.
struct GlFrameStats {
    int slices_drawn = 0;         ///< gl2d, gl3d; 0 for glray (its sample counts are in RenderStats)
    std::string framebuffer;      ///< rgba8, rgba16f or rgba32f
    std::string context;          ///< how the context was made
    std::string gl_renderer;      ///< GL_RENDERER
    std::string gl_version;       ///< GL_VERSION
    double upload_seconds = 0.0;  ///< textures and tables, once per renderer
    /// The shader variant: gl2d/gl3d their #defines (e.g. "SHADING EMISSION") or "base"; glray its configuration,
    /// e.g. "post 1d trilinear phong skipping early-termination".
    std::string variant;
    int light_buffer_size = 0;  ///< gl3d with shadows: the light buffer's side in texels (shadows.quality); else 0
    int non_finite_channels =
        0;  ///< channels read back as NaN or Inf (shown as 0 in the image): 0 unless a shader errs
};

/// A volume read in place (bricked_volume.h): what its brick cache did, in all so far (cpu).
struct BrickCacheStats {
    int brick_size = 0;
    std::uint64_t loads = 0;      ///< bricks read (and gradient bricks computed)
    std::uint64_t hits = 0;       ///< pins served by a resident brick
    std::uint64_t evictions = 0;  ///< bricks dropped to stay within the budget
    std::uint64_t peak_resident_bytes = 0;
    std::uint64_t budget_bytes = 0;
};

struct RenderStats {
    double seconds = 0.0;        ///< the frame, excluding set-up (per-frame pre-classification included)
    double setup_seconds = 0.0;  ///< once per renderer: the sum of setup below and conversions (GL: uploads)
    SetupBreakdown setup;
    double classify_seconds = 0.0;      ///< per frame: pre-classification that depends on the view (headlight), else 0
    std::uint64_t rays = 0;             ///< rays that entered the volume (cpu, glray)
    std::uint64_t samples = 0;          ///< samples (or, pre-integrated, segments) classified (cpu, glray)
    std::uint64_t samples_skipped = 0;  ///< lattice samples passed over by empty-space skipping
    std::uint64_t rays_terminated_early = 0;  ///< rays stopped by the early-termination threshold
    int threads = 0;
    /// cpu: the kernel that marched the rays, e.g. "packets of 8 rays (AVX2)" or "scalar (<why>)", and its lanes
    /// (rays per packet; 1 for the scalar kernel).
    std::string kernel;
    int lanes = 1;
    /// Every stage of the plan that ran: the renderer's set-up ones, then this frame's (per_frame), in order.
    std::vector<StageMeasurement> stages;
    std::optional<GlFrameStats> gl;         ///< set by the OpenGL renderers
    std::optional<BrickCacheStats> bricks;  ///< set by the CPU renderer for a volume read in place
};

}  // namespace volren
