// VTI interoperability: files that VTK's own Python writer wrote at test time (make_vtk_files.py, the ctest fixture
// interop.vtk_files), read by volren: the active Scalars after a gradient array (issue 20, item 4), every voxel's
// value 3i + 5j + 7k + 100, the spacing, and the world point of several voxels as VTK's
// TransformIndexToPhysicalPoint computed it (Direction honoured). Without the files every case is SKIPPED.

#include <volren/core/volume_io.h>

#include <filesystem>
#include <fstream>
#include <optional>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path files_dir = VOLREN_INTEROP_VTK_DIR;

TEST(VtkInterop, VtiFilesWrittenByVtkReadVoxelForVoxelAndLandWhereVtkPlacesThem) {
    std::ifstream file(files_dir / "manifest.json");
    if (!file)
        GTEST_SKIP() << "no " << (files_dir / "manifest.json") << ": python3-vtk9 is missing (see ctest's "
                     << "interop.vtk_files)";
    const json manifest = json::parse(file);
    ASSERT_GE(manifest.size(), 4u);
    for (const json& entry : manifest) {
        SCOPED_TRACE(entry["file"].get<std::string>());
        const volren::Volume volume = volren::load_volume(files_dir / entry["file"].get<std::string>());
        const glm::ivec3 dims(entry["dims"][0], entry["dims"][1], entry["dims"][2]);
        ASSERT_EQ(volume.dims(), dims);
        EXPECT_EQ(volume.type(), volren::ScalarType::uint16);
        EXPECT_EQ(volume.spacing(), glm::dvec3(entry["spacing"][0], entry["spacing"][1], entry["spacing"][2]));
        for (int k = 0; k < dims.z; ++k)
            for (int j = 0; j < dims.y; ++j)
                for (int i = 0; i < dims.x; ++i)
                    ASSERT_EQ(volume.value(i, j, k), 3.0 * i + 5.0 * j + 7.0 * k + 100.0) << i << "," << j << "," << k;
        for (const json& voxel : entry["voxels"]) {
            const glm::ivec3 v(voxel["index"][0], voxel["index"][1], voxel["index"][2]);
            const glm::dvec3 world(voxel["world"][0], voxel["world"][1], voxel["world"][2]);
            EXPECT_EQ(volume.value(v.x, v.y, v.z), voxel["value"].get<double>());
            // VTK writes Direction in decimal (to about 16 digits) and volren snaps it to the nearest rotation:
            // 1e-9 of a 10-unit offset is far above that rounding and far below any wrong axis (whole voxels).
            EXPECT_LT(glm::length(volume.world_position(v.x, v.y, v.z) - world), 1e-9)
                << "voxel " << v.x << "," << v.y << "," << v.z;
        }
    }
}

}  // namespace
