#pragma once
// Reading and writing volumes: raw files, NRRD, MetaImage, VTK XML image data, NIfTI and DICOM series.
//
// Every loader validates before it allocates: header fields, dims (positive, no overflow), the data size against
// the file size and against LoadOptions::max_memory_bytes. Any problem throws volren::Error with a one-line
// message that starts with the file's path.

#include <cstdint>
#include <filesystem>
#include <string>

#include <glm/vec3.hpp>

#include <volren/core/volume.h>

namespace volren {

enum class Endian { little, big };

struct LoadOptions {
    /// Largest volume (in bytes of voxel data) a loader will allocate; see default_memory_budget().
    std::uint64_t max_memory_bytes = default_memory_budget();

    /// The frame (0-based) to read from a time series (a 4D NIfTI or NRRD; see time_frame_count()); only that
    /// frame is read. -1 (none chosen): a time series is refused, naming its frame count. A frame past the
    /// file's last (any frame but 0 for a 3D file) is refused.
    int time_frame = -1;
    /// The SeriesInstanceUID to read from a DICOM directory holding several series (the scene's
    /// "volume": {"series": UID}); empty: the directory must hold one series. Only a directory may be given one.
    std::string dicom_series;

    /// Read a file whose voxels lie uncompressed in it (voxel_file.h) in place, brick by brick, even when it fits
    /// the budget (load_scene_volume_into); otherwise only a file over the budget is.
    bool read_in_place = false;
    /// The brick size (voxels per axis, a power of two from 8 to 512) of a volume read in place.
    int brick_size = 32;

    /// Half of the physical memory: a volume, its gradients and render buffers must fit together.
    static std::uint64_t default_memory_budget();
};

/// A headerless raw file: everything about the layout comes from the caller.
struct RawVolumeDescription {
    std::filesystem::path path;
    glm::ivec3 dims{0};
    ScalarType type = ScalarType::uint8;
    glm::dvec3 spacing{1.0};
    glm::dvec3 origin{0.0};
    Endian endian = Endian::little;
    std::uint64_t offset = 0;  ///< bytes of header to skip
};

/// Loads a raw file. The file must hold exactly offset + dims*type_size bytes.
Volume load_raw(const RawVolumeDescription& description, const LoadOptions& options = {});

/// Loads a volume, choosing the reader from the path: .nrrd/.nhdr (NRRD), .mha/.mhd (MetaImage), .vti (VTK XML
/// image data), .nii/.nii.gz (NIfTI-1 or NIfTI-2), or a directory (a DICOM series).
Volume load_volume(const std::filesystem::path& path, const LoadOptions& options = {});

/// How many time frames a volume file holds, from its header alone: dim[4] of a 4D NIfTI, the size of a 4D
/// NRRD's time or list axis, 1 for any other file (every other format is 3D). Throws volren::Error as load_volume
/// does for a missing file or a bad header.
int time_frame_count(const std::filesystem::path& path);

/// Writes a NRRD file (attached header, raw encoding, little-endian) that load_volume reads back exactly.
void save_nrrd(const Volume& volume, const std::filesystem::path& path);

/// Writes headerless voxel data in native (little-endian) order.
void save_raw(const Volume& volume, const std::filesystem::path& path);

}  // namespace volren
