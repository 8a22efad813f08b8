#pragma once
// NIfTI-1 header validation (internal): the 348-byte header is read and checked here, before vtkNIFTIImageReader
// allocates anything. Reference: nifti1.h of the NIfTI-1 standard (nifti.nimh.nih.gov/nifti-1).

#include <cstdint>
#include <filesystem>

#include <glm/vec3.hpp>

#include <volren/volume.h>
#include <volren/volume_io.h>

namespace volren::io {

struct NiftiHeader {
    glm::ivec3 dims{0};
    int datatype = 0;                        ///< nifti1.h DT_* code
    std::uint64_t source_bytes_per_voxel = 0;
    ScalarType type = ScalarType::uint8;     ///< what the volume holds (float32 when converting or scaling)
    bool apply_scaling = false;              ///< scl_slope/scl_inter are not the identity
    double slope = 1.0;
    double intercept = 0.0;
    glm::dvec3 spacing{1.0};
    glm::dvec3 origin{0.0};
};

/// Reads (through zlib, so .nii.gz works too) and validates the header; checks the size against the budget and,
/// for uncompressed files, against the file size.
NiftiHeader read_nifti_header(const std::filesystem::path& path, const LoadOptions& options);

} // namespace volren::io
