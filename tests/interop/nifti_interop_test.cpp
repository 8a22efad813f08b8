// NIfTI interoperability: files that nibabel wrote at test time (make_nifti_files.py, the ctest fixture
// interop.nifti_files), read by volren and compared with what nibabel reads back from them: every voxel, the
// spacing, and the world position of several voxels (nibabel's affine applied by nibabel, then taken from NIfTI's
// RAS world to volren's LPS one here). Without the files (nibabel or numpy missing) every case is SKIPPED.

#include <volren/core/volume_io.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <volren/core/error.h>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path files_dir = VOLREN_INTEROP_NIFTI_DIR;

// The manifest, or nullopt when the fixture did not write one (the cases then skip).
std::optional<json> manifest() {
    std::ifstream file(files_dir / "manifest.json");
    if (!file) return std::nullopt;
    return json::parse(file);
}

#define REQUIRE_MANIFEST(name)                                                                          \
    const std::optional<json> name = manifest();                                                        \
    if (!name)                                                                                          \
    GTEST_SKIP() << "no " << (files_dir / "manifest.json") << ": nibabel or numpy is missing (see the " \
                 << "output of ctest's interop.nifti_files)"

std::vector<double> read_values(const fs::path& path, std::size_t count) {
    std::vector<double> values(count);
    std::ifstream file(path, std::ios::binary);
    file.read(reinterpret_cast<char*>(values.data()), static_cast<std::streamsize>(count * sizeof(double)));
    EXPECT_EQ(static_cast<std::size_t>(file.gcount()), count * sizeof(double)) << path;
    return values;
}

std::string error_of(const fs::path& path, const volren::LoadOptions& options = {}) {
    try {
        volren::load_volume(path, options);
    } catch (const volren::Error& error) {
        return error.what();
    }
    return "";
}

// One frame against nibabel's values, voxel for voxel. nibabel gives float64; volren holds the stored type, or
// float32 for converted and scaled data, rounded once from the exact double: within half a float32 ulp,
// |x| 2^-24 (0 for the integer types, which float64 holds exactly).
void expect_values(const volren::Volume& volume, const json& entry, int frame) {
    const glm::ivec3 dims(entry["dims"][0], entry["dims"][1], entry["dims"][2]);
    ASSERT_EQ(volume.dims(), dims);
    const std::vector<double> expected =
        read_values(files_dir / entry["values"][frame].get<std::string>(), volume.voxel_count());
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i) {
                const double e = expected[volume.index(i, j, k)];
                ASSERT_NEAR(volume.value(i, j, k), e, std::abs(e) * 0x1p-24) << "voxel " << i << "," << j << "," << k;
            }
}

// Spacing and placement against nibabel's affine. Tolerances:
// - spacing: both sides take the norm of the same matrix columns in double, nibabel from the affine, volren from
//   the header's srow (or quaternion and pixdim, as nibabel does too): agreement to a few double ulps; 1e-9
//   relative leaves a wide margin without hiding a wrong field (the spacings differ by 0.6 and more).
// - world positions: volren snaps the direction to the nearest rotation. NIfTI-1 stores srow in float32 (2^-24
//   relative), so its columns can be off orthogonal by about 1e-7 and the snap moves a point of this 8.4 mm grid by
//   under 1e-6 mm; 1e-5 mm covers that, far below the 0.7 mm voxel a misplacement would move.
void expect_placement(const volren::Volume& volume, const json& entry) {
    for (int axis = 0; axis < 3; ++axis) {
        const double expected = entry["spacing"][axis];
        EXPECT_NEAR(volume.spacing()[axis], expected, expected * 1e-9) << "spacing axis " << axis;
    }
    for (const json& point : entry["points"]) {
        const glm::ivec3 ijk(point["ijk"][0], point["ijk"][1], point["ijk"][2]);
        // x_LPS = diag(-1, -1, 1) x_RAS: the conversion volren promises (docs/formats.md).
        const glm::dvec3 expected(-point["ras"][0].get<double>(), -point["ras"][1].get<double>(),
                                  point["ras"][2].get<double>());
        const glm::dvec3 actual = volume.world_position(ijk.x, ijk.y, ijk.z);
        for (int axis = 0; axis < 3; ++axis)
            EXPECT_NEAR(actual[axis], expected[axis], 1e-5)
                << "voxel " << ijk.x << "," << ijk.y << "," << ijk.z << " world axis " << axis;
    }
}

TEST(NiftiInterop, EveryVolumeMatchesNibabelVoxelForVoxelAndInTheWorld) {
    REQUIRE_MANIFEST(files);
    int checked = 0;
    for (const json& entry : (*files)["files"]) {
        if (entry.contains("error") || entry["frames"] != 1) continue;
        SCOPED_TRACE(entry["name"].get<std::string>());
        const volren::Volume volume = volren::load_volume(files_dir / entry["name"].get<std::string>());
        expect_values(volume, entry, 0);
        expect_placement(volume, entry);
        ++checked;
    }
    EXPECT_GE(checked, 9);
}

TEST(NiftiInterop, TimeSeriesNeedAFrameAndReadEach) {
    REQUIRE_MANIFEST(files);
    int checked = 0;
    for (const json& entry : (*files)["files"]) {
        if (entry.contains("error") || entry["frames"] == 1) continue;
        const std::string name = entry["name"];
        SCOPED_TRACE(name);
        const fs::path path = files_dir / name;
        const int frames = entry["frames"];
        EXPECT_EQ(volren::time_frame_count(path), frames);
        const std::string refusal = error_of(path);
        EXPECT_NE(refusal.find(name), std::string::npos) << refusal;
        EXPECT_NE(refusal.find(std::to_string(frames) + " frames"), std::string::npos) << refusal;
        EXPECT_NE(refusal.find("volume.time"), std::string::npos) << refusal;
        for (int frame = 0; frame < frames; ++frame) {
            volren::LoadOptions options;
            options.time_frame = frame;
            const volren::Volume volume = volren::load_volume(path, options);
            expect_values(volume, entry, frame);
            expect_placement(volume, entry);
        }
        volren::LoadOptions past;
        past.time_frame = frames;
        EXPECT_NE(error_of(path, past).find("volume.time = " + std::to_string(frames) + " is out of range"),
                  std::string::npos)
            << error_of(path, past);
        ++checked;
    }
    EXPECT_EQ(checked, 2);
}

TEST(NiftiInterop, ShearedAffinesAreRefusedInOneLine) {
    REQUIRE_MANIFEST(files);
    int checked = 0;
    for (const json& entry : (*files)["files"]) {
        if (!entry.contains("error")) continue;
        SCOPED_TRACE(entry["name"].get<std::string>());
        const std::string message = error_of(files_dir / entry["name"].get<std::string>());
        ASSERT_FALSE(message.empty()) << "no error";
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
        EXPECT_EQ(message.rfind((files_dir / entry["name"].get<std::string>()).string(), 0), 0u) << message;
        for (const json& word : entry["error"])
            EXPECT_NE(message.find(word.get<std::string>()), std::string::npos) << message;
        ++checked;
    }
    EXPECT_EQ(checked, 2);
}

// The suite exercises what it claims to: both versions, both file kinds, a qform-only file with qfac -1, scaling,
// the other byte order and converted types, so that a script change cannot quietly drop a case.
TEST(NiftiInterop, TheFilesCoverEveryCase) {
    REQUIRE_MANIFEST(files);
    std::set<std::string> covered;
    for (const json& entry : (*files)["files"]) {
        const std::string name = entry["name"];
        covered.insert("version " + std::to_string(entry["version"].get<int>()) +
                       (name.ends_with(".gz") ? " .nii.gz" : " .nii"));
        if (entry.contains("error")) continue;
        const json& header = entry["header"];
        if (header["sform_code"] == 0 && header["qform_code"] > 0 && header["qfac"] == -1.0) covered.insert("qfac -1");
        if (header["sform_code"] > 0 && header["qform_code"] > 0) covered.insert("sform and qform");
        if (header["scl_slope"] != 1.0 || header["scl_inter"] != 0.0)
            covered.insert("scaled version " + std::to_string(entry["version"].get<int>()));
        if (header["big_endian"]) covered.insert("big-endian");
    }
    for (const char* expected : {"version 1 .nii", "version 1 .nii.gz", "version 2 .nii", "version 2 .nii.gz",
                                 "qfac -1", "sform and qform", "scaled version 1", "scaled version 2", "big-endian"})
        EXPECT_TRUE(covered.contains(expected)) << expected;
}

}  // namespace
