// The VTK-backed reader leaves VTK's process-wide settings as it found them (io_vtk.cpp, QuietVtk): an application
// that uses VTK itself keeps its warnings.
#include <filesystem>

#include <gtest/gtest.h>
#include <vtkObject.h>

#include <volren/core/error.h>
#include <volren/core/volume_io.h>

namespace volren {
namespace {

const std::filesystem::path vti_seeds = std::filesystem::path(VOLREN_SOURCE_DIR) / "tests/fuzz/corpus/vti";

TEST(VtkGlue, ReadingAFileLeavesVtksWarningSettingAsItWas) {
    for (int setting : {1, 0}) {
        vtkObject::SetGlobalWarningDisplay(setting);
        const Volume volume = load_volume(vti_seeds / "valid_aligned.vti");
        EXPECT_GT(volume.voxel_count(), 0u);
        EXPECT_EQ(vtkObject::GetGlobalWarningDisplay(), setting) << "after a good file";
        // A file VTK's reader itself refuses (a cut one): its error is reported, and the setting still restored.
        const std::filesystem::path cut = std::filesystem::path(testing::TempDir()) / "cut.vti";
        std::filesystem::copy_file(vti_seeds / "valid_aligned.vti", cut,
                                   std::filesystem::copy_options::overwrite_existing);
        std::filesystem::resize_file(cut, std::filesystem::file_size(cut) / 2);
        EXPECT_THROW(load_volume(cut), Error);
        EXPECT_EQ(vtkObject::GetGlobalWarningDisplay(), setting) << "after a refused file";
    }
}

}  // namespace
}  // namespace volren
