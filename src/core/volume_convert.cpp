// convert_to_nrrd: in place, inflated as a stream, or loaded whole (volume_convert.h).

#include <volren/core/volume_convert.h>

#include <algorithm>
#include <bit>
#include <memory>
#include <optional>
#include <vector>

#include <volren/core/error.h>
#include <volren/core/voxel_file.h>

#include "io_common.h"

namespace volren {

namespace {

// Half the budget for the one buffer a streamed conversion holds (the other half covers the mapping's pages and
// the output's buffers), and never less than 64 KiB: a slab or window that small still makes progress.
std::uint64_t buffer_budget(const LoadOptions& options) {
    return std::max<std::uint64_t>(options.max_memory_bytes / 2, 64u << 10);
}

ConversionReport stream_in_place(const VoxelFileLayout& layout, const std::filesystem::path& output,
                                 const LoadOptions& options) {
    const MappedVoxelFile file(layout);
    const std::size_t element = scalar_size(layout.type);
    const std::uint64_t slice_bytes = static_cast<std::uint64_t>(layout.dims.x) * layout.dims.y * element;
    const int slices = static_cast<int>(
        std::clamp<std::uint64_t>(buffer_budget(options) / slice_bytes, 1, static_cast<std::uint64_t>(layout.dims.z)));
    std::vector<std::byte> slab(static_cast<std::size_t>(slice_bytes) * static_cast<std::size_t>(slices));
    NrrdStreamWriter writer(output, layout.dims, layout.type, layout.spacing, layout.origin, layout.direction);
    for (int k = 0; k < layout.dims.z; k += slices) {
        const int count = std::min(slices, layout.dims.z - k);
        const std::span<std::byte> part(slab.data(), static_cast<std::size_t>(slice_bytes) * count);
        const std::uint64_t first = layout.data_offset + static_cast<std::uint64_t>(k) * slice_bytes;
        file.check_holds(first, first + part.size());
        copy_voxel_box(file.voxels(), layout.dims, layout.type, layout.endian, {0, 0, k},
                       {layout.dims.x, layout.dims.y, count}, part);
        writer.append(part);
        file.release_pages();
    }
    writer.finish();
    return {layout.dims, layout.type, "streamed in place", slab.size()};
}

}  // namespace

ConversionReport convert_to_nrrd(const std::filesystem::path& input, const std::filesystem::path& output,
                                 const LoadOptions& options) {
    if (output.extension() != ".nrrd")
        throw Error(output.string() + ": the output must be a .nrrd file (raw encoding, read in place)");
    if (std::filesystem::exists(input) && std::filesystem::exists(output) && std::filesystem::equivalent(input, output))
        throw Error(output.string() + ": the output is the input");
    if (const auto layout = in_place_layout(input, options)) return stream_in_place(*layout, output, options);

    const std::string name = io::lower(input.filename().string());
    const bool nrrd = name.ends_with(".nrrd") || name.ends_with(".nhdr");
    const bool metaimage = name.ends_with(".mha") || name.ends_with(".mhd");
    if (nrrd || metaimage) {
        // A window of whole voxels, so that each piece the stream hands on turns to native order by itself.
        std::vector<std::byte> window;
        std::optional<NrrdStreamWriter> writer;
        std::size_t element = 1;
        Endian order = Endian::little;
        ConversionReport report;
        const auto begin = [&](const VoxelFileLayout& layout) {
            element = scalar_size(layout.type);
            order = layout.endian;
            window.resize(static_cast<std::size_t>(std::min(buffer_budget(options), layout.size_bytes())) / element *
                          element);
            writer.emplace(output, layout.dims, layout.type, layout.spacing, layout.origin, layout.direction);
            report = {layout.dims, layout.type, "inflated as a stream", window.size()};
            return std::span<std::byte>(window);
        };
        const auto sink = [&](std::span<const std::byte> piece) {
            // piece is the start of the window: it is turned to native order there.
            const std::span<std::byte> bytes(window.data(), piece.size());
            io::to_native(bytes, element, order);
            writer->append(bytes);
        };
        const bool streamed = nrrd ? io::nrrd_inflate_stream(input, options, begin, sink)
                                   : io::metaimage_inflate_stream(input, options, begin, sink);
        if (streamed) {
            writer->finish();
            return report;
        }
    }
    // Every other format is decoded whole by its reader (within the budget, which it checks).
    const Volume volume = load_volume(input, options);
    save_nrrd(volume, output);
    return {volume.dims(), volume.type(), "loaded whole", volume.size_bytes()};
}

}  // namespace volren
