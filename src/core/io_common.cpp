#include "io_common.h"

#include <algorithm>
#include <functional>
#include <bit>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <limits>
#include <new>
#include <system_error>
#include <vector>

#include <zlib.h>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <glm/trigonometric.hpp>

#include <volren/core/error.h>

namespace volren::io {

// The message must stay one line whatever the path or the file holds: control characters other than tab (a
// newline in a file name, a NUL or CR in a header value) are written as C escapes. Idempotent, so nested
// messages stay readable.
std::string one_line(const std::string& text) {
    std::string result;
    result.reserve(text.size());
    for (const char c : text) {
        const auto byte = static_cast<unsigned char>(c);
        if (c == '\n') result += "\\n";
        else if (c == '\r') result += "\\r";
        else if (c != '\t' && (byte < 0x20 || byte == 0x7f)) {
            char escape[8];
            std::snprintf(escape, sizeof escape, "\\x%02x", byte);
            result += escape;
        } else {
            result += c;
        }
    }
    return result;
}

std::string message(const std::filesystem::path& path, std::string_view problem) {
    return one_line(path.string() + ": " + std::string(problem));
}

void fail(const std::filesystem::path& path, std::string_view problem) {
    throw Error(message(path, problem));
}

std::string format_dims(glm::ivec3 dims) {
    return std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" + std::to_string(dims.z);
}

std::string format_bytes(std::uint64_t bytes) {
    char text[64];
    if (bytes < 1024) {
        std::snprintf(text, sizeof text, "%llu bytes", static_cast<unsigned long long>(bytes));
    } else {
        const char* units[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
        double value = static_cast<double>(bytes) / 1024.0;
        int unit = 0;
        while (value >= 1024.0 && unit < 5) {
            value /= 1024.0;
            ++unit;
        }
        std::snprintf(text, sizeof text, "%.1f %s", value, units[unit]);
    }
    return text;
}

std::uint64_t checked_file_size(const std::filesystem::path& path) {
    std::error_code error;
    const auto status = std::filesystem::status(path, error);
    if (!std::filesystem::exists(status)) fail(path, "no such file");
    if (!std::filesystem::is_regular_file(status)) fail(path, "not a regular file");
    const auto size = std::filesystem::file_size(path, error);
    if (error) fail(path, "cannot read file size: " + error.message());
    return size;
}

void check_budget(const std::filesystem::path& path, glm::ivec3 dims, std::uint64_t bytes_per_voxel,
                  const LoadOptions& options) {
    if (dims.x <= 0 || dims.y <= 0 || dims.z <= 0) fail(path, "dimensions must be positive, got " + format_dims(dims));
    std::uint64_t total = bytes_per_voxel;
    for (int axis = 0; axis < 3; ++axis) {
        const auto n = static_cast<std::uint64_t>(dims[axis]);
        if (total > std::numeric_limits<std::uint64_t>::max() / n)
            fail(path, "volume of " + format_dims(dims) + " voxels overflows a 64-bit size");
        total *= n;
    }
    if (total > options.max_memory_bytes)
        throw OverBudget(message(path, "volume of " + format_dims(dims) + " voxels needs " + format_bytes(total) +
                                           ", more than the memory budget of " +
                                           format_bytes(options.max_memory_bytes)));
}

std::uint64_t check_volume_size(const std::filesystem::path& path, glm::ivec3 dims, ScalarType type,
                                const LoadOptions& options) {
    check_budget(path, dims, scalar_size(type), options);
    return *volume_size_bytes(dims, type);
}

Volume make_volume(const std::filesystem::path& path, glm::ivec3 dims, ScalarType type, glm::dvec3 spacing,
                   glm::dvec3 origin) {
    try {
        return Volume(dims, type, spacing, origin);
    } catch (const Error& error) {
        fail(path, error.what());
    } catch (const std::bad_alloc&) {
        fail(path, "out of memory allocating a " + format_dims(dims) + " " + std::string(to_string(type)) + " volume");
    }
}

namespace {
// The nearest orthonormal matrix (the orthogonal factor of the polar decomposition), by Higham's iteration
// X <- (X + X^-T) / 2 (Higham 1986, "Computing the polar decomposition"), which converges quadratically from a
// matrix this close to orthogonal: a few steps take 1e-4 to rounding. It keeps the determinant's sign (a
// mirrored grid stays mirrored) and maps the identity to itself exactly.
glm::dmat3 nearest_orthonormal(glm::dmat3 m) {
    for (int step = 0; step < 6; ++step)
        m = 0.5 * (m + glm::transpose(glm::inverse(m)));
    return m;
}
}  // namespace

glm::dmat3 checked_direction(const std::filesystem::path& path, std::string_view field, const glm::dmat3& columns) {
    constexpr double shear_cosine = 1e-4;  // see the header: between decimal rounding and any real tilt
    static constexpr const char* axis_names[] = {"i", "j", "k"};
    glm::dmat3 unit;
    for (int axis = 0; axis < 3; ++axis) {
        const double length = glm::length(columns[axis]);
        if (!(length > 0.0) || !std::isfinite(length))
            fail(path, std::string(field) + " gives index axis " + axis_names[axis] + " a zero or non-finite length");
        unit[axis] = columns[axis] / length;
    }
    for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b) {
            const double cosine = glm::dot(unit[a], unit[b]);
            if (std::abs(cosine) > shear_cosine) {
                char angle[32];
                std::snprintf(angle, sizeof angle, "%.3f", glm::degrees(std::acos(std::clamp(cosine, -1.0, 1.0))));
                fail(path, std::string(field) + " is sheared (index axes " + axis_names[a] + " and " + axis_names[b] +
                               " meet at " + angle +
                               " degrees, not 90; not orthogonal, e.g. a gantry tilt): volren "
                               "needs an orthogonal grid; resample the image onto one first");
            }
        }
    return nearest_orthonormal(unit);
}

void split_axis_steps(const std::filesystem::path& path, std::string_view field, const glm::dmat3& steps,
                      GridPlacement& placement) {
    for (int axis = 0; axis < 3; ++axis)
        placement.spacing[axis] = glm::length(steps[axis]);
    placement.direction = checked_direction(path, field, steps);
}

Volume make_volume(const std::filesystem::path& path, glm::ivec3 dims, ScalarType type,
                   const GridPlacement& placement) {
    Volume volume = make_volume(path, dims, type, placement.spacing, placement.origin);
    try {
        volume.set_direction(placement.direction);
    } catch (const Error& error) {
        fail(path, error.what());
    }
    return volume;
}

int select_time_frame(const std::filesystem::path& path, std::int64_t frame_count, const LoadOptions& options) {
    const std::string range = "0 to " + std::to_string(frame_count - 1);
    if (options.time_frame < 0) {
        // A time series has no natural frame to show: picking one silently would hide the other frames.
        if (frame_count > 1)
            fail(path, "is a 4D time series of " + std::to_string(frame_count) +
                           " frames: choose one with volume.time (" + range + ")");
        return 0;
    }
    if (options.time_frame >= frame_count)
        fail(path, "volume.time = " + std::to_string(options.time_frame) + " is out of range: the file has " +
                       std::to_string(frame_count) + (frame_count == 1 ? " frame (0)" : " frames (" + range + ")"));
    return options.time_frame;
}

void read_exact(const std::filesystem::path& path, std::uint64_t offset, std::span<std::byte> out) {
    std::ifstream file(path, std::ios::binary);
    if (!file) fail(path, "cannot open for reading");
    file.seekg(static_cast<std::streamoff>(offset));
    file.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(out.size()));
    const auto got = static_cast<std::uint64_t>(std::max<std::streamsize>(file.gcount(), 0));
    if (got != out.size())
        fail(path, "truncated: expected " + std::to_string(out.size()) + " data bytes at offset " +
                       std::to_string(offset) + ", found " + std::to_string(got));
}

void inflate_exact(const std::filesystem::path& path, std::uint64_t offset, std::uint64_t compressed_bytes,
                   std::uint64_t skip_bytes, std::span<std::byte> out, bool more_follows) {
    // The whole of out is the window: it fills once, and there is nothing more to hand on.
    inflate_stream(
        path, offset, compressed_bytes, skip_bytes, out.size(), out, [](std::span<const std::byte>) {}, more_follows);
}

void inflate_stream(const std::filesystem::path& path, std::uint64_t offset, std::uint64_t compressed_bytes,
                    std::uint64_t skip_bytes, std::uint64_t total_bytes, std::span<std::byte> window,
                    const std::function<void(std::span<const std::byte>)>& sink, bool more_follows) {
    if (window.empty()) fail(path, "inflate: no window to inflate into");
    std::ifstream file(path, std::ios::binary);
    if (!file) fail(path, "cannot open for reading");
    file.seekg(static_cast<std::streamoff>(offset));
    if (!file) fail(path, "compressed data offset " + std::to_string(offset) + " lies past the end of the file");

    z_stream stream{};
    // 15 + 32: the largest window, with zlib/gzip header auto-detection (zlib.h, inflateInit2).
    if (inflateInit2(&stream, 15 + 32) != Z_OK) fail(path, "cannot initialise zlib");
    struct Guard {
        z_stream* stream;
        ~Guard() { inflateEnd(stream); }
    } guard{&stream};

    std::vector<unsigned char> input(1 << 16);
    std::vector<unsigned char> scratch(1 << 16);
    const std::uint64_t wanted = skip_bytes + total_bytes;
    std::uint64_t produced = 0;  // decompressed bytes so far, skipped ones included
    std::uint64_t filled = 0;    // bytes in the window not yet handed to sink
    std::uint64_t input_left = compressed_bytes;
    bool stream_ended = false;
    auto hand_on = [&] {
        if (filled == 0) return;
        sink(window.first(static_cast<std::size_t>(filled)));
        filled = 0;
    };
    for (;;) {
        if (more_follows && produced == wanted) break;
        if (stream.avail_in == 0 && input_left > 0 && file) {
            const auto chunk = static_cast<std::streamsize>(std::min<std::uint64_t>(input.size(), input_left));
            file.read(reinterpret_cast<char*>(input.data()), chunk);
            const auto got = file.gcount();
            input_left -= static_cast<std::uint64_t>(got);
            stream.next_in = input.data();
            stream.avail_in = static_cast<uInt>(got);
        }
        if (stream.avail_in == 0 && stream_ended) break;
        if (stream.avail_in == 0 && (input_left == 0 || !file)) break;
        if (stream_ended) {
            // Another gzip member follows (RFC 1952 allows concatenated members).
            if (inflateReset(&stream) != Z_OK) fail(path, "corrupt compressed data");
            stream_ended = false;
        }
        // Decompress into the window once the skipped prefix is behind us; anything past `wanted` (or the skipped
        // prefix) goes to scratch so that an oversize stream is detected without growing memory.
        bool into_window = false;
        if (produced >= skip_bytes && produced < wanted) {
            if (filled == window.size()) hand_on();
            const std::uint64_t room =
                std::min<std::uint64_t>({wanted - produced, window.size() - filled, std::numeric_limits<uInt>::max()});
            stream.next_out = reinterpret_cast<Bytef*>(window.data() + filled);
            stream.avail_out = static_cast<uInt>(room);
            into_window = true;
        } else {
            std::uint64_t room = scratch.size();
            if (produced < skip_bytes) room = std::min<std::uint64_t>(room, skip_bytes - produced);
            stream.next_out = scratch.data();
            stream.avail_out = static_cast<uInt>(room);
        }
        const uInt before = stream.avail_out;
        const int status = inflate(&stream, Z_NO_FLUSH);
        const uInt got = before - stream.avail_out;
        produced += got;
        if (into_window) filled += got;
        if (produced > wanted)
            fail(path, "compressed data holds more than the " + std::to_string(wanted) + " bytes the header describes");
        if (status == Z_STREAM_END) {
            stream_ended = true;
        } else if (status == Z_BUF_ERROR) {
            if (stream.avail_in == 0 && (input_left == 0 || !file)) break;
        } else if (status != Z_OK) {
            fail(path, std::string("corrupt compressed data (zlib: ") + (stream.msg ? stream.msg : "error") + ")");
        }
    }
    if (produced < wanted)
        fail(path, "truncated: compressed data holds " + std::to_string(produced) + " bytes, the header needs " +
                       std::to_string(wanted));
    hand_on();
}

void swap_bytes(std::span<std::byte> data, std::size_t element_size) {
    if (element_size <= 1) return;
    for (std::size_t n = 0; n + element_size <= data.size(); n += element_size)
        std::reverse(data.begin() + static_cast<std::ptrdiff_t>(n),
                     data.begin() + static_cast<std::ptrdiff_t>(n + element_size));
}

void to_native(std::span<std::byte> data, std::size_t element_size, Endian data_order) {
    const Endian native = std::endian::native == std::endian::big ? Endian::big : Endian::little;
    if (data_order != native) swap_bytes(data, element_size);
}

std::string_view trim(std::string_view text) {
    const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
    while (!text.empty() && blank(text.front()))
        text.remove_prefix(1);
    while (!text.empty() && blank(text.back()))
        text.remove_suffix(1);
    return text;
}

std::string lower(std::string_view text) {
    std::string result(trim(text));
    for (char& c : result)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return result;
}

}  // namespace volren::io
