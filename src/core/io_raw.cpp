// Headerless raw volumes: the caller describes the layout, the file must match it byte for byte.

#include <volren/core/volume_io.h>
#include <volren/core/voxel_file.h>

#include "io_common.h"

namespace volren {

Volume load_raw(const RawVolumeDescription& description, const LoadOptions& options) {
    const auto& path = description.path;
    io::checked_file_size(path);
    io::select_time_frame(path, 1, options);  // a raw file is one 3D frame
    io::check_volume_size(path, description.dims, description.type, options);
    in_place_layout(description);  // the file must hold exactly the voxels the description gives
    Volume volume = io::make_volume(path, description.dims, description.type, description.spacing, description.origin);
    io::read_exact(path, description.offset, volume.bytes());
    io::to_native(volume.bytes(), scalar_size(description.type), description.endian);
    return volume;
}

}  // namespace volren
