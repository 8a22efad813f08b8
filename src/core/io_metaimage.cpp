// MetaImage (.mha attached, .mhd + ElementDataFile) reader: our own header parser and data reader. The header
// is validated against the file size and the memory budget before any data is read: vtkMetaImageReader throws
// std::bad_alloc on a header asking for 2048^3 (PLATFORM-NOTES.md). Field names follow MetaIO's MetaImage
// (itk.org/Wiki/ITK/MetaIO/Documentation): "Key = Value" lines, ElementDataFile last.

#include <charconv>
#include <climits>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <volren/core/error.h>

#include "io_common.h"

namespace volren::io {
namespace {

struct MetaHeader {
    int ndims = 0;
    std::vector<long long> dim_size;
    std::optional<ScalarType> type;
    std::optional<glm::dvec3> spacing;
    std::optional<glm::dvec3> element_size;
    glm::dvec3 origin{0.0};
    glm::dmat3 direction{1.0};
    Endian endian = Endian::little;
    long long header_size = 0;
    bool compressed = false;
    std::optional<std::uint64_t> compressed_size;
    std::string data_file;
    std::uint64_t header_bytes = 0;  // offset just past the ElementDataFile line
};

std::vector<double> parse_numbers(const std::filesystem::path& path, const std::string& key, const std::string& value,
                                  std::size_t count) {
    std::istringstream stream(value);
    std::vector<double> numbers;
    double number = 0.0;
    while (stream >> number)
        numbers.push_back(number);
    if (!stream.eof() || numbers.size() != count)
        fail(path, key + " needs " + std::to_string(count) + " numbers, got '" + value + "'");
    for (double n : numbers)
        if (!std::isfinite(n)) fail(path, key + " holds a non-finite number: '" + value + "'");
    return numbers;
}

bool parse_bool(const std::filesystem::path& path, const std::string& key, const std::string& value) {
    const std::string text = lower(value);
    if (text == "true" || text == "1") return true;
    if (text == "false" || text == "0") return false;
    fail(path, key + " must be True or False, got '" + value + "'");
}

std::optional<ScalarType> parse_element_type(const std::string& name) {
    if (name == "MET_UCHAR") return ScalarType::uint8;
    if (name == "MET_USHORT") return ScalarType::uint16;
    if (name == "MET_SHORT") return ScalarType::int16;
    if (name == "MET_FLOAT") return ScalarType::float32;
    return std::nullopt;
}

void parse_field(const std::filesystem::path& path, MetaHeader& header, const std::string& key,
                 const std::string& value) {
    const std::string name = lower(key);
    if (name == "objecttype") {
        if (lower(value) != "image") fail(path, "ObjectType '" + value + "' is not Image");
    } else if (name == "ndims") {
        const auto n = parse_numbers(path, key, value, 1)[0];
        if (n != 3.0) fail(path, "NDims " + value + " is not supported (volumes need NDims = 3)");
        header.ndims = 3;
    } else if (name == "dimsize") {
        header.dim_size.clear();
        std::istringstream stream(value);
        std::string word;
        while (stream >> word) {
            long long n = 0;
            const auto result = std::from_chars(word.data(), word.data() + word.size(), n);
            if (result.ec != std::errc() || result.ptr != word.data() + word.size())
                fail(path, "bad DimSize '" + value + "'");
            header.dim_size.push_back(n);
        }
    } else if (name == "elementtype") {
        header.type = parse_element_type(value);
        if (!header.type)
            fail(path, "unsupported type '" + value + "' (supported: MET_UCHAR, MET_USHORT, MET_SHORT, MET_FLOAT)");
    } else if (name == "elementspacing" || name == "elementsize") {
        const auto n = parse_numbers(path, key, value, 3);
        for (double s : n)
            if (!(s > 0.0)) fail(path, key + " must be positive, got '" + value + "'");
        (name == "elementspacing" ? header.spacing : header.element_size) = glm::dvec3(n[0], n[1], n[2]);
    } else if (name == "offset" || name == "origin" || name == "position") {
        const auto n = parse_numbers(path, key, value, 3);
        header.origin = glm::dvec3(n[0], n[1], n[2]);
    } else if (name == "transformmatrix" || name == "rotation" || name == "orientation") {
        // MetaIO lists the axes one after another: values 3a..3a+2 are index axis a's direction (ITK's
        // MetaImageIO::ReadImageInformation sets direction column a from them), in ITK's LPS world.
        const auto n = parse_numbers(path, key, value, 9);
        glm::dmat3 columns;
        for (int axis = 0; axis < 3; ++axis)
            columns[axis] = glm::dvec3(n[3 * axis], n[3 * axis + 1], n[3 * axis + 2]);
        header.direction = checked_direction(path, key, columns);
    } else if (name == "binarydatabyteordermsb" || name == "elementbyteordermsb") {
        header.endian = parse_bool(path, key, value) ? Endian::big : Endian::little;
    } else if (name == "binarydata") {
        if (!parse_bool(path, key, value)) fail(path, "ASCII MetaImage data (BinaryData = False) is not supported");
    } else if (name == "elementnumberofchannels") {
        if (parse_numbers(path, key, value, 1)[0] != 1.0)
            fail(path, "multi-component data (ElementNumberOfChannels = " + value + ") is not supported");
    } else if (name == "compresseddata") {
        header.compressed = parse_bool(path, key, value);
    } else if (name == "compresseddatasize") {
        const auto n = parse_numbers(path, key, value, 1)[0];
        // Bounded so that the conversion to an integer is defined (1e30 would be undefined behaviour).
        if (n < 0 || n != std::floor(n) || n > 0x1p62) fail(path, "bad CompressedDataSize '" + value + "'");
        header.compressed_size = static_cast<std::uint64_t>(n);
    } else if (name == "headersize") {
        const auto n = parse_numbers(path, key, value, 1)[0];
        if (n < -1 || n != std::floor(n) || n > 0x1p62) fail(path, "bad HeaderSize '" + value + "'");
        header.header_size = static_cast<long long>(n);
    } else if (name == "elementdatafile") {
        const std::string text = lower(value);
        if (text == "list" || text.starts_with("list ") || value.find('%') != std::string::npos)
            fail(path, "multi-file data (ElementDataFile = " + value + ") is not supported");
        if (value.empty()) fail(path, "empty ElementDataFile");
        header.data_file = value;
    }
    // Other fields (CenterOfRotation, Comment, ...) do not change the voxel layout; AnatomicalOrientation only
    // describes the directions, which ITK's reader ignores too (TransformMatrix is always in LPS).
}

MetaHeader parse_header(const std::filesystem::path& path) {
    std::ifstream file(path, std::ios::binary);
    if (!file) fail(path, "cannot open for reading");
    MetaHeader header;
    std::string line;
    std::uint64_t consumed = 0;
    while (header.data_file.empty() && std::getline(file, line)) {
        consumed += line.size() + 1;
        if (consumed > (1u << 20)) fail(path, "header longer than 1 MiB without ElementDataFile");
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (trim(line).empty()) continue;
        const std::size_t equals = line.find('=');
        if (equals == std::string::npos) fail(path, "malformed header line '" + line.substr(0, 80) + "'");
        parse_field(path, header, std::string(trim(std::string_view(line).substr(0, equals))),
                    std::string(trim(std::string_view(line).substr(equals + 1))));
    }
    if (header.data_file.empty()) fail(path, "not a MetaImage header (no ElementDataFile)");
    header.header_bytes = consumed;
    return header;
}

// What the header says about where the voxels are, checked against the data file's size before anything is
// allocated. check_budget false: the memory budget is not checked (a volume read in place need not fit in memory).
struct MetaData {
    MetaHeader header;
    glm::ivec3 dims{0};
    glm::dvec3 spacing{1.0};
    std::filesystem::path data_path;
    std::uint64_t offset = 0;     // the data's first byte in data_path
    std::uint64_t available = 0;  // bytes from offset to the end of data_path
};

MetaData describe(const std::filesystem::path& path, const LoadOptions& options, bool check_budget) {
    checked_file_size(path);
    MetaData data;
    data.header = parse_header(path);
    const MetaHeader& header = data.header;
    if (header.ndims == 0) fail(path, "missing NDims");
    if (header.dim_size.size() != 3) fail(path, "DimSize must list 3 values for NDims = 3");
    if (!header.type) fail(path, "missing ElementType");
    glm::ivec3& dims = data.dims;
    for (int axis = 0; axis < 3; ++axis) {
        if (header.dim_size[axis] <= 0 || header.dim_size[axis] > INT_MAX)
            fail(path, "DimSize must be positive and below 2^31, got " + std::to_string(header.dim_size[axis]));
        dims[axis] = static_cast<int>(header.dim_size[axis]);
    }
    data.spacing = header.spacing.value_or(header.element_size.value_or(glm::dvec3(1.0)));
    LoadOptions budget = options;
    if (!check_budget) budget.max_memory_bytes = std::numeric_limits<std::uint64_t>::max();
    const std::uint64_t data_bytes = check_volume_size(path, dims, *header.type, budget);

    const bool local = lower(header.data_file) == "local";
    data.data_path = local ? path : path.parent_path() / header.data_file;
    const std::filesystem::path& data_path = data.data_path;
    std::uint64_t data_file_bytes = 0;
    try {
        data_file_bytes = checked_file_size(data_path);
    } catch (const Error& error) {
        fail(path, std::string("data file ") + error.what());
    }
    std::uint64_t& offset = data.offset;
    offset = (local ? header.header_bytes : 0) + static_cast<std::uint64_t>(std::max(header.header_size, 0LL));
    if (header.header_size == -1) {
        // MetaIO: HeaderSize = -1 means the data is the last bytes of the file.
        if (header.compressed) fail(path, "HeaderSize = -1 needs uncompressed data");
        if (data_file_bytes < data_bytes)
            fail(data_path, "truncated: file holds " + std::to_string(data_file_bytes) + " bytes, the header needs " +
                                std::to_string(data_bytes));
        offset = data_file_bytes - data_bytes;
    }
    if (offset > data_file_bytes)
        fail(data_path, "data offset " + std::to_string(offset) + " is past the end of the file");
    data.available = data_file_bytes - offset;
    const std::uint64_t available = data.available;
    if (!header.compressed) {
        // Exact: fewer bytes is a truncated file, more means DimSize or ElementType is wrong.
        if (available < data_bytes)
            fail(data_path, "truncated: " + std::to_string(available) + " data bytes, the header needs " +
                                std::to_string(data_bytes) + " (" + format_dims(dims) + " " +
                                std::string(to_string(*header.type)) + ")");
        if (available > data_bytes)
            fail(data_path, "holds " + std::to_string(available - data_bytes) + " bytes more than the header's " +
                                format_dims(dims) + " " + std::string(to_string(*header.type)) + " data");
    } else if (header.compressed_size && *header.compressed_size > available) {
        fail(data_path, "truncated: CompressedDataSize is " + std::to_string(*header.compressed_size) + " but only " +
                            std::to_string(available) + " bytes follow the header");
    }
    return data;
}

}  // namespace

std::optional<VoxelFileLayout> metaimage_in_place_layout(const std::filesystem::path& path,
                                                         const LoadOptions& options) {
    const MetaData data = describe(path, options, false);
    if (data.header.compressed) return std::nullopt;
    return voxel_file_layout(path, data.data_path, data.offset, data.dims, *data.header.type, data.header.endian,
                             GridPlacement{data.spacing, data.header.origin, data.header.direction});
}

bool metaimage_inflate_stream(const std::filesystem::path& path, const LoadOptions& options,
                              const std::function<std::span<std::byte>(const VoxelFileLayout&)>& begin,
                              const std::function<void(std::span<const std::byte>)>& sink) {
    const MetaData data = describe(path, options, false);
    if (!data.header.compressed) return false;
    const MetaHeader& header = data.header;
    const std::span<std::byte> window =
        begin(voxel_file_layout(path, data.data_path, 0, data.dims, *header.type, header.endian,
                                GridPlacement{data.spacing, header.origin, header.direction}));
    inflate_stream(data.data_path, data.offset, header.compressed_size.value_or(data.available), 0,
                   *volume_size_bytes(data.dims, *header.type), window, sink);
    return true;
}

Volume load_metaimage(const std::filesystem::path& path, const LoadOptions& options) {
    const MetaData data = describe(path, options, true);
    const MetaHeader& header = data.header;
    Volume volume =
        make_volume(path, data.dims, *header.type, GridPlacement{data.spacing, header.origin, header.direction});
    if (header.compressed)  // MetaIO compresses with zlib's deflate (zlib stream format)
        inflate_exact(data.data_path, data.offset, header.compressed_size.value_or(data.available), 0, volume.bytes());
    else read_exact(data.data_path, data.offset, volume.bytes());
    to_native(volume.bytes(), scalar_size(*header.type), header.endian);
    return volume;
}

}  // namespace volren::io
