// load_volume's dispatch by file name, the memory budget, and the two writers.

#include <volren/core/volume_io.h>

#include <bit>
#include <charconv>
#include <fstream>
#include <new>
#include <system_error>
#include <vector>

#include <unistd.h>

#include <volren/core/error.h>
#include <volren/core/voxel_file.h>

#include "io_common.h"

namespace volren {

std::uint64_t LoadOptions::default_memory_budget() {
    const long pages = sysconf(_SC_PHYS_PAGES);
    const long page_size = sysconf(_SC_PAGE_SIZE);
    // sysconf may not know (returns -1); 4 GiB is a budget any machine that renders volumes has.
    if (pages <= 0 || page_size <= 0) return std::uint64_t{4} << 30;
    return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page_size) / 2;
}

namespace {

constexpr const char* supported_formats =
    "supported: .nrrd, .nhdr, .mha, .mhd, .vti, .nii, .nii.gz, or a directory holding a DICOM series";

bool ends_with(const std::string& text, std::string_view suffix) {
    return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

enum class Format { dicom_series, nrrd, metaimage, vti, nifti };

// The reader a path selects: a directory is a DICOM series, a file goes by its extension.
Format format_of(const std::filesystem::path& path) {
    std::error_code error;
    const auto status = std::filesystem::status(path, error);
    if (std::filesystem::is_directory(status)) return Format::dicom_series;

    const std::string name = io::lower(path.filename().string());
    const bool known = ends_with(name, ".nrrd") || ends_with(name, ".nhdr") || ends_with(name, ".mha") ||
                       ends_with(name, ".mhd") || ends_with(name, ".vti") || ends_with(name, ".nii") ||
                       ends_with(name, ".nii.gz");
    if (!std::filesystem::exists(status)) io::fail(path, known ? "no such file" : "no such file or directory");
    if (!known) {
        const std::string extension = path.extension().string();
        io::fail(path, (extension.empty() ? std::string("unknown format") : "unknown format '" + extension + "'") +
                           " (" + supported_formats + ")");
    }
    if (ends_with(name, ".nrrd") || ends_with(name, ".nhdr")) return Format::nrrd;
    if (ends_with(name, ".mha") || ends_with(name, ".mhd")) return Format::metaimage;
    if (ends_with(name, ".vti")) return Format::vti;
    return Format::nifti;
}

Volume dispatch(const std::filesystem::path& path, const LoadOptions& options) {
    const Format format = format_of(path);
    if (format != Format::dicom_series && !options.dicom_series.empty())
        io::fail(path, "a DICOM series (\"series\": " + io::one_line(options.dicom_series) +
                           ") is picked from a directory, and this is not one");
    // NIfTI and NRRD may hold a time series and pick the frame themselves; every other format is 3D: frame 0.
    if (format != Format::nifti && format != Format::nrrd) io::select_time_frame(path, 1, options);
    switch (format) {
    case Format::dicom_series: return io::load_dicom_series(path, options);
    case Format::nrrd: return io::load_nrrd(path, options);
    case Format::metaimage: return io::load_metaimage(path, options);
    case Format::vti: return io::load_vti(path, options);
    case Format::nifti: return io::load_nifti(path, options);
    }
    return io::load_nifti(path, options);
}

std::string format_number(double value) {
    // Shortest text that reads back to the same double, so save -> load is exact.
    char text[64];
    const auto result = std::to_chars(text, text + sizeof text, value);
    return std::string(text, result.ptr);
}

std::string_view nrrd_type(ScalarType type) {
    switch (type) {
    case ScalarType::uint8: return "uint8";
    case ScalarType::uint16: return "uint16";
    case ScalarType::int16: return "int16";
    case ScalarType::float32: return "float";
    }
    return "";
}

void write_file(const std::filesystem::path& path, std::string_view header, std::span<const std::byte> data) {
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    if (!file) io::fail(path, "cannot open for writing");
    file.write(header.data(), static_cast<std::streamsize>(header.size()));
    file.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
    file.close();
    if (!file) io::fail(path, "write failed");
}

void write_little_endian(const Volume& volume, const std::filesystem::path& path, std::string_view header) {
    if constexpr (std::endian::native == std::endian::little) {
        write_file(path, header, volume.bytes());
    } else {
        std::vector<std::byte> swapped(volume.bytes().begin(), volume.bytes().end());
        io::swap_bytes(swapped, scalar_size(volume.type()));
        write_file(path, header, swapped);
    }
}

}  // namespace

Volume load_volume(const std::filesystem::path& path, const LoadOptions& options) {
    try {
        return dispatch(path, options);
    } catch (const io::OverBudget& error) {
        // What to do instead: a file whose voxels lie uncompressed renders read in place; any other is converted
        // to one first, by streaming where its format allows (volume_convert.h).
        std::optional<VoxelFileLayout> layout;
        try {
            layout = in_place_layout(path, options);
        } catch (const Error&) {
            throw error;  // the file is bad beyond its size (e.g. truncated): neither remedy would read it
        }
        if (layout)
            throw Error(std::string(error.what()) +
                        " (volren render reads it in place, brick by brick, within the "
                        "budget)");
        const Format format = format_of(path);
        const std::string convert = "volren convert " + io::one_line(path.string()) + " OUT.nrrd";
        if (format == Format::nrrd || format == Format::metaimage)  // compressed: convert inflates it as a stream
            throw Error(std::string(error.what()) + " (" + convert +
                        " writes it uncompressed within the budget, and volren render reads that in place)");
        throw Error(std::string(error.what()) + " (this format is decoded whole: raise --max-memory, or " + convert +
                    " where it fits, and volren render reads the NRRD in place within any budget)");
    } catch (const std::bad_alloc&) {
        // A reader's own buffers (VTK's) can still run out after the budget check passed.
        throw Error(io::message(path, "out of memory while reading"));
    }
}

int time_frame_count(const std::filesystem::path& path) {
    switch (format_of(path)) {
    case Format::nifti: return io::nifti_time_frames(path);
    case Format::nrrd: return io::nrrd_time_frames(path);
    default: return 1;
    }
}

std::optional<VoxelFileLayout> in_place_layout(const std::filesystem::path& path, const LoadOptions& options) {
    const Format format = format_of(path);
    if (format == Format::nrrd) return io::nrrd_in_place_layout(path, options);
    if (format == Format::metaimage) {
        io::select_time_frame(path, 1, options);
        return io::metaimage_in_place_layout(path, options);
    }
    return std::nullopt;
}

std::string nrrd_header(glm::ivec3 dims, ScalarType type, glm::dvec3 s, glm::dvec3 o, const glm::dmat3& direction) {
    // NRRD format spec (teem.sourceforge.net/nrrd/format.html), version 4 for `space dimension`.
    std::string header = "NRRD0004\n# written by volren\n";
    header += "type: " + std::string(nrrd_type(type)) + "\n";
    header += "dimension: 3\n";
    header += "sizes: " + std::to_string(dims.x) + " " + std::to_string(dims.y) + " " + std::to_string(dims.z) + "\n";
    if (direction == glm::dmat3(1.0)) {
        // Exact: the reader's step lengths are the spacings themselves.
        header += "space dimension: 3\nspace directions: (" + format_number(s.x) + ",0,0) (0," + format_number(s.y) +
                  ",0) (0,0," + format_number(s.z) + ")\n";
    } else {
        // volren's world is LPS; each axis's step is spacing * direction (read back to rounding).
        header += "space: left-posterior-superior\nspace directions:";
        for (int axis = 0; axis < 3; ++axis) {
            const glm::dvec3 step = direction[axis] * s[axis];
            header += " (" + format_number(step.x) + "," + format_number(step.y) + "," + format_number(step.z) + ")";
        }
        header += "\n";
    }
    header += "space origin: (" + format_number(o.x) + "," + format_number(o.y) + "," + format_number(o.z) + ")\n";
    header += "endian: little\nencoding: raw\n\n";
    return header;
}

void save_nrrd(const Volume& volume, const std::filesystem::path& path) {
    NrrdStreamWriter writer(path, volume.dims(), volume.type(), volume.spacing(), volume.origin(), volume.direction());
    writer.append(volume.bytes());
    writer.finish();
}

void save_raw(const Volume& volume, const std::filesystem::path& path) {
    write_little_endian(volume, path, {});
}

}  // namespace volren
