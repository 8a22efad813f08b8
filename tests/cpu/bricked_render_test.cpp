// A volume read in place (issue 17): the CPU raycaster reading bricks through the cache renders the same pixels,
// bit for bit, as with the whole volume in memory, for every pipeline, filter, optical model, voxel type, brick
// size and camera the bricked path takes, with a budget large enough to hold every brick and one small enough to
// evict bricks all through the frame; and the settings it does not take are refused in one line.
//
// The in-memory render is the independent reference here: it reads a flat array, not bricks, and is itself held
// to closed forms by the other CPU tests.

#include <volren/cpu/raycaster.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "support/image_checks.h"

#include <volren/core/error.h>
#include <volren/core/generators.h>
#include <volren/core/renderer_capabilities.h>
#include <volren/core/scene.h>
#include <volren/core/volume_io.h>

namespace volren {
namespace {

namespace fs = std::filesystem;

struct BrickCase {
    const char* name;
    ScalarType type;
    Classification classification = Classification::post;
    Optics optics = Optics::emission_absorption;
    Filter filter = Filter::trilinear;
    bool shaded = true;
    bool grey = false;
    bool perspective_inside = false;
    bool jitter = false;
    bool skipping = true;
    int brick_size = 16;
    std::uint64_t budget = 1u << 30;  ///< bytes; small ones force evictions within the frame
    bool cut = false;                 ///< a crop box and a clip plane (issue 18)
};

void PrintTo(const BrickCase& c, std::ostream* out) {
    *out << c.name;
}

class BrickedRender : public ::testing::TestWithParam<BrickCase> {};

// The volume file: the engine-like part (two materials, noise) at 40x36x30, not a multiple of any brick size.
fs::path volume_file(ScalarType type) {
    const fs::path directory = fs::temp_directory_path() / ("volren_bricked_render_" + std::to_string(::getpid()));
    fs::create_directories(directory);
    const fs::path path = directory / ("engine_" + std::string(to_string(type)) + ".nrrd");
    if (!fs::exists(path)) {
        GeneratorOptions options;
        options.dims = {40, 36, 30};
        options.type = type;
        options.spacing = {1.0, 0.9, 1.2};
        save_nrrd(generate("engine_like", options), path);
    }
    return path;
}

Scene scene_for(const BrickCase& c) {
    Scene scene;
    scene.volume_source = VolumeFromFile{volume_file(c.type), -1, ""};
    scene.classification = c.classification;
    scene.optics = c.optics;
    if (c.optics == Optics::isosurface) scene.isosurfaces.values = {120.0, 180.0};
    scene.filter = c.filter;
    scene.gradient = GradientOperator::sobel;
    if (c.grey) scene.transfer_function.points = {{0, {0, 0, 0}, 0}, {80, {0.5, 0.5, 0.5}, 0.0}, {200, {1, 1, 1}, 0.8}};
    else
        scene.transfer_function.points = {
            {0, {0, 0, 0}, 0}, {80, {0.8, 0.5, 0.3}, 0.0}, {120, {0.8, 0.5, 0.3}, 0.3}, {200, {1, 1, 0.9}, 0.9}};
    if (c.shaded) scene.shading = PhongShading{};
    scene.sampling.step = 0.4;
    scene.sampling.jitter = c.jitter;
    scene.sampling.empty_space_skipping = c.skipping;
    scene.image = {56, 48, {0.1, 0.1, 0.1}};
    if (c.cut) {
        scene.cut.crop = CropBox{{2.3, 1.9, 3.1}, {35.2, 28.4, 31.0}};
        scene.cut.clip_planes = {{{20.0, 15.0, 18.0}, glm::normalize(glm::dvec3(0.4, 0.6, -0.7))}};
    }
    if (c.perspective_inside) {
        Camera camera;
        camera.projection = Projection::perspective;
        camera.position = {20.0, 15.0, 18.0};  // inside the box (0..39, 0..31.5, 0..34.8)
        camera.look_at = {0.0, 0.0, 0.0};
        camera.up = {0.0, 0.0, 1.0};
        camera.fov_y = 70.0;
        scene.camera = camera;
    } else {
        scene.camera = OrbitView{35.0, 25.0, 1.2};
    }
    return scene;
}

TEST_P(BrickedRender, MatchesTheVolumeInMemoryBitForBit) {
    const BrickCase& c = GetParam();
    Scene in_memory = scene_for(c);
    load_scene_volume_into(in_memory);
    ASSERT_TRUE(in_memory.volume && !in_memory.bricked_volume);

    Scene in_place = scene_for(c);
    LoadOptions options;
    options.read_in_place = true;
    options.brick_size = c.brick_size;
    options.max_memory_bytes = c.budget;
    load_scene_volume_into(in_place, options);
    ASSERT_TRUE(in_place.bricked_volume && !in_place.volume);

    RenderOptions render_options;
    render_options.threads = 2;
    const Image expected = CpuRaycaster(in_memory).render(resolve_camera(in_memory), in_memory.image, render_options);
    RenderStats stats;
    const Image actual =
        CpuRaycaster(in_place).render(resolve_camera(in_place), in_place.image, render_options, &stats);
    ASSERT_TRUE(stats.bricks.has_value());
    EXPECT_LE(stats.bricks->peak_resident_bytes, c.budget);
    if (c.budget < (1u << 20)) {
        EXPECT_GT(stats.bricks->evictions, 0u) << "the small budget evicted nothing";
    }
    const bool same = std::memcmp(expected.pixels().data(), actual.pixels().data(),
                                  expected.pixels().size() * sizeof(glm::vec4)) == 0;
    EXPECT_TRUE(same) << "largest difference " << test::max_abs_difference(expected, actual) << "; "
                      << test::write_comparison_images(std::string("bricked_") + c.name, expected, actual, 64.0f);
    EXPECT_GT(stats.samples, 0u);
}

INSTANTIATE_TEST_SUITE_P(
    Pipelines, BrickedRender,
    ::testing::Values(
        BrickCase{"uint8_shaded", ScalarType::uint8}, BrickCase{"uint16_shaded", ScalarType::uint16},
        BrickCase{"int16_unshaded_grey", ScalarType::int16, Classification::post, Optics::emission_absorption,
                  Filter::trilinear, false, true},
        BrickCase{"float_shaded", ScalarType::float32},
        BrickCase{"preintegrated_shaded", ScalarType::uint8, Classification::preintegrated},
        BrickCase{"maximum_intensity", ScalarType::uint16, Classification::post, Optics::maximum_intensity,
                  Filter::trilinear, false},
        BrickCase{"minimum_intensity", ScalarType::uint16, Classification::post, Optics::minimum_intensity,
                  Filter::trilinear, false},
        BrickCase{"additive", ScalarType::uint8, Classification::post, Optics::additive, Filter::trilinear, false},
        BrickCase{"average_intensity", ScalarType::float32, Classification::post, Optics::average_intensity,
                  Filter::trilinear, false},
        BrickCase{"isosurface_shaded", ScalarType::uint16, Classification::post, Optics::isosurface},
        BrickCase{"absorption", ScalarType::uint8, Classification::post, Optics::absorption, Filter::trilinear, false},
        BrickCase{"emission", ScalarType::uint8, Classification::post, Optics::emission, Filter::trilinear, false},
        BrickCase{"nearest", ScalarType::uint8, Classification::post, Optics::emission_absorption, Filter::nearest},
        BrickCase{"catmull_rom", ScalarType::uint16, Classification::post, Optics::emission_absorption,
                  Filter::catmull_rom},
        BrickCase{"bspline_unshaded", ScalarType::float32, Classification::post, Optics::emission_absorption,
                  Filter::tricubic_bspline, false},
        BrickCase{"perspective_inside", ScalarType::uint8, Classification::post, Optics::emission_absorption,
                  Filter::trilinear, true, false, true},
        BrickCase{"jitter_no_skipping", ScalarType::uint8, Classification::post, Optics::emission_absorption,
                  Filter::trilinear, true, false, false, true, false},
        BrickCase{"bricks_of_8", ScalarType::uint16, Classification::post, Optics::emission_absorption,
                  Filter::trilinear, true, false, false, false, true, 8},
        // 400 KiB: a few bricks of 16^3 with their gradients (19^3 voxels: 14 KiB of uint16, 80 KiB of gradients)
        // per thread, far fewer than the frame crosses, so bricks are evicted and read again all through it.
        BrickCase{"small_budget", ScalarType::uint16, Classification::post, Optics::emission_absorption,
                  Filter::trilinear, true, false, false, false, true, 16, 400u << 10},
        BrickCase{"small_budget_preintegrated", ScalarType::uint8, Classification::preintegrated,
                  Optics::emission_absorption, Filter::trilinear, true, false, false, false, true, 16, 300u << 10},
        BrickCase{"cropped_and_clipped", ScalarType::uint16, Classification::post, Optics::emission_absorption,
                  Filter::trilinear, true, false, false, true, true, 16, 1u << 30, true},
        BrickCase{"cropped_and_clipped_preintegrated", ScalarType::uint8, Classification::preintegrated,
                  Optics::emission_absorption, Filter::trilinear, true, false, false, false, true, 16, 300u << 10,
                  true}),
    [](const ::testing::TestParamInfo<BrickCase>& info) { return std::string(info.param.name); });

Scene loaded_in_place(Scene scene, std::uint64_t budget = 1u << 30) {
    LoadOptions options;
    options.read_in_place = true;
    options.brick_size = 16;
    options.max_memory_bytes = budget;
    load_scene_volume_into(scene, options);
    return scene;
}

TEST(BrickedRender, TheSettingsTheBrickedPathDoesNotTakeAreRefusedInOneLine) {
    const Scene base = loaded_in_place(scene_for(BrickCase{"refusals", ScalarType::uint8}));
    auto reason = [&](auto edit, RendererKind kind = RendererKind::cpu) {
        Scene scene = base;
        edit(scene);
        const auto unsupported = unsupported_setting(scene, kind);
        return unsupported ? unsupported->message() : std::string("supported");
    };
    EXPECT_NE(reason([](Scene&) {}, RendererKind::glray).find("renders on renderer cpu only"), std::string::npos);
    EXPECT_NE(reason([](Scene& s) { s.classification = Classification::pre; }).find("classification"),
              std::string::npos);
    EXPECT_NE(reason([](Scene& s) { s.shadows = Shadows{}; }).find("shadows"), std::string::npos);
    EXPECT_EQ(reason([](Scene&) {}), "supported");
    // A budget that holds fewer bricks than the threads pin at once fails before the frame, naming the budget.
    const Scene tight = loaded_in_place(scene_for(BrickCase{"tight", ScalarType::uint16}), 120u << 10);
    RenderOptions options;
    options.threads = 2;
    try {
        (void)CpuRaycaster(tight).render(resolve_camera(tight), tight.image, options);
        ADD_FAILURE() << "a frame ran in a budget below two threads' bricks";
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find("raise --max-memory or lower --threads"), std::string::npos)
            << error.what();
    }
}

TEST(BrickedRender, AVolumeOverTheBudgetIsReadInPlaceAndOneUnderItIsLoaded) {
    Scene scene = scene_for(BrickCase{"automatic", ScalarType::uint16});
    LoadOptions options;
    options.brick_size = 16;
    options.max_memory_bytes = 40 * 36 * 30 * 2 - 1;  // one byte short of the voxels
    load_scene_volume_into(scene, options);
    EXPECT_TRUE(scene.bricked_volume && !scene.volume);
    options.max_memory_bytes = 40 * 36 * 30 * 2;
    load_scene_volume_into(scene, options);
    EXPECT_TRUE(scene.volume && !scene.bricked_volume);
}

}  // namespace
}  // namespace volren
