#pragma once
// Converting any readable volume into an uncompressed NRRD, streaming where the input allows, so that a volume
// larger than the memory budget can be read in place afterwards (voxel_file.h, bricked_volume.h).

#include <cstdint>
#include <filesystem>
#include <string>

#include <glm/vec3.hpp>

#include <volren/core/volume.h>
#include <volren/core/volume_io.h>

namespace volren {

/// What a conversion did.
struct ConversionReport {
    glm::ivec3 dims{0};
    ScalarType type = ScalarType::uint8;
    /// "streamed in place" (an uncompressed file, copied slab by slab from its mapping), "inflated as a stream"
    /// (a gzip NRRD or compressed MetaImage), or "loaded whole" (every other format, within the budget).
    std::string method;
    /// The largest buffer the conversion held: a slab, the inflation window, or the whole volume.
    std::uint64_t buffer_bytes = 0;
};

/// Writes input's voxels (a file or DICOM directory load_volume reads, with options' time frame and series) to
/// output, a raw-encoded little-endian .nrrd with the same dims, type and placement, holding no more than
/// options.max_memory_bytes of voxels at once where the input streams (uncompressed or gzip/zlib NRRD and
/// MetaImage files); other formats are loaded whole, so they must fit the budget (load_volume's error names it).
/// Throws volren::Error naming the file for a bad input, a write failure, or output not ending in .nrrd.
ConversionReport convert_to_nrrd(const std::filesystem::path& input, const std::filesystem::path& output,
                                 const LoadOptions& options = {});

}  // namespace volren
