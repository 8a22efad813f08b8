#pragma once
// Internal helpers shared by the volume loaders (not installed). Every problem becomes
// volren::Error("PATH: problem"), the one-line message the public header promises.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include <volren/core/error.h>
#include <volren/core/volume.h>
#include <volren/core/volume_io.h>
#include <volren/core/voxel_file.h>

namespace volren::io {

/// A volume larger than LoadOptions::max_memory_bytes (check_budget): load_volume adds what the user can do.
class OverBudget : public Error {
public:
    using Error::Error;
};

/// "PATH: problem" with the path as the user typed it.
std::string message(const std::filesystem::path& path, std::string_view problem);
/// text with control characters other than tab written as C escapes (\n, \r, \xNN), so that an error message
/// stays one line whatever a path, a header or a JSON string holds. Idempotent.
std::string one_line(const std::string& text);
[[noreturn]] void fail(const std::filesystem::path& path, std::string_view problem);

/// "6x5x4".
std::string format_dims(glm::ivec3 dims);
/// A byte count for people: "12.0 MiB".
std::string format_bytes(std::uint64_t bytes);

/// Size of a regular file; fails with "no such file" / "not a regular file" / "cannot read".
std::uint64_t checked_file_size(const std::filesystem::path& path);

/// Checks dims (positive), the size (no overflow) and the memory budget; returns the voxel bytes.
/// Call before allocating anything the header asked for.
std::uint64_t check_volume_size(const std::filesystem::path& path, glm::ivec3 dims, ScalarType type,
                                const LoadOptions& options);
/// The same budget check for a buffer whose element size is not a volren type (a reader's own buffer).
void check_budget(const std::filesystem::path& path, glm::ivec3 dims, std::uint64_t bytes_per_voxel,
                  const LoadOptions& options);

/// Constructs the volume, turning Volume's own errors (bad spacing, origin) and bad_alloc into path errors.
Volume make_volume(const std::filesystem::path& path, glm::ivec3 dims, ScalarType type, glm::dvec3 spacing,
                   glm::dvec3 origin);

/// Where a file places its grid in volren's world (LPS): voxel (i,j,k) at origin + direction * (ijk * spacing).
struct GridPlacement {
    glm::dvec3 spacing{1.0};
    glm::dvec3 origin{0.0};
    glm::dmat3 direction{1.0};
};

/// A file's direction cosines (column a: index axis a), checked and made exactly orthonormal. Files write them
/// in decimal (often to 6 digits) or float32 (NIfTI-1's srow, cosines near 1e-7), so each column is normalised
/// and the set snapped to the nearest rotation (the polar decomposition's orthogonal factor, keeping the
/// handedness); a pair whose cosine exceeds 1e-4 (0.006 degrees; snapping then moves no voxel of a 512-voxel axis
/// by more than 0.05 voxel) is a sheared grid, e.g. a gantry tilt, and fails naming the field, as does a zero or
/// non-finite column.
glm::dmat3 checked_direction(const std::filesystem::path& path, std::string_view field, const glm::dmat3& columns);
/// Spacing (the column lengths) and direction from a matrix whose column a is index axis a's world step, as in
/// NRRD's "space directions" and a NIfTI affine.
void split_axis_steps(const std::filesystem::path& path, std::string_view field, const glm::dmat3& steps,
                      GridPlacement& placement);
/// make_volume, then the placement's direction.
Volume make_volume(const std::filesystem::path& path, glm::ivec3 dims, ScalarType type, const GridPlacement& placement);

/// Reads exactly out.size() bytes starting at offset; fails naming how many bytes were missing.
void read_exact(const std::filesystem::path& path, std::uint64_t offset, std::span<std::byte> out);

/// Inflates a zlib or gzip stream (auto-detected; concatenated gzip members allowed) that starts at offset and
/// runs at most compressed_bytes (UINT64_MAX: to the end of the file). Skips the first skip_bytes of the
/// decompressed data, then fills out. The stream must hold exactly skip_bytes + out.size() bytes: fewer is a
/// truncated file, more means the header's sizes are wrong; unless more_follows (a time series' later frames):
/// then inflation stops once out is full.
void inflate_exact(const std::filesystem::path& path, std::uint64_t offset, std::uint64_t compressed_bytes,
                   std::uint64_t skip_bytes, std::span<std::byte> out, bool more_follows = false);

/// inflate_exact's stream without holding it: the total_bytes after skip_bytes are inflated into window, and
/// sink receives each full window (and the last part one) in order, so at most window.size() bytes are held.
void inflate_stream(const std::filesystem::path& path, std::uint64_t offset, std::uint64_t compressed_bytes,
                    std::uint64_t skip_bytes, std::uint64_t total_bytes, std::span<std::byte> window,
                    const std::function<void(std::span<const std::byte>)>& sink, bool more_follows = false);

/// Reverses the byte order of every element of element_size bytes (1: nothing to do).
void swap_bytes(std::span<std::byte> data, std::size_t element_size);
/// Swaps when the data's byte order differs from this machine's.
void to_native(std::span<std::byte> data, std::size_t element_size, Endian data_order);

/// ASCII lower case, leading/trailing blanks removed.
std::string lower(std::string_view text);
std::string_view trim(std::string_view text);

// Format readers, each given a path whose extension selected it. Each validates the header and the sizes
// before allocating.
Volume load_nrrd(const std::filesystem::path& path, const LoadOptions& options);
Volume load_metaimage(const std::filesystem::path& path, const LoadOptions& options);
Volume load_vti(const std::filesystem::path& path, const LoadOptions& options);
Volume load_nifti(const std::filesystem::path& path, const LoadOptions& options);
Volume load_dicom_series(const std::filesystem::path& directory, const LoadOptions& options);

/// The layout of voxels that lie uncompressed in data_path from offset.
VoxelFileLayout voxel_file_layout(const std::filesystem::path& path, const std::filesystem::path& data_path,
                                  std::uint64_t offset, glm::ivec3 dims, ScalarType type, Endian endian,
                                  const GridPlacement& placement);

// The layout of a file whose voxels lie uncompressed (voxel_file.h's in_place_layout), or std::nullopt.
std::optional<VoxelFileLayout> nrrd_in_place_layout(const std::filesystem::path& path, const LoadOptions& options);
std::optional<VoxelFileLayout> metaimage_in_place_layout(const std::filesystem::path& path, const LoadOptions& options);

// A compressed NRRD's (gzip) or MetaImage's voxels inflated as a stream: begin gets the layout (data_offset
// unused) and returns the window to inflate into, sink the voxel bytes in order, in the file's byte order, a
// window at a time. False, calling neither, for a file that is not compressed. Every check load_volume makes but
// the memory budget's.
bool nrrd_inflate_stream(const std::filesystem::path& path, const LoadOptions& options,
                         const std::function<std::span<std::byte>(const VoxelFileLayout&)>& begin,
                         const std::function<void(std::span<const std::byte>)>& sink);
bool metaimage_inflate_stream(const std::filesystem::path& path, const LoadOptions& options,
                              const std::function<std::span<std::byte>(const VoxelFileLayout&)>& begin,
                              const std::function<void(std::span<const std::byte>)>& sink);

// Time series (a 4D NIfTI or NRRD): how many frames a file holds, from its header alone (1 for a 3D file).
int nifti_time_frames(const std::filesystem::path& path);
int nrrd_time_frames(const std::filesystem::path& path);
/// The frame LoadOptions::time_frame picks out of frame_count: 0 for a 3D file when none is chosen; fails naming
/// volume.time when a time series has no frame chosen or the choice is out of range.
int select_time_frame(const std::filesystem::path& path, std::int64_t frame_count, const LoadOptions& options);

}  // namespace volren::io
