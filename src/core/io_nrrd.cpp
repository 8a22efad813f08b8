// NRRD reader: our own header parser and data reader. vtkNrrdReader is not used because VTK 9.1 takes a small
// first axis for vector components (sizes 4 4 4 comes back as 4x4x1 with 4 components) and reads truncated data
// with only a warning (see PLATFORM-NOTES.md). Reference: the NRRD format spec, teem.sourceforge.net/nrrd/format.html.

#include <charconv>
#include <climits>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <volren/core/error.h>

#include "io_common.h"

namespace volren::io {
namespace {

struct NrrdHeader {
    std::optional<ScalarType> type;
    int dimension = 0;
    std::vector<long long> sizes;
    std::optional<glm::dvec3> spacings;
    std::optional<glm::dmat3> space_directions;  // column a: index axis a's step, in the header's space
    std::string space;                           // the `space` field, lower case ("" when absent)
    glm::dvec3 origin{0.0};
    std::optional<Endian> endian;
    std::string encoding = "raw";
    long long byte_skip = 0;
    long long line_skip = 0;
    std::optional<std::string> data_file;
    std::uint64_t header_bytes = 0;  // offset of the first byte after the header's blank line
    // A time series (dimension 4): the axes' kinds, and the per-axis fields that list 4 values, parsed for the
    // three spatial axes once the time axis is known (resolve_time_axis).
    std::vector<std::string> kinds;
    std::vector<std::pair<std::string, std::string>> four_axis_fields;
    int time_axis = -1;  // which of the 4 axes is time, -1 for a 3D file
};

// The spec's type names ("Basic field specifications: type"), with every synonym of the four volren types.
std::optional<ScalarType> parse_type(const std::string& name) {
    for (const char* n : {"uchar", "unsigned char", "uint8", "uint8_t"})
        if (name == n) return ScalarType::uint8;
    for (const char* n : {"short", "short int", "signed short", "signed short int", "int16", "int16_t"})
        if (name == n) return ScalarType::int16;
    for (const char* n : {"ushort", "unsigned short", "unsigned short int", "uint16", "uint16_t"})
        if (name == n) return ScalarType::uint16;
    if (name == "float") return ScalarType::float32;
    return std::nullopt;
}

std::vector<std::string_view> split_words(std::string_view text) {
    std::vector<std::string_view> words;
    std::size_t n = 0;
    while (n < text.size()) {
        while (n < text.size() && (text[n] == ' ' || text[n] == '\t'))
            ++n;
        const std::size_t start = n;
        while (n < text.size() && text[n] != ' ' && text[n] != '\t')
            ++n;
        if (n > start) words.push_back(text.substr(start, n - start));
    }
    return words;
}

template <class T>
std::optional<T> parse_number(std::string_view text) {
    text = trim(text);
    T value{};
    const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
    if (result.ec != std::errc() || result.ptr != text.data() + text.size()) return std::nullopt;
    return value;
}

// "(x,y,z)" -> vector; the spec writes vectors in parentheses, comma-separated, no inner blanks required.
std::optional<glm::dvec3> parse_vector(std::string_view text) {
    text = trim(text);
    if (text.size() < 2 || text.front() != '(' || text.back() != ')') return std::nullopt;
    text = text.substr(1, text.size() - 2);
    glm::dvec3 v;
    for (int axis = 0; axis < 3; ++axis) {
        const std::size_t comma = text.find(',');
        if ((axis < 2) != (comma != std::string_view::npos)) return std::nullopt;
        const auto number = parse_number<double>(text.substr(0, comma));
        if (!number || !std::isfinite(*number)) return std::nullopt;
        v[axis] = *number;
        if (axis < 2) text.remove_prefix(comma + 1);
    }
    return v;
}

void parse_field(const std::filesystem::path& path, NrrdHeader& header, const std::string& key,
                 std::string_view value) {
    const std::string text = lower(value);
    const auto words = split_words(value);
    if (key == "type") {
        header.type = parse_type(text);
        if (!header.type)
            fail(path, "unsupported type '" + std::string(trim(value)) + "' (supported: uint8, uint16, int16, float)");
    } else if (key == "dimension") {
        const auto d = parse_number<int>(value);
        if (!d) fail(path, "bad dimension '" + std::string(trim(value)) + "'");
        if (*d != 3 && *d != 4)
            fail(path, "dimension " + std::to_string(*d) +
                           " is not supported (volumes need dimension 3, or 4 for a time series)");
        header.dimension = *d;
    } else if (key == "sizes") {
        header.sizes.clear();
        for (auto word : words) {
            const auto n = parse_number<long long>(word);
            if (!n) fail(path, "bad sizes '" + std::string(trim(value)) + "'");
            header.sizes.push_back(*n);
        }
    } else if (key == "spacings") {
        if (words.size() != 3) fail(path, "spacings needs 3 values, got '" + std::string(trim(value)) + "'");
        glm::dvec3 s;
        for (int axis = 0; axis < 3; ++axis) {
            const auto n = parse_number<double>(words[axis]);
            if (!n || !(*n > 0.0) || !std::isfinite(*n))
                fail(path, "spacings must be positive, got '" + std::string(trim(value)) + "'");
            s[axis] = *n;
        }
        header.spacings = s;
    } else if (key == "space directions") {
        if (words.size() != 3) fail(path, "space directions needs 3 vectors, got '" + std::string(trim(value)) + "'");
        glm::dmat3 steps;
        for (int axis = 0; axis < 3; ++axis) {
            const auto v = parse_vector(words[axis]);
            if (!v) fail(path, "bad space directions '" + std::string(trim(value)) + "'");
            steps[axis] = *v;
        }
        header.space_directions = steps;
    } else if (key == "space origin") {
        const auto v = parse_vector(value);
        if (!v) fail(path, "bad space origin '" + std::string(trim(value)) + "'");
        header.origin = *v;
    } else if (key == "space dimension") {
        if (parse_number<int>(value) != 3) fail(path, "space dimension must be 3");
    } else if (key == "endian") {
        if (text == "little") header.endian = Endian::little;
        else if (text == "big") header.endian = Endian::big;
        else fail(path, "bad endian '" + std::string(trim(value)) + "'");
    } else if (key == "encoding") {
        if (text == "raw") header.encoding = "raw";
        else if (text == "gzip" || text == "gz") header.encoding = "gzip";
        else if (text == "ascii" || text == "text" || text == "txt") header.encoding = "ascii";
        else fail(path, "unsupported encoding '" + std::string(trim(value)) + "' (supported: raw, gzip, ascii)");
    } else if (key == "byte skip" || key == "byteskip") {
        const auto n = parse_number<long long>(value);
        if (!n || *n < -1) fail(path, "bad byte skip '" + std::string(trim(value)) + "'");
        header.byte_skip = *n;
    } else if (key == "line skip" || key == "lineskip") {
        const auto n = parse_number<long long>(value);
        if (!n || *n < 0) fail(path, "bad line skip '" + std::string(trim(value)) + "'");
        header.line_skip = *n;
    } else if (key == "data file" || key == "datafile") {
        // Multi-file forms ("LIST", or "fmt %d min max step") would make one volume from several files.
        if (words.empty() || text == "list" || text.starts_with("list ") ||
            (text.find('%') != std::string::npos && words.size() >= 4))
            fail(path, "multi-file data ('data file: " + std::string(trim(value)) + "') is not supported");
        header.data_file = std::string(trim(value));
    } else if (key == "kinds") {
        header.kinds.clear();
        for (auto word : words)
            header.kinds.push_back(lower(word));
    } else if (key == "space") {
        // Which world the directions and origin are in; converted to volren's LPS once the header is read.
        header.space = lower(value);
    }
    // Other fields (kinds, centerings, units, labels, content, min/max, ...) do not change the voxel layout.
}

// A 4D file is a time series when exactly one axis has the kind "time" or "list" (the spec's kinds for a
// sequence of samples) and the others are spatial ("domain", "space"). The deferred per-axis fields are then
// parsed for the three spatial axes: the time axis's `space directions` entry must be "none" (spec: "none" for a
// non-spatial axis), its `spacings` entry (often nan) is dropped.
void resolve_time_axis(const std::filesystem::path& path, NrrdHeader& header) {
    if (header.dimension != 4) return;
    if (header.kinds.size() != 4)
        fail(path, "dimension 4 needs 'kinds' for 4 axes, one of them 'time' or 'list' (a time series)");
    for (int axis = 0; axis < 4; ++axis) {
        const std::string& kind = header.kinds[static_cast<std::size_t>(axis)];
        if (kind == "time" || kind == "list") {
            if (header.time_axis >= 0) fail(path, "kinds name two time or list axes (only one time axis is supported)");
            header.time_axis = axis;
        } else if (kind != "domain" && kind != "space") {
            fail(path, "axis " + std::to_string(axis) + " has kind '" + kind +
                           "': only a time series (one 'time' or 'list' axis, the others 'domain' or 'space') is "
                           "supported, not vector or multi-component data");
        }
    }
    if (header.time_axis < 0) fail(path, "dimension 4 but no axis has kind 'time' or 'list'");
    for (const auto& [key, value] : header.four_axis_fields) {
        const auto words = split_words(value);
        if (words.size() != 4)
            fail(path, key + " needs 4 values for dimension 4, got '" + std::string(trim(value)) + "'");
        const auto time_word = words[static_cast<std::size_t>(header.time_axis)];
        if (key == "space directions" && lower(time_word) != "none")
            fail(path, "space directions: the time axis " + std::to_string(header.time_axis) + " must be 'none'");
        std::string spatial;
        for (std::size_t axis = 0; axis < 4; ++axis)
            if (static_cast<int>(axis) != header.time_axis) spatial += std::string(words[axis]) + " ";
        parse_field(path, header, key, spatial);
    }
}

NrrdHeader parse_header(const std::filesystem::path& path) {
    std::ifstream file(path, std::ios::binary);
    if (!file) fail(path, "cannot open for reading");
    NrrdHeader header;
    std::string line;
    if (!std::getline(file, line) || !line.starts_with("NRRD000") || line.size() < 8 || line[7] < '1' || line[7] > '5')
        fail(path, "not a NRRD file (missing the NRRD000X magic line)");
    std::uint64_t consumed = line.size() + 1;
    bool saw_blank_line = false;
    while (std::getline(file, line)) {
        consumed += line.size() + 1;
        if (consumed > (1u << 20)) fail(path, "header longer than 1 MiB (missing the blank line before the data?)");
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) {
            saw_blank_line = true;
            break;
        }
        if (line.front() == '#') continue;
        if (line.find(":=") != std::string::npos) continue;  // key/value pairs carry no layout
        const std::size_t colon = line.find(": ");
        if (colon == std::string::npos) fail(path, "malformed header line '" + line + "'");
        const std::string key = lower(line.substr(0, colon));
        // The spec puts `dimension` before every per-axis field, so a time series is known by now.
        if (header.dimension == 4 && (key == "spacings" || key == "space directions")) {
            header.four_axis_fields.emplace_back(key, line.substr(colon + 2));
            continue;
        }
        parse_field(path, header, key, std::string_view(line).substr(colon + 2));
    }
    header.header_bytes = consumed;
    if (!saw_blank_line && !header.data_file) fail(path, "header has no data (no blank line and no data file)");
    resolve_time_axis(path, header);
    return header;
}

// Byte offset just past `lines` lines that start at `offset`.
std::uint64_t skip_lines(const std::filesystem::path& path, std::uint64_t offset, long long lines) {
    std::ifstream file(path, std::ios::binary);
    if (!file) fail(path, "cannot open for reading");
    file.seekg(static_cast<std::streamoff>(offset));
    std::string line;
    for (long long n = 0; n < lines; ++n) {
        if (!std::getline(file, line)) fail(path, "line skip " + std::to_string(lines) + " runs past the end");
        offset += line.size() + 1;
    }
    return offset;
}

// Reads the volume's values after skipping skip_values (the frames before the chosen one); the data must hold
// total_values in all.
void read_ascii(const std::filesystem::path& path, std::uint64_t offset, Volume& volume, std::uint64_t skip_values,
                std::uint64_t total_values) {
    std::ifstream file(path, std::ios::binary);
    if (!file) fail(path, "cannot open for reading");
    file.seekg(static_cast<std::streamoff>(offset));
    const std::size_t count = volume.voxel_count();
    const glm::ivec3 d = volume.dims();
    double value = 0.0;
    for (std::uint64_t skipped = 0; skipped < skip_values; ++skipped)
        if (!(file >> value))
            fail(path, "ascii data holds " + std::to_string(skipped) + " values, the header needs " +
                           std::to_string(total_values));
    std::size_t n = 0;
    for (; n < count && (file >> value); ++n) {
        const auto i = static_cast<int>(n % static_cast<std::size_t>(d.x));
        const auto j = static_cast<int>(n / static_cast<std::size_t>(d.x) % static_cast<std::size_t>(d.y));
        const auto k = static_cast<int>(n / (static_cast<std::size_t>(d.x) * static_cast<std::size_t>(d.y)));
        volume.set_value(i, j, k, value);
    }
    if (n < count)
        fail(path, "ascii data holds " + std::to_string(skip_values + n) + " values, the header needs " +
                       std::to_string(total_values));
    for (std::uint64_t later = skip_values + count; later < total_values; ++later)
        if (!(file >> value))
            fail(path, "ascii data holds " + std::to_string(later) + " values, the header needs " +
                           std::to_string(total_values));
    if (file >> value) fail(path, "ascii data holds more values than the header's " + std::to_string(total_values));
}

struct Grid {
    glm::ivec3 dims{0};
    long long frames = 1;  // the time axis's size; 1 for a 3D file
};

// The sizes of the three spatial axes, and of the time axis of a time series. Frames are read one at a time, so
// the time axis must be the slowest (last): each frame is then one contiguous block.
Grid read_grid(const std::filesystem::path& path, const NrrdHeader& header) {
    if (header.sizes.size() != static_cast<std::size_t>(header.dimension))
        fail(path, "sizes must list " + std::to_string(header.dimension) + " values for dimension " +
                       std::to_string(header.dimension));
    Grid grid;
    int spatial = 0;
    for (int axis = 0; axis < header.dimension; ++axis) {
        const long long size = header.sizes[static_cast<std::size_t>(axis)];
        if (size <= 0 || size > INT_MAX)
            fail(path, "sizes must be positive and below 2^31, got " + std::to_string(size));
        if (axis == header.time_axis) grid.frames = size;
        else grid.dims[spatial++] = static_cast<int>(size);
    }
    if (header.time_axis >= 0 && header.time_axis != header.dimension - 1)
        fail(path, "the time axis is axis " + std::to_string(header.time_axis) +
                       ", so the frames are interleaved: volren reads a time series whose time axis is the last "
                       "(e.g. reorder with: unu permute -p 1 2 3 0)");
    return grid;
}

}  // namespace

int nrrd_time_frames(const std::filesystem::path& path) {
    checked_file_size(path);
    return static_cast<int>(read_grid(path, parse_header(path)).frames);
}

namespace {

// Everything the header says about where the chosen frame's voxels are, checked against the data file's size
// (raw encoding) before anything is allocated. check_budget false: the memory budget is not checked (a volume
// read in place, brick by brick, need not fit in memory).
struct NrrdData {
    NrrdHeader header;
    glm::ivec3 dims{0};
    GridPlacement placement;
    std::uint64_t frame = 0, frames = 1;
    std::uint64_t frame_bytes = 0;    // one frame's voxel bytes
    std::filesystem::path data_path;  // the file holding the data (path itself or the detached data file)
    std::uint64_t start = 0;          // the data's first byte, after the line skip
    std::uint64_t raw_offset = 0;     // raw encoding: the first byte of frame 0's voxels
};

NrrdData describe(const std::filesystem::path& path, const LoadOptions& options, bool check_budget) {
    checked_file_size(path);  // "no such file" before anything else
    NrrdData data;
    data.header = parse_header(path);
    const NrrdHeader& header = data.header;

    // Validate the header's required fields ("Basic field specifications" of the spec).
    if (!header.type) fail(path, "missing field 'type'");
    if (header.dimension == 0) fail(path, "missing field 'dimension'");
    const Grid grid = read_grid(path, header);
    const glm::ivec3 dims = grid.dims;
    data.dims = dims;
    data.frame = static_cast<std::uint64_t>(select_time_frame(path, grid.frames, options));
    const std::size_t type_size = scalar_size(*header.type);
    if (type_size > 1 && header.encoding != "ascii" && !header.endian)
        fail(path, "missing field 'endian' (required for multi-byte types)");
    if (header.byte_skip == -1 && header.encoding != "raw") fail(path, "byte skip -1 needs raw encoding");
    // Placement: `space directions` (each column an axis's step, so its length is the spacing) win over
    // `spacings`, as in the NRRD spec. The named spaces are turned into volren's LPS world (docs/formats.md):
    // RAS and LAS flip the axes they name opposite; LPS and the spaces without anatomy (scanner-xyz,
    // 3D-right-handed, ...) are taken as they are.
    GridPlacement& placement = data.placement;
    placement.origin = header.origin;
    if (header.space_directions) {
        split_axis_steps(path, "space directions", *header.space_directions, placement);
    } else {
        placement.spacing = header.spacings.value_or(glm::dvec3(1.0));
    }
    glm::dvec3 to_lps(1.0);
    if (header.space == "right-anterior-superior" || header.space == "ras") to_lps = {-1.0, -1.0, 1.0};
    else if (header.space == "left-anterior-superior" || header.space == "las") to_lps = {1.0, -1.0, 1.0};
    else if (header.space == "right-anterior-superior-time" || header.space == "left-anterior-superior-time")
        fail(path, "space '" + header.space + "' (a time series) is not supported");
    if (to_lps != glm::dvec3(1.0)) {
        placement.origin *= to_lps;
        for (int axis = 0; axis < 3; ++axis)
            placement.direction[axis] *= to_lps;
    }

    LoadOptions budget = options;
    if (!check_budget) budget.max_memory_bytes = std::numeric_limits<std::uint64_t>::max();
    data.frame_bytes = check_volume_size(path, dims, *header.type, budget);
    // The file holds every frame (data_bytes), one after the other; the volume is the chosen one, frame_offset
    // bytes into the data.
    data.frames = static_cast<std::uint64_t>(grid.frames);
    // Half the 64-bit range at most, leaving room for the header offset added to it.
    if (data.frame_bytes > std::numeric_limits<std::uint64_t>::max() / 2 / data.frames)
        fail(path, "the data size (" + std::to_string(data.frames) + " frames of " + format_dims(dims) +
                       ") overflows a 64-bit size");
    const std::uint64_t data_bytes = data.frames * data.frame_bytes;
    data.data_path = header.data_file ? path.parent_path() / *header.data_file : path;
    const std::filesystem::path& data_path = data.data_path;
    try {
        const std::uint64_t data_file_bytes = checked_file_size(data_path);
        data.start = skip_lines(data_path, header.data_file ? 0 : header.header_bytes, header.line_skip);
        if (header.encoding == "raw") {
            // The data must fill the rest of the file exactly: a short file is truncated, a longer one means
            // the sizes or type are wrong (both would otherwise load garbage silently).
            std::uint64_t offset = data.start + static_cast<std::uint64_t>(std::max(header.byte_skip, 0LL));
            if (header.byte_skip == -1) {
                if (data_file_bytes < data.start + data_bytes)
                    fail(data_path, "truncated: " + std::to_string(data_file_bytes - data.start) +
                                        " data bytes, the "
                                        "header needs " +
                                        std::to_string(data_bytes));
                offset = data_file_bytes - data_bytes;  // spec: byte skip -1 means the data ends the file
            }
            if (data_file_bytes < offset + data_bytes)
                fail(data_path,
                     "truncated: " + std::to_string(data_file_bytes > offset ? data_file_bytes - offset : 0) +
                         " data bytes, the header needs " + std::to_string(data_bytes) + " (" + format_dims(dims) +
                         " " + std::string(to_string(*header.type)) + ")");
            if (data_file_bytes > offset + data_bytes)
                fail(data_path, "holds " + std::to_string(data_file_bytes - offset - data_bytes) +
                                    " bytes more than the header's " + format_dims(dims) + " " +
                                    std::string(to_string(*header.type)) + " data");
            data.raw_offset = offset;
        }
    } catch (const Error& error) {
        if (!header.data_file) throw;
        fail(path, std::string("data file ") + error.what());
    }
    return data;
}

}  // namespace

std::optional<VoxelFileLayout> nrrd_in_place_layout(const std::filesystem::path& path, const LoadOptions& options) {
    const NrrdData data = describe(path, options, false);
    if (data.header.encoding != "raw") return std::nullopt;
    return voxel_file_layout(path, data.data_path, data.raw_offset + data.frame * data.frame_bytes, data.dims,
                             *data.header.type, data.header.endian.value_or(Endian::little), data.placement);
}

bool nrrd_inflate_stream(const std::filesystem::path& path, const LoadOptions& options,
                         const std::function<std::span<std::byte>(const VoxelFileLayout&)>& begin,
                         const std::function<void(std::span<const std::byte>)>& sink) {
    const NrrdData data = describe(path, options, false);
    if (data.header.encoding != "gzip") return false;
    const NrrdHeader& header = data.header;
    const std::span<std::byte> window = begin(voxel_file_layout(
        path, data.data_path, 0, data.dims, *header.type, header.endian.value_or(Endian::little), data.placement));
    try {
        inflate_stream(data.data_path, data.start, std::numeric_limits<std::uint64_t>::max(),
                       static_cast<std::uint64_t>(header.byte_skip) + data.frame * data.frame_bytes, data.frame_bytes,
                       window, sink, data.frame + 1 < data.frames);
    } catch (const Error& error) {
        if (!header.data_file) throw;
        fail(path, std::string("data file ") + error.what());
    }
    return true;
}

Volume load_nrrd(const std::filesystem::path& path, const LoadOptions& options) {
    const NrrdData data = describe(path, options, true);
    const NrrdHeader& header = data.header;
    const std::uint64_t frame_offset = data.frame * data.frame_bytes;
    try {
        Volume volume = make_volume(path, data.dims, *header.type, data.placement);
        if (header.encoding == "raw") {
            read_exact(data.data_path, data.raw_offset + frame_offset, volume.bytes());
        } else if (header.encoding == "gzip") {
            // Spec: for compressed encodings the byte skip counts decompressed bytes. Frames after the chosen one
            // are not inflated (so not checked either).
            inflate_exact(data.data_path, data.start, std::numeric_limits<std::uint64_t>::max(),
                          static_cast<std::uint64_t>(header.byte_skip) + frame_offset, volume.bytes(),
                          data.frame + 1 < data.frames);
        } else {
            read_ascii(data.data_path, data.start + static_cast<std::uint64_t>(header.byte_skip), volume,
                       data.frame * volume.voxel_count(), data.frames * volume.voxel_count());
            return volume;
        }
        to_native(volume.bytes(), scalar_size(*header.type), header.endian.value_or(Endian::little));
        return volume;
    } catch (const Error& error) {
        if (!header.data_file) throw;
        fail(path, std::string("data file ") + error.what());
    }
}

}  // namespace volren::io
