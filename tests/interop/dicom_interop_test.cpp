// DICOM written by other libraries (pydicom and GDCM's Python binding: tests/interop/make_dicom_series.py, run by
// ctest as this suite's fixture) read by volren and checked voxel for voxel and in their world placement. The
// expected values come from the script's own inputs (its manifest.json: the formula's terms, the positions it
// wrote), never from volren. Without the script's Python modules every case is skipped, not passed.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <volren/core/error.h>
#include <volren/cpu/raycaster.h>
#include <volren/core/scene.h>
#include <volren/core/scene_file.h>
#include <volren/core/volume.h>
#include <volren/core/volume_io.h>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using volren::ScalarType;
using volren::Volume;

const fs::path cases_dir = VOLREN_INTEROP_DICOM_DIR;

// The manifest, or the reason the fixture skipped (a missing Python module).
struct Manifest {
    json data;
    std::string skipped;
};
const Manifest& manifest() {
    static const Manifest loaded = [] {
        Manifest m;
        std::ifstream skipped(cases_dir / "skipped.txt");
        if (skipped) {
            std::getline(skipped, m.skipped);
            return m;
        }
        std::ifstream file(cases_dir / "manifest.json");
        if (file) m.data = json::parse(file);
        return m;
    }();
    return loaded;
}

#define REQUIRE_MANIFEST()                                                                                     \
    do {                                                                                                       \
        if (!manifest().skipped.empty()) GTEST_SKIP() << manifest().skipped;                                   \
        ASSERT_FALSE(manifest().data.is_null())                                                                \
            << (cases_dir / "manifest.json") << " is missing: the interop.dicom_generate fixture did not run"; \
    } while (0)

glm::dvec3 vec3(const json& v) {
    return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

std::string error_of(const fs::path& path, const volren::LoadOptions& options = {}) {
    try {
        volren::load_volume(path, options);
    } catch (const volren::Error& e) {
        return e.what();
    }
    return "";
}

void expect_refusal(const json& expected) {
    const fs::path folder = cases_dir / expected["folder"].get<std::string>();
    const std::string message = error_of(folder);
    ASSERT_FALSE(message.empty()) << folder << " loaded; a refusal was expected";
    EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
    EXPECT_EQ(message.rfind(folder.string(), 0), 0u) << "does not start with the path: " << message;
    for (const auto& part : expected["error"])
        EXPECT_NE(message.find(part.get<std::string>()), std::string::npos)
            << "no '" << part.get<std::string>() << "' in: " << message;
}

// Checks a loaded volume against the case the script wrote.
void expect_case(const json& c, const Volume& volume) {
    const json& dims_json = manifest().data["dims"];
    int slices = 0;
    if (c.contains("files"))
        for (const auto& file : c["files"])
            slices += file.get<std::string>().empty() ? 0 : 1;
    const glm::ivec3 dims(dims_json[0].get<int>(), dims_json[1].get<int>(), slices);
    ASSERT_EQ(volume.dims(), dims);
    EXPECT_EQ(volren::to_string(volume.type()), c["type"].get<std::string>());

    const glm::dvec3 row(c["orientation"][0], c["orientation"][1], c["orientation"][2]);
    const glm::dvec3 column(c["orientation"][3], c["orientation"][4], c["orientation"][5]);
    const double sx = c["pixel_spacing"][0], sy = c["pixel_spacing"][1], gap = c["gap"];
    // The script writes decimal strings of 10 or more significant digits (values below 1000 mm): 1e-6 mm is far
    // above their rounding and far below any axis or sign mistake.
    constexpr double position_tolerance = 1e-6;
    EXPECT_NEAR(volume.spacing().x, sx, position_tolerance);
    EXPECT_NEAR(volume.spacing().y, sy, position_tolerance);
    EXPECT_NEAR(volume.spacing().z, gap, position_tolerance);
    // Direction columns: row cosine (i), column cosine (j), their cross product (k). The cosines carry the same
    // decimal-string rounding; 1e-6 is also Volume::set_direction's orthonormality tolerance.
    const glm::dmat3 direction = volume.direction();
    const glm::dvec3 normal = glm::cross(row, column);
    for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(direction[0][a], row[a], 1e-6) << "i axis, component " << a;
        EXPECT_NEAR(direction[1][a], column[a], 1e-6) << "j axis, component " << a;
        EXPECT_NEAR(direction[2][a], normal[a], 1e-6) << "k axis, component " << a;
    }
    const json& positions = c["positions"];
    EXPECT_LT(glm::length(volume.origin() - vec3(positions[0])), position_tolerance);
    // World placement, PS3.3 C.7.6.2.1.1 eq. 1: P(i, j) = ImagePositionPatient + i * sx * row + j * sy * column
    // for the pixel in column i, row j of the slice at rank k.
    for (const glm::ivec3 v : {glm::ivec3(0, 0, 0), glm::ivec3(dims.x - 1, 0, 0), glm::ivec3(0, dims.y - 1, 0),
                               glm::ivec3(0, 0, dims.z - 1), glm::ivec3(dims - 1), glm::ivec3(3, 2, dims.z / 2)}) {
        const glm::dvec3 expected = vec3(positions[v.z]) + double(v.x) * sx * row + double(v.y) * sy * column;
        EXPECT_LT(glm::length(volume.world_position(v.x, v.y, v.z) - expected), position_tolerance)
            << "voxel " << v.x << "," << v.y << "," << v.z;
    }

    // Values: stored 3i + 5j + 7k + base + offset, rescaled once (PS3.3 C.11.1.1.2: slope * stored + intercept).
    const double slope = c["slope"], intercept = c["intercept"];
    const double base = manifest().data["base"].get<double>() + c["offset"].get<double>();
    int mismatches = 0;
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i) {
                const double expected = (3.0 * i + 5.0 * j + 7.0 * k + base) * slope + intercept;
                // Integer types hold the value exactly; float32 to its rounding (2^-24 relative).
                const double tolerance = volume.type() == ScalarType::float32 ? 1e-6 * std::abs(expected) : 0.0;
                if (std::abs(volume.value(i, j, k) - expected) > tolerance && ++mismatches <= 5)
                    ADD_FAILURE() << "voxel " << i << "," << j << "," << k << ": " << volume.value(i, j, k)
                                  << ", expected " << expected;
            }
    EXPECT_EQ(mismatches, 0);
}

class DicomInteropCase : public ::testing::TestWithParam<std::string> {};

TEST_P(DicomInteropCase, ReadsVoxelsAndPlacement) {
    REQUIRE_MANIFEST();
    const json& c = manifest().data["cases"][GetParam()];
    ASSERT_TRUE(c.is_object()) << GetParam() << " is not in the manifest";
    const fs::path folder = cases_dir / c["folder"].get<std::string>();
    if (c.contains("error")) return expect_refusal(c);
    volren::LoadOptions options;
    // The multi-series folder's cases name their series.
    if (c["folder"] == "multi_series") options.dicom_series = c["series_uid"];
    expect_case(c, volren::load_volume(folder, options));
}

INSTANTIATE_TEST_SUITE_P(Written, DicomInteropCase,
                         ::testing::Values("axial", "sagittal", "coronal", "oblique", "ct_intercept", "ct_slope2",
                                           "fractional_slope", "signed", "wide_slope", "ts_rle", "ts_jpeg_lossless",
                                           "ts_jpeg_ls", "ts_jpeg2000", "ts_deflate", "ts_big_endian", "missing_slice",
                                           "gantry_tilt", "multi_a", "multi_b", "enhanced", "classic_multiframe"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

TEST(DicomInterop, SeveralSeriesAreListedWithHowToPickOne) {
    REQUIRE_MANIFEST();
    expect_refusal(manifest().data["multi_series"]);
}

TEST(DicomInterop, UnknownSeriesUidListsTheSeriesThere) {
    REQUIRE_MANIFEST();
    volren::LoadOptions options;
    options.dicom_series = "1.2.3.999";
    const std::string message = error_of(cases_dir / "multi_series", options);
    EXPECT_NE(message.find("no DICOM series 1.2.3.999"), std::string::npos) << message;
    EXPECT_NE(message.find(manifest().data["cases"]["multi_b"]["series_uid"].get<std::string>()), std::string::npos)
        << message;
}

TEST(DicomInterop, SceneSeriesFieldPicksTheSeries) {
    REQUIRE_MANIFEST();
    const json& c = manifest().data["cases"]["multi_b"];
    const json scene = {{"volume", {{"path", (cases_dir / "multi_series").string()}, {"series", c["series_uid"]}}},
                        {"transfer_function", {{"points", {{{"value", 0}, {"alpha", 0}}}}}}};
    const volren::Scene parsed = volren::parse_scene(scene.dump(), cases_dir / "scene.json");
    expect_case(c, volren::load_scene_volume(parsed.volume_source));
}

TEST(DicomInterop, UndecodableTransferSyntaxIsNamed) {
    REQUIRE_MANIFEST();
    expect_refusal(manifest().data["undecodable"]);
}

TEST(DicomInterop, ColourIsRefused) {
    REQUIRE_MANIFEST();
    expect_refusal(manifest().data["colour"]);
}

TEST(DicomInterop, MemoryBudgetIsCheckedBeforeDecoding) {
    REQUIRE_MANIFEST();
    volren::LoadOptions options;
    options.max_memory_bytes = 1000;  // the 7x6x5 series needs 210 voxels x (2 stored + 4 output) bytes
    const std::string message = error_of(cases_dir / "ts_jpeg2000", options);
    EXPECT_NE(message.find("memory budget"), std::string::npos) << message;
}

// The same anatomy read from the DICOM series and from the NIfTI files nibabel wrote from it (in the series' voxel
// order with ITK's RAS affine, and reoriented to RAS+, which flips i and j): every DICOM voxel's world position
// holds the same value in each NIfTI, and the three render the same image from one world camera (issue 20,
// item 3's "renders identically").
TEST(DicomInterop, TheSameAnatomyFromDicomAndNiftiRendersIdentically) {
    REQUIRE_MANIFEST();
    if (!manifest().data.contains("same_anatomy")) GTEST_SKIP() << "nibabel is missing (python3-nibabel)";
    const json& same = manifest().data["same_anatomy"];
    const auto dicom =
        std::make_shared<const Volume>(volren::load_volume(cases_dir / same["series"].get<std::string>()));
    volren::Scene scene;
    scene.transfer_function.points = {
        {100.0, {0.2, 0.3, 0.9}, 0.0}, {130.0, {0.9, 0.6, 0.3}, 0.3}, {171.0, {1.0, 0.9, 0.8}, 0.9}};
    scene.shading = volren::PhongShading{};
    scene.shading->headlight = false;
    scene.shading->light_direction = glm::normalize(glm::dvec3(0.3, -0.8, 0.5));
    scene.sampling.step = 0.25;
    scene.sampling.early_termination = 1.0;
    scene.image = {64, 64, {0.0, 0.0, 0.0}};
    scene.volume = dicom;
    scene.camera = volren::resolve_camera(scene);  // one world camera, fitted to the DICOM volume, for all three
    const volren::Image expected = volren::render_cpu(scene);
    const auto covered = std::count_if(expected.pixels().begin(), expected.pixels().end(),
                                       [](const glm::vec4& p) { return p.a > 0.1f; });
    EXPECT_GT(covered, 64 * 64 / 20) << "the view must see the volume, or any placement would compare equal";
    for (const json& name : same["nifti"]) {
        SCOPED_TRACE(name.get<std::string>());
        const auto nifti = std::make_shared<const Volume>(volren::load_volume(cases_dir / name.get<std::string>()));
        const glm::ivec3 d = dicom->dims();
        for (int k = 0; k < d.z; ++k)
            for (int j = 0; j < d.y; ++j)
                for (int i = 0; i < d.x; ++i) {
                    // The NIfTI voxel at this DICOM voxel's world point: its index from the NIfTI's own placement.
                    const glm::dvec3 index =
                        (nifti->to_frame(dicom->world_position(i, j, k)) - nifti->origin()) / nifti->spacing();
                    const glm::ivec3 n(glm::round(index));
                    // NIfTI-1 stores its affine in float32: 1e-4 voxel covers that rounding, a wrong axis is whole
                    // voxels off.
                    ASSERT_LT(glm::length(index - glm::dvec3(n)), 1e-4) << i << "," << j << "," << k;
                    ASSERT_EQ(nifti->value(n.x, n.y, n.z), dicom->value(i, j, k)) << i << "," << j << "," << k;
                }
        volren::Scene other = scene;
        other.volume = nifti;
        const volren::Image image = volren::render_cpu(other);
        double worst = 0.0;
        for (std::size_t p = 0; p < image.pixels().size(); ++p)
            for (int c = 0; c < 4; ++c)
                worst = std::max(worst, double(std::abs(image.pixels()[p][c] - expected.pixels()[p][c])));
        std::printf("%s: max difference %.2e\n", name.get<std::string>().c_str(), worst);
        // The float32 affine moves the box by about 1e-6 mm (bounds agree to 2e-6): far below 1e-3 per channel,
        // which a mirrored or unturned volume exceeds by hundreds of times.
        EXPECT_LT(worst, 1e-3);
    }
}

}  // namespace
