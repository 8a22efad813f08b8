// Volume files read in place: the raw-file layout, the read-only mapping, box copies and the streaming NRRD writer.

#include <volren/core/voxel_file.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>
#include <vector>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <volren/core/error.h>

#include "io_common.h"

namespace volren {

namespace io {
VoxelFileLayout voxel_file_layout(const std::filesystem::path& path, const std::filesystem::path& data_path,
                                  std::uint64_t offset, glm::ivec3 dims, ScalarType type, Endian endian,
                                  const GridPlacement& placement) {
    VoxelFileLayout layout;
    layout.path = path;
    layout.data_path = data_path;
    layout.data_offset = offset;
    layout.dims = dims;
    layout.type = type;
    layout.endian = endian;
    layout.spacing = placement.spacing;
    layout.origin = placement.origin;
    layout.direction = placement.direction;
    return layout;
}
}  // namespace io

VoxelFileLayout in_place_layout(const RawVolumeDescription& description) {
    const auto& path = description.path;
    const std::uint64_t file_bytes = io::checked_file_size(path);
    LoadOptions unlimited;
    unlimited.max_memory_bytes = std::numeric_limits<std::uint64_t>::max();
    const std::uint64_t data_bytes = io::check_volume_size(path, description.dims, description.type, unlimited);
    // An exact match catches wrong dims or type, which a "large enough" check would let through as garbage.
    if (description.offset > file_bytes || file_bytes - description.offset != data_bytes)
        io::fail(path, "file holds " + std::to_string(file_bytes) + " bytes, but offset " +
                           std::to_string(description.offset) + " + " + io::format_dims(description.dims) + " " +
                           std::string(to_string(description.type)) + " needs " +
                           std::to_string(description.offset + data_bytes));
    return io::voxel_file_layout(path, path, description.offset, description.dims, description.type, description.endian,
                                 io::GridPlacement{description.spacing, description.origin, glm::dmat3(1.0)});
}

MappedVoxelFile::MappedVoxelFile(VoxelFileLayout layout) : layout_(std::move(layout)) {
    const auto& path = layout_.data_path;
    descriptor_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (descriptor_ < 0) io::fail(path, std::string("cannot open for reading (") + std::strerror(errno) + ")");
    const std::uint64_t end = layout_.data_offset + layout_.size_bytes();
    try {
        check_holds(layout_.data_offset, end);
    } catch (...) {
        ::close(descriptor_);
        throw;
    }
    // The mapping starts at the page holding the first voxel (mmap's offset must be page-aligned).
    const auto page = static_cast<std::uint64_t>(sysconf(_SC_PAGE_SIZE));
    const std::uint64_t start = layout_.data_offset / page * page;
    mapping_bytes_ = static_cast<std::size_t>(end - start);
    mapping_ = ::mmap(nullptr, mapping_bytes_, PROT_READ, MAP_SHARED, descriptor_, static_cast<off_t>(start));
    if (mapping_ == MAP_FAILED) {
        const int error = errno;
        ::close(descriptor_);
        io::fail(path, std::string("cannot map the voxels (") + std::strerror(error) + ")");
    }
    voxels_ = static_cast<const std::byte*>(mapping_) + (layout_.data_offset - start);
}

MappedVoxelFile::~MappedVoxelFile() {
    ::munmap(mapping_, mapping_bytes_);
    ::close(descriptor_);
}

void MappedVoxelFile::check_holds(std::uint64_t first_byte, std::uint64_t end_byte) const {
    struct stat status {};
    if (::fstat(descriptor_, &status) != 0)
        io::fail(layout_.data_path, std::string("cannot read (") + std::strerror(errno) + ")");
    const auto file_bytes = static_cast<std::uint64_t>(status.st_size);
    if (file_bytes < end_byte)
        io::fail(layout_.data_path, "truncated: the voxels at bytes " + std::to_string(first_byte) + ".." +
                                        std::to_string(end_byte) + " lie past the file's end at byte " +
                                        std::to_string(file_bytes) + " (" + io::format_dims(layout_.dims) + " " +
                                        std::string(to_string(layout_.type)) + " from offset " +
                                        std::to_string(layout_.data_offset) + ")");
}

void MappedVoxelFile::release_pages() const {
    // MADV_DONTNEED on a shared file mapping unmaps the pages from this process only; their contents stay in the
    // page cache and in the file, so a later read sees the same bytes (madvise(2)).
    ::madvise(mapping_, mapping_bytes_, MADV_DONTNEED);
}

void copy_voxel_box(const std::byte* voxels, glm::ivec3 dims, ScalarType type, Endian order, glm::ivec3 first,
                    glm::ivec3 size, std::span<std::byte> out) {
    const std::size_t element = scalar_size(type);
    const std::size_t row_bytes = static_cast<std::size_t>(size.x) * element;
    if (out.size() != row_bytes * static_cast<std::size_t>(size.y) * static_cast<std::size_t>(size.z))
        throw Error("copy_voxel_box: the output holds " + std::to_string(out.size()) + " bytes, the box needs " +
                    std::to_string(row_bytes * static_cast<std::size_t>(size.y) * static_cast<std::size_t>(size.z)));
    // The part of the box's x range inside the grid, copied as one block per row; the columns outside repeat the
    // border voxel (clamped indices, as the renderers' filters clamp).
    const int inside_begin = std::max(first.x, 0), inside_end = std::min(first.x + size.x, dims.x);
    const auto before = static_cast<std::size_t>(std::clamp(-first.x, 0, size.x));
    const auto inside = static_cast<std::size_t>(std::max(0, inside_end - inside_begin));
    const bool swap = (order == Endian::little) != (std::endian::native == std::endian::little) && element > 1;
    std::byte* target = out.data();
    for (int k = 0; k < size.z; ++k) {
        const auto z = static_cast<std::size_t>(std::clamp(first.z + k, 0, dims.z - 1));
        for (int j = 0; j < size.y; ++j) {
            const auto y = static_cast<std::size_t>(std::clamp(first.y + j, 0, dims.y - 1));
            const std::byte* row =
                voxels + (static_cast<std::size_t>(dims.x) * (y + static_cast<std::size_t>(dims.y) * z)) * element;
            std::byte* cursor = target;
            for (std::size_t i = 0; i < before; ++i, cursor += element)
                std::memcpy(cursor, row, element);
            if (inside > 0) {
                std::memcpy(cursor, row + static_cast<std::size_t>(inside_begin) * element, inside * element);
                cursor += inside * element;
            }
            const std::byte* last = row + static_cast<std::size_t>(dims.x - 1) * element;
            while (cursor < target + row_bytes) {
                std::memcpy(cursor, last, element);
                cursor += element;
            }
            if (swap) io::swap_bytes({target, row_bytes}, element);
            target += row_bytes;
        }
    }
}

NrrdStreamWriter::NrrdStreamWriter(const std::filesystem::path& path, glm::ivec3 dims, ScalarType type,
                                   glm::dvec3 spacing, glm::dvec3 origin, const glm::dmat3& direction)
    : path_(path), element_size_(scalar_size(type)) {
    const auto bytes = volume_size_bytes(dims, type);
    if (dims.x <= 0 || dims.y <= 0 || dims.z <= 0 || !bytes)
        io::fail(path, "cannot write a volume of " + io::format_dims(dims) + " voxels");
    expected_ = *bytes;
    file_.open(path, std::ios::binary | std::ios::trunc);
    if (!file_) io::fail(path, "cannot open for writing");
    const std::string header = nrrd_header(dims, type, spacing, origin, direction);
    file_.write(header.data(), static_cast<std::streamsize>(header.size()));
    if (!file_) io::fail(path, "write failed");
}

void NrrdStreamWriter::append(std::span<const std::byte> voxels) {
    if (written_ + voxels.size() > expected_)
        io::fail(path_, "more voxels appended than the header's " + std::to_string(expected_) + " bytes");
    if constexpr (std::endian::native == std::endian::little) {
        file_.write(reinterpret_cast<const char*>(voxels.data()), static_cast<std::streamsize>(voxels.size()));
    } else {
        std::vector<std::byte> swapped(voxels.begin(), voxels.end());
        io::swap_bytes(swapped, element_size_);
        file_.write(reinterpret_cast<const char*>(swapped.data()), static_cast<std::streamsize>(swapped.size()));
    }
    if (!file_) io::fail(path_, "write failed (disk full?)");
    written_ += voxels.size();
}

void NrrdStreamWriter::finish() {
    if (written_ != expected_)
        io::fail(path_,
                 "wrote " + std::to_string(written_) + " voxel bytes, the header needs " + std::to_string(expected_));
    file_.close();
    if (!file_) io::fail(path_, "write failed (disk full?)");
}

}  // namespace volren
