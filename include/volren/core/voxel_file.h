#pragma once
// A volume file read in place: where its voxels lie, a read-only mapping of them, and a NRRD written slab by slab.
//
// Uncompressed raw, NRRD and MetaImage files keep their voxels as one contiguous x-fastest block at a fixed offset;
// such a file need not be loaded whole: it is mapped and read brick by brick (bricked_volume.h), or streamed into
// another file (volren convert), never holding more than a budget in memory.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include <volren/core/volume.h>
#include <volren/core/volume_io.h>

namespace volren {

/// Where a file keeps its voxels, from its header alone.
struct VoxelFileLayout {
    std::filesystem::path path;       ///< the file as named (its header): every error names it
    std::filesystem::path data_path;  ///< the file holding the voxels: path itself, or a detached data file
    std::uint64_t data_offset = 0;    ///< byte of voxel (0,0,0) (of the chosen frame) in data_path
    glm::ivec3 dims{0};
    ScalarType type = ScalarType::uint8;
    Endian endian = Endian::little;
    glm::dvec3 spacing{1.0};
    glm::dvec3 origin{0.0};
    glm::dmat3 direction{1.0};  ///< as Volume::direction (orthonormal, checked by the reader)

    std::uint64_t size_bytes() const { return *volume_size_bytes(dims, type); }
};

/// The layout of a file whose voxels lie uncompressed in it: a raw-encoded NRRD (.nrrd, .nhdr) or an uncompressed
/// MetaImage (.mha, .mhd), checked as load_volume checks it (header, sizes, the data's length against the file's)
/// but never against the memory budget. std::nullopt for a file that must be decoded to be read: gzip or ascii
/// NRRD, compressed MetaImage, NIfTI, VTI, DICOM. Throws volren::Error for a bad header, as load_volume does.
std::optional<VoxelFileLayout> in_place_layout(const std::filesystem::path& path, const LoadOptions& options = {});
/// The layout of a headerless raw file (the file must hold exactly offset + the voxels, as load_raw requires).
VoxelFileLayout in_place_layout(const RawVolumeDescription& description);

/// A read-only mapping of a file's voxels. Reading touches pages of the file, which count as this process's
/// resident memory until release_pages() hands them back (they stay in the kernel's page cache).
class MappedVoxelFile {
public:
    /// Maps layout.data_path; throws volren::Error naming the file when it cannot be opened or mapped, or holds
    /// fewer bytes than the layout needs (truncated).
    explicit MappedVoxelFile(VoxelFileLayout layout);
    ~MappedVoxelFile();
    MappedVoxelFile(const MappedVoxelFile&) = delete;
    MappedVoxelFile& operator=(const MappedVoxelFile&) = delete;

    const VoxelFileLayout& layout() const { return layout_; }
    /// Voxel (0,0,0), in the file's byte order (layout().endian).
    const std::byte* voxels() const { return voxels_; }
    /// Throws volren::Error naming the file and offset when the file no longer holds the voxel bytes
    /// [first_byte, end_byte) (it was truncated after it was opened: reading the mapping would raise SIGBUS).
    void check_holds(std::uint64_t first_byte, std::uint64_t end_byte) const;
    /// Drops every mapped page from this process's resident set; later reads fault them back in.
    void release_pages() const;

private:
    VoxelFileLayout layout_;
    int descriptor_ = -1;
    void* mapping_ = nullptr;
    std::size_t mapping_bytes_ = 0;
    const std::byte* voxels_ = nullptr;
};

/// Copies the box of voxels [first, first + size) into out (x fastest, native byte order), replicating the border
/// voxels for the parts of the box outside the grid (so a brick at a face reads as the whole volume's filter does).
/// voxels is voxel (0,0,0) of an x-fastest grid of these dims and type, in byte order `order`.
void copy_voxel_box(const std::byte* voxels, glm::ivec3 dims, ScalarType type, Endian order, glm::ivec3 first,
                    glm::ivec3 size, std::span<std::byte> out);

/// A raw-encoded, little-endian NRRD written slab by slab (z slices in order): the header first, then each
/// append(), and finish() checks that exactly the header's voxels were written. load_volume reads it back exactly.
class NrrdStreamWriter {
public:
    NrrdStreamWriter(const std::filesystem::path& path, glm::ivec3 dims, ScalarType type, glm::dvec3 spacing,
                     glm::dvec3 origin, const glm::dmat3& direction);
    /// Voxels in native byte order, whole slices or parts of them, in file order.
    void append(std::span<const std::byte> voxels);
    void finish();
    std::uint64_t written_bytes() const { return written_; }

private:
    std::filesystem::path path_;
    std::ofstream file_;
    std::size_t element_size_;
    std::uint64_t expected_ = 0;
    std::uint64_t written_ = 0;
};

/// The header save_nrrd and NrrdStreamWriter write (raw encoding, little-endian; shortest decimal numbers that
/// read back exactly).
std::string nrrd_header(glm::ivec3 dims, ScalarType type, glm::dvec3 spacing, glm::dvec3 origin,
                        const glm::dmat3& direction);

}  // namespace volren
