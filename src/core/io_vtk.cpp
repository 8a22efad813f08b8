// VTK glue: .vti (vtkXMLImageDataReader). NIfTI (io_nifti.cpp) and DICOM (io_dicom.cpp, through GDCM) have
// their own readers.
// All VTK includes live in this file, the volren_vtk_io target (src/core/CMakeLists.txt), behind io_common.h's
// load_vti: they compile slowly, and no other code should depend on VTK. VTK's own printing is held off while a file
// is read (QuietVtk, which restores the process's settings afterwards) and failures are detected here (an error
// observer, then checks of the output's dims, components and type), so that every problem reaches the caller as
// one "PATH: problem" line.

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <mutex>
#include <optional>
#include <regex>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <vtkCommand.h>
#include <vtkDataArraySelection.h>
#include <vtkDataArray.h>
#include <vtkExecutive.h>
#include <vtkImageData.h>
#include <vtkLogger.h>
#include <vtkMatrix3x3.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLImageDataReader.h>

#include <volren/core/error.h>

#include "io_common.h"

namespace volren::io {
namespace {

// VTK prints its objects' errors and warnings, and its logger's messages, on stderr: process-wide settings. They are
// switched off only while a file is read, and put back as they were after it, so that an application using volren
// and VTK keeps its own VTK settings. Reads are serialised, the settings being the whole process's.
class QuietVtk {
public:
    QuietVtk()
        : lock_(mutex()),
          warnings_(vtkObject::GetGlobalWarningDisplay()),
          verbosity_(vtkLogger::GetCurrentVerbosityCutoff()) {
        vtkObject::GlobalWarningDisplayOff();
        vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
    }
    ~QuietVtk() {
        vtkObject::SetGlobalWarningDisplay(warnings_);
        // The cutoff is stderr's verbosity unless a log file or callback asked for more (volren adds none).
        vtkLogger::SetStderrVerbosity(verbosity_);
    }
    QuietVtk(const QuietVtk&) = delete;
    QuietVtk& operator=(const QuietVtk&) = delete;

private:
    static std::mutex& mutex() {
        static std::mutex reads;
        return reads;
    }
    std::lock_guard<std::mutex> lock_;
    int warnings_;
    vtkLogger::Verbosity verbosity_;
};

// Collects the first error a VTK algorithm reports (vtkErrorMacro invokes ErrorEvent with the message text).
class ErrorObserver : public vtkCommand {
public:
    static ErrorObserver* New() { return new ErrorObserver; }
    void Execute(vtkObject*, unsigned long event, void* call_data) override {
        if (event != vtkCommand::ErrorEvent || !error.empty()) return;
        std::string text = call_data ? static_cast<const char*>(call_data) : "unknown VTK error";
        // Keep only what follows "vtkClass (0x...): " and join the lines: callers want one line.
        if (const auto at = text.rfind("): "); at != std::string::npos) text = text.substr(at + 3);
        std::replace(text.begin(), text.end(), '\n', ' ');
        error = std::string(trim(text));
        if (error.empty()) error = "unknown VTK error";
    }
    std::string error;
};

vtkSmartPointer<ErrorObserver> observe(vtkAlgorithm* algorithm) {
    auto observer = vtkSmartPointer<ErrorObserver>::New();
    algorithm->AddObserver(vtkCommand::ErrorEvent, observer);
    algorithm->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, observer);
    return observer;
}

// VTK scalar types -> volren: the four volren types map directly; int8, int32, uint32 and double are converted
// to float32 (int32 beyond 2^24 loses precision); anything else (64-bit integers, bits) is rejected.
std::optional<ScalarType> direct_type(int vtk_type) {
    switch (vtk_type) {
    case VTK_UNSIGNED_CHAR: return ScalarType::uint8;
    case VTK_UNSIGNED_SHORT: return ScalarType::uint16;
    case VTK_SHORT: return ScalarType::int16;
    case VTK_FLOAT: return ScalarType::float32;
    default: return std::nullopt;
    }
}
bool convertible_type(int vtk_type) {
    return vtk_type == VTK_CHAR || vtk_type == VTK_SIGNED_CHAR || vtk_type == VTK_INT || vtk_type == VTK_UNSIGNED_INT ||
           vtk_type == VTK_DOUBLE;
}

ScalarType volume_type(const std::filesystem::path& path, vtkDataArray* array, bool scaled) {
    const int vtk_type = array->GetDataType();
    if (!direct_type(vtk_type) && !convertible_type(vtk_type))
        fail(path, std::string("unsupported scalar type ") + array->GetDataTypeAsString() +
                       " (supported: uint8, uint16, int16, float32; int8, int32, uint32, float64 become float32)");
    return scaled || !direct_type(vtk_type) ? ScalarType::float32 : *direct_type(vtk_type);
}

template <class Source>
void convert_to_float(const Source* source, float* target, std::size_t count, double slope, double intercept) {
    for (std::size_t n = 0; n < count; ++n)
        target[n] = static_cast<float>(static_cast<double>(source[n]) * slope + intercept);
}

// Copies `count` values starting at source index `first` into the volume at linear index `target_first`:
// a byte copy when the types match, else a conversion (with value * slope + intercept) to float32.
void copy_values(vtkDataArray* array, std::size_t first, std::size_t count, Volume& volume, std::size_t target_first,
                 double slope = 1.0, double intercept = 0.0) {
    const int vtk_type = array->GetDataType();
    const bool identity = slope == 1.0 && intercept == 0.0;
    if (identity && direct_type(vtk_type) == volume.type()) {
        const std::size_t size = scalar_size(volume.type());
        std::memcpy(volume.bytes().data() + target_first * size,
                    static_cast<const std::byte*>(array->GetVoidPointer(0)) + first * size, count * size);
        return;
    }
    float* target = volume.data<float>().data() + target_first;
    switch (vtk_type) {
        vtkTemplateMacro(convert_to_float(static_cast<const VTK_TT*>(array->GetVoidPointer(0)) + first, target, count,
                                          slope, intercept));
    }
}

vtkDataArray* single_component_scalars(const std::filesystem::path& path, vtkImageData* image) {
    if (!image) fail(path, "reader produced no image");
    vtkDataArray* scalars = image->GetPointData()->GetScalars();
    if (!scalars && image->GetPointData()->GetNumberOfArrays() > 0) scalars = image->GetPointData()->GetArray(0);
    if (!scalars) fail(path, "no point data scalars (a missing or unreadable DataArray)");
    if (scalars->GetNumberOfComponents() != 1)
        fail(path, "multi-component data (" + std::to_string(scalars->GetNumberOfComponents()) +
                       " components per voxel) is not supported");
    return scalars;
}

glm::ivec3 image_dims(vtkImageData* image) {
    int d[3];
    image->GetDimensions(d);
    return {d[0], d[1], d[2]};
}

void check_values(const std::filesystem::path& path, vtkDataArray* scalars, glm::ivec3 dims) {
    const auto expected = static_cast<vtkIdType>(dims.x) * dims.y * dims.z;
    if (scalars->GetNumberOfTuples() != expected)
        fail(path, "reader returned " + std::to_string(scalars->GetNumberOfTuples()) + " values for " +
                       format_dims(dims) + " voxels");
}

// The first `limit` bytes of a file, for checks made before VTK reads it.
std::string file_prefix(const std::filesystem::path& path, std::size_t limit) {
    std::ifstream file(path, std::ios::binary);
    if (!file) fail(path, "cannot open for reading");
    std::string text(limit, '\0');
    file.read(text.data(), static_cast<std::streamsize>(limit));
    text.resize(static_cast<std::size_t>(file.gcount()));
    return text;
}

std::uint64_t vtk_xml_type_size(const std::string& name) {
    if (name == "Int8" || name == "UInt8" || name == "Char") return 1;
    if (name == "Int16" || name == "UInt16") return 2;
    if (name == "Int32" || name == "UInt32" || name == "Float32") return 4;
    return 8;
}

// The first bytes of base64 text (whitespace skipped), decoded: enough for a compressed header's first word.
// invalid: set when a byte outside the base64 alphabet (other than whitespace and '=' padding) comes before `bytes`
// are decoded.
std::string base64_prefix(std::string_view text, std::size_t bytes, bool* invalid = nullptr) {
    static constexpr std::string_view alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    std::uint32_t bits = 0;
    int count = 0;
    for (char c : text) {
        if (out.size() >= bytes) break;
        if (std::isspace(static_cast<unsigned char>(c))) continue;
        const std::size_t value = alphabet.find(c);
        if (value == std::string_view::npos) {  // '=' padding ends the data; anything else is not base64
            if (c != '=' && invalid) *invalid = true;
            // The group the padding ends: 2 characters hold 1 byte, 3 hold 2 (VTK encodes a header on its own,
            // so a one-block UInt32 header's 16 bytes end in such a group).
            if (c == '=' && count >= 2) {
                bits <<= 6 * (4 - count);
                for (int shift = 16; shift >= 24 - 8 * (count - 1) && out.size() < bytes; shift -= 8)
                    out.push_back(static_cast<char>((bits >> shift) & 0xff));
            }
            break;
        }
        bits = (bits << 6) | static_cast<std::uint32_t>(value);
        if (++count == 4) {
            for (int shift = 16; shift >= 0; shift -= 8)
                out.push_back(static_cast<char>((bits >> shift) & 0xff));
            bits = 0;
            count = 0;
        }
    }
    return out;
}

// A compressed array starts with VTK's compression header (vtkXMLDataParser::ReadCompressionHeader): the block
// count, the block size, the last block's size, then one compressed size per block, each a header_type word. VTK
// allocates the per-block list from the count before it reads it, so a few corrupt bytes could ask for gigabytes
// (a fuzzed 1.4 KiB file made it take 12 GB). The list is part of the file, so a count whose list the file cannot
// hold is refused here, before VTK reads anything: for every array of the piece whose data this check can see
// (inline binary, or appended raw or base64 data).
// The header's block sizes are checked too: VTK allocates each block's compressed size to read it and its
// uncompressed size to inflate it, so a compressed size beyond the file, or an uncompressed one beyond what the
// array holds (points x components x type size), is refused as well (a fuzzed 1.2 KiB file made VTK ask for
// 2.9 GB for one block).
void check_compression_headers(const std::filesystem::path& path, const std::string& prefix, double points) {
    static const std::regex file_pattern(R"re(<VTKFile([^>]*)>)re"), compressor_pattern(R"re(\bcompressor\s*=)re"),
        header_type_pattern(R"re(\bheader_type\s*=\s*"UInt64")re"),
        big_pattern(R"re(\bbyte_order\s*=\s*"BigEndian")re"), array_pattern(R"re(<DataArray([^>]*)>)re"),
        format_pattern(R"re(\bformat\s*=\s*"(\w+)")re"), offset_pattern(R"re(\boffset\s*=\s*"(\d+)")re"),
        appended_pattern(R"re(<AppendedData([^>]*)>\s*_)re"), encoding_pattern(R"re(\bencoding\s*=\s*"raw")re");
    std::smatch match;
    if (!std::regex_search(prefix, match, file_pattern)) return;
    const std::string file_attributes = match[1];
    if (!std::regex_search(file_attributes, compressor_pattern)) return;  // uncompressed: sizes come from dims
    const std::size_t word = std::regex_search(file_attributes, header_type_pattern) ? 8 : 4;
    const bool big_endian = std::regex_search(file_attributes, big_pattern);
    const std::uint64_t file_bytes = checked_file_size(path);
    // The appended section's start ('_' marker), looked for in the first MiB (VTK writes it after the XML).
    std::optional<std::uint64_t> appended_start;
    bool appended_raw = false;
    const std::string head = prefix.size() < (1u << 20) ? file_prefix(path, 1u << 20) : prefix;
    if (std::regex_search(head, match, appended_pattern)) {
        appended_start = static_cast<std::uint64_t>(match.position(0) + match.length(0));
        appended_raw = std::regex_search(std::string(match[1]), encoding_pattern);
    }
    for (auto it = std::sregex_iterator(prefix.begin(), prefix.end(), array_pattern); it != std::sregex_iterator();
         ++it) {
        const std::string attributes = (*it)[1];
        std::smatch attribute;
        const std::string format =
            std::regex_search(attributes, attribute, format_pattern) ? attribute[1].str() : std::string();
        std::string first;                          // the header's first bytes
        std::uint64_t list_bytes_per_block = word;  // what one block's entry takes in the file
        // VTK decodes a corrupt base64 header its own way (a fuzzed file with one stray byte in it made VTK ask for
        // 14 GB): a header that is not base64 is refused rather than guessed at.
        bool not_base64 = false;
        if (format == "binary") {
            const auto content = static_cast<std::size_t>(it->position(0) + it->length(0));
            first = base64_prefix(std::string_view(prefix).substr(content), 4 * word, &not_base64);
            list_bytes_per_block = word * 4 / 3;
        } else if (format == "appended" && appended_start && std::regex_search(attributes, attribute, offset_pattern)) {
            std::uint64_t offset = 0;
            try {
                offset = std::stoull(attribute[1]);
            } catch (const std::exception&) {
                fail(path, "bad DataArray offset '" + std::string(attribute[1]) + "'");
            }
            if (offset > file_bytes - std::min(file_bytes, *appended_start)) continue;  // VTK reports it
            std::ifstream file(path, std::ios::binary);
            file.seekg(static_cast<std::streamoff>(*appended_start + offset));
            std::string text(appended_raw ? 4 * word : 4 * ((4 * word + 2) / 3) + 16, '\0');
            file.read(text.data(), static_cast<std::streamsize>(text.size()));
            text.resize(static_cast<std::size_t>(std::max<std::streamsize>(file.gcount(), 0)));
            first = appended_raw ? text : base64_prefix(text, 4 * word, &not_base64);
            if (!appended_raw) list_bytes_per_block = word * 4 / 3;
        } else {
            continue;  // ascii has no header; an appended array without a section: VTK reports it
        }
        if (not_base64) fail(path, "a compressed DataArray's header holds a byte that is not base64");
        // A base64 header whose padding comes before three words (four, with a block) is cut short: VTK decodes past
        // the padding its own way (an appended header starting with "=" made it ask for 10.6 GB, found by
        // fuzz_vti). A raw one cut short by the file's end VTK reports itself.
        const bool base64 = !(format == "appended" && appended_raw);
        if (base64 && first.size() < 3 * word)
            fail(path, "a compressed DataArray's header is cut short (" + std::to_string(first.size()) +
                           " of at least " + std::to_string(3 * word) + " bytes before its base64 ends)");
        if (first.size() < word) continue;  // too short to hold a header: VTK reports it
        // Header word n: the block count, the block size, the last block's size, the first block's compressed size.
        auto header_word = [&](std::size_t n) {
            std::uint64_t value = 0;
            for (std::size_t b = 0; b < word; ++b) {
                const auto byte = static_cast<std::uint8_t>(first[n * word + (big_endian ? b : word - 1 - b)]);
                value = (value << 8) | byte;
            }
            return value;
        };
        const std::uint64_t count = header_word(0);
        if (count > file_bytes / list_bytes_per_block)
            fail(path, "a compressed DataArray's header claims " + std::to_string(count) +
                           " blocks, more than the file's " + std::to_string(file_bytes) + " bytes can list");
        if (base64 && count > 0 && first.size() < 4 * word)
            fail(path, "a compressed DataArray's header is cut short (" + std::to_string(first.size()) + " of " +
                           std::to_string(4 * word) + " bytes before its base64 ends)");
        if (first.size() < 4 * word) continue;  // a raw header cut short by the file's end: VTK reports it
        const std::uint64_t block = header_word(1), last = header_word(2), compressed = header_word(3);
        // What the array holds: its points x components x type size (the type and count from its attributes).
        static const std::regex type_pattern(R"re(\btype\s*=\s*"(\w+)")re"),
            components_pattern(R"re(\bNumberOfComponents\s*=\s*"(\d+)")re");
        const double type_size = std::regex_search(attributes, attribute, type_pattern)
                                     ? static_cast<double>(vtk_xml_type_size(attribute[1]))
                                     : 8.0;
        double components = 1.0;
        if (std::regex_search(attributes, attribute, components_pattern)) {
            try {
                components = std::stod(attribute[1]);
            } catch (const std::exception&) {
                components = 1e30;  // too many digits: the sizes below are refused against it anyway
            }
        }
        // A <FieldData> array's size is its own, not the points': only the compressed size bounds it.
        const auto position = static_cast<std::size_t>(it->position(0));
        const std::size_t field_open = prefix.rfind("<FieldData", position);
        const bool field_data = field_open != std::string::npos && prefix.find("</FieldData>", field_open) > position;
        const double array_bytes = field_data ? 1e300 : points * components * type_size;
        const double uncompressed = count == 0 ? 0.0
                                               : static_cast<double>(count - 1) * static_cast<double>(block) +
                                                     static_cast<double>(last == 0 ? block : last);
        // A point-data array's blocks must inflate to exactly its bytes, its piece's points x components x type
        // size: VTK reads the blocks a range needs by index, and a header with fewer (a count of 0 in one fuzzed
        // file) made it read a block list that is not there (a null pointer). Its piece is the <Piece> before it.
        const std::size_t point_open = prefix.rfind("<PointData", position);
        const bool point_data =
            !field_data && point_open != std::string::npos && prefix.find("</PointData>", point_open) > position;
        static const std::regex numeric_type_pattern(
            R"re(\btype\s*=\s*"(Int8|UInt8|Int16|UInt16|Int32|UInt32|Int64|UInt64|Float32|Float64)")re"),
            piece_extent_pattern(
                R"re(^<Piece[^>]*\bExtent\s*=\s*"\s*(-?\d+)\s+(-?\d+)\s+(-?\d+)\s+(-?\d+)\s+(-?\d+)\s+(-?\d+)\s*")re");
        if (point_data && std::regex_search(attributes, attribute, numeric_type_pattern)) {
            double piece_points = points;
            const std::size_t piece_open = prefix.rfind("<Piece", position);
            std::smatch extent;
            if (piece_open != std::string::npos &&
                std::regex_search(prefix.cbegin() + static_cast<std::ptrdiff_t>(piece_open), prefix.cend(), extent,
                                  piece_extent_pattern)) {
                piece_points = 1.0;
                for (int axis = 0; axis < 3; ++axis) {
                    long long bounds[2] = {0, -1};
                    for (int side = 0; side < 2; ++side) {
                        const std::string text = extent[1 + 2 * axis + side];
                        std::from_chars(text.data(), text.data() + text.size(), bounds[side]);  // checked above
                    }
                    piece_points *= static_cast<double>(std::max(0LL, bounds[1] - bounds[0] + 1));
                }
            }
            const double expected = piece_points * components * type_size;
            if (uncompressed != expected)
                fail(path, "a compressed point-data array's header claims " + std::to_string(count) +
                               " block(s) inflating to " +
                               std::to_string(static_cast<std::uint64_t>(std::min(uncompressed, 1e19))) +
                               " bytes, not its " +
                               std::to_string(static_cast<std::uint64_t>(std::min(expected, 1e19))) + " bytes of data");
        }
        // (The nominal block size may exceed a one-block array: VTK inflates the last block to its own size.)
        if (uncompressed > array_bytes)
            fail(path, "a compressed DataArray's header claims " + std::to_string(count) + " block(s) inflating to " +
                           std::to_string(static_cast<std::uint64_t>(std::min(uncompressed, 1e19))) +
                           " bytes, more than its " + std::to_string(static_cast<std::uint64_t>(array_bytes)) +
                           " bytes of data");
        if (count > 0 && compressed > file_bytes)
            fail(path, "a compressed DataArray's first block claims " + std::to_string(compressed) +
                           " compressed bytes, more than the file's " + std::to_string(file_bytes));
    }
}

}  // namespace

Volume load_vti(const std::filesystem::path& path, const LoadOptions& options) {
    checked_file_size(path);
    // Before VTK allocates: the WholeExtent (and the first array's type and components) from the file's start,
    // per VTK's XML file formats (<ImageData WholeExtent="x0 x1 y0 y1 z0 z1" ...>).
    const std::string prefix = file_prefix(path, 64 * 1024);
    if (prefix.find("<VTKFile") == std::string::npos || prefix.find("ImageData") == std::string::npos)
        fail(path, "not a VTK XML image data file (no <VTKFile type=\"ImageData\">)");
    std::smatch match;
    static const std::regex extent_pattern(
        R"re(<ImageData[^>]*WholeExtent\s*=\s*"\s*(-?\d+)\s+(-?\d+)\s+(-?\d+)\s+(-?\d+)\s+(-?\d+)\s+(-?\d+)\s*")re");
    if (!std::regex_search(prefix, match, extent_pattern)) fail(path, "no readable WholeExtent in <ImageData>");
    glm::ivec3 dims;
    long long whole[6] = {0, 0, 0, 0, 0, 0};
    for (int axis = 0; axis < 3; ++axis) {
        // VTK's extents are ints: a value outside int's range (std::stoll would throw std::out_of_range past
        // long long's, found by fuzz_vti) is refused here, which also keeps high - low from overflowing.
        long long bounds[2] = {0, 0};
        for (int side = 0; side < 2; ++side) {
            const std::string text = match[1 + 2 * axis + side];
            const auto result = std::from_chars(text.data(), text.data() + text.size(), bounds[side]);
            if (result.ec != std::errc() || bounds[side] < INT32_MIN || bounds[side] > INT32_MAX)
                fail(path, "WholeExtent value " + text.substr(0, 40) + " is outside the range of an int");
        }
        const long long low = bounds[0], high = bounds[1];
        if (high < low || high - low + 1 > INT32_MAX)
            fail(path,
                 "WholeExtent " + std::to_string(low) + " " + std::to_string(high) + " gives a non-positive size");
        dims[axis] = static_cast<int>(high - low + 1);
        whole[2 * axis] = low;
        whole[2 * axis + 1] = high;
    }
    // The <Piece Extent>s must lie inside the WholeExtent and cover it (one piece: equal to it): VTK 9.1's XML
    // reader fails on a piece that reaches outside, and leaves the points no piece covers unread, but in both
    // cases leaks the arrays it had made (found by fuzz_vti; docs/robustness.md item 27).
    static const std::regex piece_pattern(
        R"re(<Piece[^>]*\bExtent\s*=\s*"\s*(-?\d+)\s+(-?\d+)\s+(-?\d+)\s+(-?\d+)\s+(-?\d+)\s+(-?\d+)\s*")re");
    long long covered[6] = {INT64_MAX, INT64_MIN, INT64_MAX, INT64_MIN, INT64_MAX, INT64_MIN};
    double piece_points = 0.0;
    int pieces = 0;
    // Only the XML part: the appended data after <AppendedData> is bytes, whatever text they happen to spell.
    const std::string xml = prefix.substr(0, prefix.find("<AppendedData"));
    for (auto it = std::sregex_iterator(xml.begin(), xml.end(), piece_pattern); it != std::sregex_iterator();
         ++it, ++pieces) {
        long long piece[6];
        bool empty = false;  // an empty piece (high < low on an axis, as a writer splitting too finely emits)
        for (int bound = 0; bound < 6; ++bound) {
            const std::string text = (*it)[1 + bound];
            if (std::from_chars(text.data(), text.data() + text.size(), piece[bound]).ec != std::errc())
                fail(path, "a <Piece Extent> bound " + text.substr(0, 40) + " is outside the range of an int");
        }
        for (int axis = 0; axis < 3; ++axis)
            empty = empty || piece[2 * axis + 1] < piece[2 * axis];
        if (empty) continue;
        for (int bound = 0; bound < 6; ++bound) {
            const std::string text = (*it)[1 + bound];
            const long long low = whole[bound - bound % 2], high = whole[bound - bound % 2 + 1];
            if (piece[bound] < low || piece[bound] > high)
                fail(path, "a <Piece Extent> bound " + text.substr(0, 40) + " on " + "xyz"[bound / 2] +
                               " lies outside the WholeExtent's " + std::to_string(low) + " .. " +
                               std::to_string(high));
        }
        double points = 1.0;
        for (int axis = 0; axis < 3; ++axis) {
            covered[2 * axis] = std::min(covered[2 * axis], piece[2 * axis]);
            covered[2 * axis + 1] = std::max(covered[2 * axis + 1], piece[2 * axis + 1]);
            points *= static_cast<double>(std::max(0LL, piece[2 * axis + 1] - piece[2 * axis] + 1));
        }
        piece_points += points;
    }
    if (pieces > 0) {
        const double whole_points = static_cast<double>(dims.x) * dims.y * dims.z;
        bool spans = true;
        for (int bound = 0; bound < 6; ++bound)
            spans = spans && covered[bound] == whole[bound];
        if (!spans || piece_points < whole_points)
            fail(path, "the <Piece Extent>s (" + std::to_string(pieces) + ") do not cover the WholeExtent " +
                           std::to_string(whole[0]) + " " + std::to_string(whole[1]) + " " + std::to_string(whole[2]) +
                           " " + std::to_string(whole[3]) + " " + std::to_string(whole[4]) + " " +
                           std::to_string(whole[5]));
    }
    // The array volren reads: the point data's active Scalars (<PointData Scalars="NAME">, as ParaView writes
    // it, often after a gradient or normals array), else the first array, as VTK's reader makes it active.
    std::uint64_t bytes_per_voxel = 4;
    std::string scalars_name;
    static const std::regex point_data_pattern(R"re(<PointData([^>]*)>)re"),
        scalars_pattern(R"re(\bScalars\s*=\s*"([^"]*)")re");
    if (std::regex_search(prefix, match, point_data_pattern)) {
        const std::string attributes = match[1];
        std::smatch name;
        if (std::regex_search(attributes, name, scalars_pattern)) scalars_name = name[1];
    }
    std::string array_attributes;
    static const std::regex first_array_pattern(R"re(<PointData[^>]*>\s*<DataArray([^>]*)>)re"),
        any_array_pattern(R"re(<DataArray([^>]*)>)re"), name_pattern(R"re(\bName\s*=\s*"([^"]*)")re");
    if (scalars_name.empty()) {
        if (std::regex_search(prefix, match, first_array_pattern)) array_attributes = match[1];
    } else {
        for (auto it = std::sregex_iterator(prefix.begin(), prefix.end(), any_array_pattern);
             it != std::sregex_iterator(); ++it) {
            const std::string attributes = (*it)[1];
            std::smatch name;
            if (std::regex_search(attributes, name, name_pattern) && name[1] == scalars_name) {
                array_attributes = attributes;
                break;
            }
        }
    }
    if (!array_attributes.empty()) {
        const std::string attributes = array_attributes;
        static const std::regex type_pattern(R"re(type\s*=\s*"(\w+)")re"),
            components_pattern(R"re(NumberOfComponents\s*=\s*"(\d+)")re");
        std::smatch attribute;
        if (std::regex_search(attributes, attribute, type_pattern)) bytes_per_voxel = vtk_xml_type_size(attribute[1]);
        if (std::regex_search(attributes, attribute, components_pattern) && attribute[1] != "1")
            fail(path,
                 "multi-component data (" + std::string(attribute[1]) + " components per voxel) is not supported");
    }
    check_budget(path, dims, bytes_per_voxel, options);
    check_compression_headers(path, prefix, static_cast<double>(dims.x) * dims.y * dims.z);

    const QuietVtk quiet;
    vtkNew<vtkXMLImageDataReader> reader;
    const auto observer = observe(reader);
    reader->SetFileName(path.c_str());
    if (!scalars_name.empty()) {
        // Only the active array is read (the budget above is for it alone).
        reader->UpdateInformation();
        if (!observer->error.empty()) fail(path, observer->error);
        vtkDataArraySelection* selection = reader->GetPointDataArraySelection();
        if (!selection->ArrayExists(scalars_name.c_str()))
            fail(path, "the active Scalars array '" + scalars_name + "' is not in the point data");
        selection->DisableAllArrays();
        selection->EnableArray(scalars_name.c_str());
    }
    reader->Update();
    if (!observer->error.empty()) fail(path, observer->error);
    vtkImageData* image = reader->GetOutput();
    vtkDataArray* scalars = single_component_scalars(path, image);
    if (image_dims(image) != dims)
        fail(path,
             "reader returned " + format_dims(image_dims(image)) + " voxels, WholeExtent says " + format_dims(dims));
    check_values(path, scalars, dims);

    double spacing[3], origin[3];
    int extent[6];
    image->GetSpacing(spacing);
    image->GetOrigin(origin);
    image->GetExtent(extent);
    // VTK 9's image data: point (i,j,k) of the extent sits at origin + Direction * (ijk * spacing), Direction
    // (the XML attribute, row-major) holding index axis a's world direction in its column a, like volren's. An
    // extent that does not start at 0 moves volren's origin (index 0) to the extent's first point. VTK's world
    // has no anatomy of its own; it is taken as volren's LPS (docs/formats.md).
    GridPlacement placement;
    placement.spacing = glm::dvec3(spacing[0], spacing[1], spacing[2]);
    glm::dmat3 columns(1.0);
    if (vtkMatrix3x3* direction = image->GetDirectionMatrix())
        for (int row = 0; row < 3; ++row)
            for (int column = 0; column < 3; ++column)
                columns[column][row] = direction->GetElement(row, column);
    placement.direction = checked_direction(path, "Direction", columns);
    placement.origin = glm::dvec3(origin[0], origin[1], origin[2]) +
                       placement.direction * (glm::dvec3(extent[0], extent[2], extent[4]) * placement.spacing);
    Volume volume = make_volume(path, dims, volume_type(path, scalars, false), placement);
    copy_values(scalars, 0, volume.voxel_count(), volume, 0);
    return volume;
}

}  // namespace volren::io
