// Headerless raw volumes: the caller describes the layout, the file must match it byte for byte.

#include <volren/core/volume_io.h>

#include "io_common.h"

namespace volren {

Volume load_raw(const RawVolumeDescription& description, const LoadOptions& options) {
    const auto& path = description.path;
    const std::uint64_t file_bytes = io::checked_file_size(path);
    io::select_time_frame(path, 1, options);  // a raw file is one 3D frame
    const std::uint64_t data_bytes = io::check_volume_size(path, description.dims, description.type, options);
    // An exact match catches wrong dims or type, which a "large enough" check would let through as garbage.
    if (description.offset > file_bytes || file_bytes - description.offset != data_bytes)
        io::fail(path, "file holds " + std::to_string(file_bytes) + " bytes, but offset " +
                           std::to_string(description.offset) + " + " + io::format_dims(description.dims) + " " +
                           std::string(to_string(description.type)) + " needs " +
                           std::to_string(description.offset + data_bytes));
    Volume volume = io::make_volume(path, description.dims, description.type, description.spacing, description.origin);
    io::read_exact(path, description.offset, volume.bytes());
    io::to_native(volume.bytes(), scalar_size(description.type), description.endian);
    return volume;
}

}  // namespace volren
