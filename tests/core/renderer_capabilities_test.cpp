// The capability table: what each renderer can render, as the parser, the CLI, `volren plan` and the viewer see it.
#include <gtest/gtest.h>

#include <volren/core/error.h>
#include <volren/core/renderer_capabilities.h>
#include <volren/core/scene_file.h>

#include "support/capability_grid.h"

namespace volren {
namespace {

TEST(RendererKind, NamesRoundTrip) {
    for (RendererKind kind : all_renderer_kinds)
        EXPECT_EQ(parse_renderer_kind(to_string(kind)), kind);
    EXPECT_FALSE(parse_renderer_kind("vtk"));
    EXPECT_FALSE(needs_gl_context(RendererKind::cpu));
    EXPECT_TRUE(needs_gl_context(RendererKind::glray));
}

// The table written out independently, from docs/scene-format.md's renderer section: what each renderer renders.
bool documented_support(const test::CapabilityCase& c, RendererKind kind) {
    const bool post = c.classification == Classification::post;
    const bool preintegrated = c.classification == Classification::preintegrated;
    // No renderer: a pre-integration table over two scalars, MIP of anything but one post-classified scalar,
    // emission with the emission-absorption table, shadows without emission.
    if (preintegrated && c.two_dimensional) return false;
    if (c.optics == Optics::maximum_intensity && (!post || c.two_dimensional)) return false;
    if (c.optics == Optics::emission && preintegrated) return false;
    if (c.shadows && (c.optics == Optics::absorption || c.optics == Optics::maximum_intensity)) return false;
    const bool texture_filter = c.filter == Filter::nearest || c.filter == Filter::trilinear;
    switch (kind) {
    case RendererKind::cpu: return true;
    case RendererKind::gl2d: return texture_filter && post && !c.two_dimensional && !c.shadows;
    case RendererKind::gl3d: return texture_filter && (post || preintegrated);
    case RendererKind::glray:
        // emission_absorption and the blend modes (of the grid's four models: maximum_intensity).
        return (post || preintegrated) && c.filter != Filter::catmull_rom &&
               (c.optics == Optics::emission_absorption || c.optics == Optics::maximum_intensity);
    }
    return false;
}

TEST(RendererCapabilities, AgreeWithTheDocumentedTable) {
    int supported = 0;
    for (const test::CapabilityCase& c : test::capability_grid()) {
        const Scene scene = test::capability_scene(c);
        for (RendererKind kind : all_renderer_kinds) {
            const auto unsupported = unsupported_setting(scene, kind);
            EXPECT_EQ(!unsupported, documented_support(c, kind))
                << to_string(kind) << " " << c.name() << ": " << (unsupported ? unsupported->message() : "supported");
            supported += !unsupported;
            if (unsupported) {
                // The reason names a scene key and says why in words.
                EXPECT_FALSE(unsupported->key.empty());
                EXPECT_GT(unsupported->reason.size(), 10u);
                EXPECT_THROW(require_supported(scene, kind), Error);
            }
        }
    }
    // Of the 256 combinations, per renderer as documented_support enumerates them: cpu 136, gl3d 28, glray 21,
    // gl2d 8. A count, so that a grid that silently lost its cases fails too.
    EXPECT_EQ(supported, 136 + 28 + 21 + 8);
}

TEST(RendererCapabilities, AStepTooSmallForTheVolumeIsRefusedOnceItIsLoaded) {
    Scene scene =
        test::capability_scene({Classification::post, Filter::trilinear, Optics::emission_absorption, false, false});
    scene.sampling.step = 1e-7;  // 12 voxels' diagonal over 1e-7: 2e8 samples
    const auto cpu = unsupported_setting(scene, RendererKind::cpu);
    ASSERT_TRUE(cpu);
    EXPECT_EQ(cpu->message(),
              "sampling.step: 1e-07 voxels would take more than 1e8 samples per ray through this volume");
    // gl3d draws a polygon per slice: its bound is lower (ray_sampling.h, max_slices_per_frame).
    scene.sampling.step = 1e-4;  // 2e5 slices
    EXPECT_FALSE(unsupported_setting(scene, RendererKind::cpu));
    const auto gl3d = unsupported_setting(scene, RendererKind::gl3d);
    ASSERT_TRUE(gl3d);
    EXPECT_EQ(gl3d->message(), "sampling.step: 0.0001 voxels would take more than 1e5 slices through this volume");
    EXPECT_FALSE(unsupported_setting(scene, RendererKind::gl2d)) << "gl2d draws one slice per voxel layer";
    scene.gl.interpolate_slices = true;
    EXPECT_TRUE(unsupported_setting(scene, RendererKind::gl2d)) << "unless it interpolates slices at the step";
    scene.volume.reset();
    EXPECT_FALSE(unsupported_setting(scene, RendererKind::gl3d)) << "judged only once the volume is loaded";
}

TEST(RendererCapabilities, ACropBoxBesideTheVolumeIsRefusedOnceItIsLoaded) {
    Scene scene =
        test::capability_scene({Classification::post, Filter::trilinear, Optics::emission_absorption, false, false});
    const glm::dvec3 low = scene.volume->world_bounds_min(), high = scene.volume->world_bounds_max();
    scene.cut.crop = CropBox{low + 0.25 * (high - low), high + glm::dvec3(5.0)};
    for (const RendererKind kind : {RendererKind::cpu, RendererKind::gl2d, RendererKind::gl3d, RendererKind::glray})
        EXPECT_FALSE(unsupported_setting(scene, kind)) << "a crop box overlapping the volume renders on every renderer";
    scene.cut.crop = CropBox{high + glm::dvec3(1.0, -1.0, -1.0), high + glm::dvec3(9.0)};  // beside it along x
    const auto beside = unsupported_setting(scene, RendererKind::cpu);
    ASSERT_TRUE(beside);
    EXPECT_EQ(beside->key, "crop");
    EXPECT_NE(beside->reason.find("does not overlap the volume's bounds"), std::string::npos) << beside->reason;
    scene.volume.reset();
    EXPECT_FALSE(unsupported_setting(scene, RendererKind::cpu)) << "judged only once the volume is loaded";
}

TEST(RendererCapabilities, TheParserRefusesWhatTheScenesRendererCannotRender) {
    const std::string scene = R"({"volume": {"generate": "sphere"},
        "transfer_function": {"points": [{"value": 0, "alpha": 0}, {"value": 255, "alpha": 1}]},
        "classification": "pre", "renderer": "glray"})";
    try {
        parse_scene(scene, "glray_pre.json");
        FAIL() << "glray has no pre-classification";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(),
                     "glray_pre.json: classification: 'pre' is not available in glray, which classifies "
                     "every sample (use post or preintegrated)");
    }
    // The same scene for a renderer that can render it parses.
    const std::vector<std::string> overrides{"renderer=cpu"};
    EXPECT_EQ(parse_scene(scene, "glray_pre.json", overrides).renderer, RendererKind::cpu);
}

}  // namespace
}  // namespace volren
