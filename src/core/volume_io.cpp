// load_volume's dispatch by file name, the memory budget, and the two writers.

#include <volren/volume_io.h>

#include <bit>
#include <charconv>
#include <fstream>
#include <new>
#include <system_error>
#include <vector>

#include <unistd.h>

#include <volren/error.h>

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

Volume dispatch(const std::filesystem::path& path, const LoadOptions& options) {
    std::error_code error;
    const auto status = std::filesystem::status(path, error);
    if (std::filesystem::is_directory(status)) return io::load_dicom_series(path, options);
    if (!options.dicom_series.empty())
        io::fail(path, "a DICOM series (\"series\": " + io::one_line(options.dicom_series) +
                           ") is picked from a directory, and this is not one");

    const std::string name = io::lower(path.filename().string());
    const bool known = ends_with(name, ".nrrd") || ends_with(name, ".nhdr") || ends_with(name, ".mha") ||
                       ends_with(name, ".mhd") || ends_with(name, ".vti") || ends_with(name, ".nii") ||
                       ends_with(name, ".nii.gz");
    if (!std::filesystem::exists(status))
        io::fail(path, known ? "no such file" : "no such file or directory");
    if (!known) {
        const std::string extension = path.extension().string();
        io::fail(path, (extension.empty() ? std::string("unknown format") : "unknown format '" + extension + "'") +
                           " (" + supported_formats + ")");
    }
    if (ends_with(name, ".nrrd") || ends_with(name, ".nhdr")) return io::load_nrrd(path, options);
    if (ends_with(name, ".mha") || ends_with(name, ".mhd")) return io::load_metaimage(path, options);
    if (ends_with(name, ".vti")) return io::load_vti(path, options);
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

} // namespace

Volume load_volume(const std::filesystem::path& path, const LoadOptions& options) {
    try {
        return dispatch(path, options);
    } catch (const std::bad_alloc&) {
        // A reader's own buffers (VTK's) can still run out after the budget check passed.
        throw Error(io::message(path, "out of memory while reading"));
    }
}

void save_nrrd(const Volume& volume, const std::filesystem::path& path) {
    // NRRD format spec (teem.sourceforge.net/nrrd/format.html), version 4 for `space dimension`.
    const glm::ivec3 dims = volume.dims();
    const glm::dvec3 s = volume.spacing();
    const glm::dvec3 o = volume.origin();
    std::string header = "NRRD0004\n# written by volren\n";
    header += "type: " + std::string(nrrd_type(volume.type())) + "\n";
    header += "dimension: 3\nspace dimension: 3\n";
    header += "sizes: " + std::to_string(dims.x) + " " + std::to_string(dims.y) + " " + std::to_string(dims.z) + "\n";
    header += "space directions: (" + format_number(s.x) + ",0,0) (0," + format_number(s.y) + ",0) (0,0," +
              format_number(s.z) + ")\n";
    header += "space origin: (" + format_number(o.x) + "," + format_number(o.y) + "," + format_number(o.z) + ")\n";
    header += "endian: little\nencoding: raw\n\n";
    write_little_endian(volume, path, header);
}

void save_raw(const Volume& volume, const std::filesystem::path& path) { write_little_endian(volume, path, {}); }

} // namespace volren
