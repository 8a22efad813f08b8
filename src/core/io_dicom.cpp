// DICOM series through GDCM (Debian's libgdcm, the library ITK and 3D Slicer read DICOM with).
//
// Two passes, so that nothing the files ask for is allocated before it is validated:
//   1. headers only (GDCM stops before Pixel Data): the files are grouped by series, one series is chosen, every
//      frame becomes a slice with its position, orientation, pixel spacing and rescale, and the slices are sorted
//      along the slice normal and checked for parallel, evenly spaced, unsheared placement;
//   2. pixels: GDCM decodes each file (whatever its transfer syntax), the values are rescaled once, into the
//      smallest volren type that holds them exactly.
//
// Every rule cites the part of the standard it follows: PS3.3 (information objects), PS3.5 (encoding).

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <zlib.h>

#include <gdcmAttribute.h>
#include <gdcmDataSet.h>
#include <gdcmDictEntry.h>
#include <gdcmDicts.h>
#include <gdcmGlobal.h>
#include <gdcmImage.h>
#include <gdcmImageHelper.h>
#include <gdcmImageReader.h>
#include <gdcmPhotometricInterpretation.h>
#include <gdcmPixelFormat.h>
#include <gdcmReader.h>
#include <gdcmVR.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmTrace.h>
#include <gdcmTransferSyntax.h>
#include <gdcmUIDs.h>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>

#include <volren/core/error.h>

#include "io_common.h"

namespace volren::io {
namespace {

// Tags (PS3.6 data dictionary) of the attributes read here.
const gdcm::Tag transfer_syntax_tag(0x0002, 0x0010);
const gdcm::Tag series_uid_tag(0x0020, 0x000e), series_description_tag(0x0008, 0x103e);
const gdcm::Tag position_tag(0x0020, 0x0032), orientation_tag(0x0020, 0x0037);
const gdcm::Tag pixel_spacing_tag(0x0028, 0x0030), slice_thickness_tag(0x0018, 0x0050),
    spacing_between_slices_tag(0x0018, 0x0088);
const gdcm::Tag intercept_tag(0x0028, 0x1052), slope_tag(0x0028, 0x1053);
const gdcm::Tag rows_tag(0x0028, 0x0010), pixel_data_tag(0x7fe0, 0x0010);
// Enhanced (multi-frame functional group) objects, PS3.3 C.7.6.16.
const gdcm::Tag shared_groups_tag(0x5200, 0x9229), per_frame_groups_tag(0x5200, 0x9230);
const gdcm::Tag plane_position_tag(0x0020, 0x9113), plane_orientation_tag(0x0020, 0x9116),
    pixel_measures_tag(0x0028, 0x9110), value_transformation_tag(0x0028, 0x9145);
const gdcm::Tag detector_information_tag(0x0054, 0x0022);  // NM, PS3.3 C.8.4.11

void silence_gdcm() {
    static std::once_flag once;
    std::call_once(once, [] {
        // GDCM reports on std::cerr; every problem reaches the caller as one "PATH: problem" line instead.
        gdcm::Trace::SetDebug(false);
        gdcm::Trace::SetWarning(false);
        gdcm::Trace::SetError(false);
    });
}

// Removes a value's trailing padding: PS3.5 6.2 pads values to an even length with a space (a NUL for UI).
void remove_padding(std::string& text) {
    while (!text.empty() && (text.back() == ' ' || text.back() == '\0'))
        text.pop_back();
}

// The value of a string-valued element (UI, LO, CS, DS) without its padding.
std::optional<std::string> element_text(const gdcm::DataSet& data_set, const gdcm::Tag& tag) {
    if (!data_set.FindDataElement(tag)) return std::nullopt;
    const gdcm::ByteValue* value = data_set.GetDataElement(tag).GetByteValue();
    if (!value) return std::nullopt;
    std::string text(value->GetPointer(), value->GetLength());
    remove_padding(text);
    return std::string(trim(text));
}

// A Decimal String (PS3.5 6.2: up to 16 characters a value, values separated by '\') with `count` values;
// std::nullopt when the element is absent or empty, an error naming the attribute when it is malformed.
std::optional<std::vector<double>> decimals(const std::filesystem::path& file, const gdcm::DataSet& data_set,
                                            const gdcm::Tag& tag, const char* name, std::size_t count) {
    const auto text = element_text(data_set, tag);
    if (!text || text->empty()) return std::nullopt;
    std::vector<double> values;
    std::size_t start = 0;
    while (start <= text->size()) {
        const std::size_t end = std::min(text->find('\\', start), text->size());
        const std::string_view field = trim(std::string_view(*text).substr(start, end - start));
        double value = 0.0;
        // from_chars rejects a leading '+', which DS allows.
        const char* first = field.data() + (!field.empty() && field.front() == '+' ? 1 : 0);
        const auto [ptr, error] = std::from_chars(first, field.data() + field.size(), value);
        if (field.empty() || error != std::errc() || ptr != field.data() + field.size() || !std::isfinite(value))
            fail(file, std::string(name) + " '" + one_line(*text) + "' is not " + std::to_string(count) +
                           " decimal number" + (count > 1 ? "s" : ""));
        values.push_back(value);
        start = end + 1;
    }
    if (values.size() != count)
        fail(file, std::string(name) + " '" + one_line(*text) + "' has " + std::to_string(values.size()) +
                       " values, not " + std::to_string(count));
    return values;
}

// The first item of a sequence, kept alive by the SmartPointer it is held through.
struct Item {
    gdcm::SmartPointer<gdcm::SequenceOfItems> sequence;
    const gdcm::DataSet* data_set = nullptr;
};
Item item(const gdcm::DataSet* data_set, const gdcm::Tag& sequence_tag, std::size_t index = 1) {
    if (!data_set || !data_set->FindDataElement(sequence_tag)) return {};
    Item result;
    result.sequence = data_set->GetDataElement(sequence_tag).GetValueAsSQ();
    if (!result.sequence || result.sequence->GetNumberOfItems() < index) return {};
    result.data_set = &result.sequence->GetItem(index).GetNestedDataSet();
    return result;
}

struct Geometry {
    glm::dvec3 position{0.0};    // ImagePositionPatient: the centre of the first transmitted pixel (PS3.3 C.7.6.2.1.1)
    glm::dvec3 row{1, 0, 0};     // direction of increasing column index i (the first three IOP values)
    glm::dvec3 column{0, 1, 0};  // direction of increasing row index j (the last three)
    glm::dvec2 pixel_spacing{1.0};  // (between columns, between rows) = (x, y)
    double slope = 1.0, intercept = 0.0;
};

struct DicomFile {
    std::filesystem::path path;
    std::string series_uid, series_description, transfer_syntax;
    unsigned columns = 0, rows = 0, frames = 1;
    gdcm::PixelFormat pixel_format;
    gdcm::PhotometricInterpretation photometric;
    std::optional<double> spacing_between_slices, slice_thickness;
};

struct Slice {
    std::size_t file = 0;  // index into the series' files
    unsigned frame = 0;    // frame within that file
    Geometry geometry;
    double along_normal = 0.0;  // the sort key
};

std::string slice_name(const std::vector<DicomFile>& files, const Slice& slice) {
    const DicomFile& file = files[slice.file];
    std::string name = file.path.filename().string();
    if (file.frames > 1) name += " frame " + std::to_string(slice.frame + 1);
    return one_line(name);
}

// PS3.3 C.7.6.2 (Image Plane) and C.7.6.3 (Image Pixel), read from `source`: the top-level data set for a
// single-frame object, a functional group item for an enhanced one. Attributes `source` lacks keep `geometry`'s.
void read_plane(const std::filesystem::path& path, const gdcm::DataSet* position_source,
                const gdcm::DataSet* orientation_source, const gdcm::DataSet* measures_source,
                const gdcm::DataSet* rescale_source, Geometry& geometry, bool& has_position, bool& has_orientation) {
    if (position_source)
        if (const auto v = decimals(path, *position_source, position_tag, "ImagePositionPatient (0020,0032)", 3)) {
            geometry.position = {(*v)[0], (*v)[1], (*v)[2]};
            has_position = true;
        }
    if (orientation_source)
        if (const auto v =
                decimals(path, *orientation_source, orientation_tag, "ImageOrientationPatient (0020,0037)", 6)) {
            geometry.row = {(*v)[0], (*v)[1], (*v)[2]};
            geometry.column = {(*v)[3], (*v)[4], (*v)[5]};
            has_orientation = true;
        }
    if (measures_source)
        if (const auto v = decimals(path, *measures_source, pixel_spacing_tag, "PixelSpacing (0028,0030)", 2)) {
            // PS3.3 10.7.1.3: "row spacing \ column spacing", i.e. the distance between rows (y) first.
            if (!((*v)[0] > 0.0) || !((*v)[1] > 0.0)) fail(path, "PixelSpacing (0028,0030) is not positive");
            geometry.pixel_spacing = {(*v)[1], (*v)[0]};
        }
    if (rescale_source) {
        if (const auto v = decimals(path, *rescale_source, slope_tag, "RescaleSlope (0028,1053)", 1))
            geometry.slope = (*v)[0];
        if (const auto v = decimals(path, *rescale_source, intercept_tag, "RescaleIntercept (0028,1052)", 1))
            geometry.intercept = (*v)[0];
    }
}

enum class Preamble { none, complete, truncated };

// Whether an explicit VR's length takes PS3.5 7.1.2's long form (2 reserved bytes, then 4), as GDCM reads it: the
// VRs of Table 7.1-1, SV and UV among them (a list without them read a fuzzed SV element's length from its reserved
// bytes, and GDCM, reading 2.6 MB for it, then asserted), and any other two printable characters, which GDCM reads
// as UN.
bool has_long_length(const std::string& vr) {
    return vr.size() == 2 && (gdcm::VR::GetVRTypeFromFile(vr.c_str()) & gdcm::VR::VL32) != 0;
}

// What read_preamble learns of the File Meta Information.
struct MetaGroup {
    Preamble state = Preamble::none;
    std::string transfer_syntax;       ///< (0002,0010), trailing NUL and spaces removed
    std::uint64_t data_set_start = 0;  ///< the byte where the data set begins; 0 when not known
};

// Whether the file starts like DICOM (PS3.10 7.1: a 128-byte preamble, "DICM", then the File Meta Information,
// group 0002 in explicit VR little endian) and, if so, whether that group is whole, its transfer syntax and where
// the data set begins. Checked here because Debian's GDCM keeps its assertions, and a file cut inside its meta
// group aborts the process in gdcm::Reader.
MetaGroup read_preamble(const std::filesystem::path& path) {
    std::ifstream file(path, std::ios::binary);
    char magic[132] = {};
    MetaGroup meta;
    if (!file.read(magic, sizeof magic) || std::memcmp(magic + 128, "DICM", 4) != 0) return meta;
    meta.state = Preamble::truncated;
    // Walk the group's elements (PS3.5 7.1.2): tag, VR, then a 2-byte length, or 2 reserved bytes and a 4-byte
    // length for the VRs of PS3.5 Table 7.1-1; each value must lie inside the file.
    for (;;) {
        const auto at = static_cast<std::uint64_t>(file.tellg());
        unsigned char head[8];
        if (!file.read(reinterpret_cast<char*>(head), sizeof head)) return meta;
        const unsigned group = head[0] | head[1] << 8u, element = head[2] | head[3] << 8u;
        if (group != 0x0002) {  // the data set begins
            meta.state = Preamble::complete;
            meta.data_set_start = at;
            return meta;
        }
        const std::string vr(reinterpret_cast<const char*>(head + 4), 2);
        std::uint64_t length = head[6] | head[7] << 8u;
        if (has_long_length(vr)) {
            unsigned char length_bytes[4];
            if (!file.read(reinterpret_cast<char*>(length_bytes), sizeof length_bytes)) return meta;
            length = length_bytes[0] | length_bytes[1] << 8u | length_bytes[2] << 16u |
                     std::uint64_t(length_bytes[3]) << 24u;
        }
        if (length == 0xffffffffu) {  // undefined length: GDCM's own parser takes over
            meta.state = Preamble::complete;
            return meta;
        }
        if (element == 0x0010 && length <= 64) {
            meta.transfer_syntax.resize(static_cast<std::size_t>(length));
            if (!file.read(meta.transfer_syntax.data(), static_cast<std::streamsize>(length))) return meta;
            remove_padding(meta.transfer_syntax);
            if (file.peek() == EOF) return meta;
        } else if (!file.seekg(static_cast<std::streamoff>(length), std::ios::cur) || file.peek() == EOF) {
            return meta;
        }
    }
}

struct MetaGroupWalk {
    std::string problem;               ///< what GDCM would assert on, or empty
    std::uint64_t data_set_start = 0;  ///< where the data set begins (the first element past group 0002)
    std::string transfer_syntax;       ///< (0002,0010), padding removed
};

// What GDCM 3.0 would assert on -- and Debian's GDCM keeps its assertions, so the process would abort -- while
// reading the File Meta Information (group 0002) from `start` (byte 132 after the preamble, or 0 for a file without
// one that begins with group 0002), or an empty string. GDCM reads the group with ReadExplicitDataElement or
// ReadImplicitDataElement (gdcmFileMetaInformation.cxx), explicit when bytes 4-5 of the first element are a VR it
// knows (FileMetaInformation::ReadCompatInternal; FileMetaInformation::Read, which needs (0002,0000) UL first,
// decides the same), and each asserts on: a tag, length or value cut by the file's end (the tag of the element
// after the group's last one included: a file that ends with its meta group), a sequence, or an undefined length.
// An explicit VR GDCM cannot read (two bytes that are not printable) throws inside GDCM and sends it back over the
// group in other ways that end on the same assertions: refused too. Found by fuzz_dicom (docs/robustness.md).
std::string meta_group_problem(std::istream& file, std::uint64_t size, std::uint64_t start, MetaGroupWalk& walk) {
    file.clear();
    auto bytes_at = [&](std::uint64_t at, unsigned char* out, std::size_t count) {
        if (at + count > size) return false;
        file.seekg(static_cast<std::streamoff>(at));
        return static_cast<bool>(file.read(reinterpret_cast<char*>(out), static_cast<std::streamsize>(count)));
    };
    auto at_offset = [](std::uint64_t at) { return " at byte " + std::to_string(at); };
    // A little-endian length of `count` (2 or 4) bytes at `offset`; false when the file ends first.
    auto length_at = [&](std::uint64_t offset, std::size_t count, std::uint64_t& length) {
        unsigned char bytes[4];
        if (!bytes_at(offset, bytes, count)) return false;
        length = 0;
        for (std::size_t n = 0; n < count; ++n)
            length |= std::uint64_t(bytes[n]) << (8 * n);
        return true;
    };
    unsigned char first[6];
    if (!bytes_at(start, first, sizeof first)) return "ends inside its first element" + at_offset(start);
    const char first_vr[3] = {static_cast<char>(first[4]), static_cast<char>(first[5]), '\0'};
    const bool explicit_vr = gdcm::VR::IsValid(first_vr);
    std::uint64_t at = start;
    for (;;) {
        unsigned char tag[4];
        if (!bytes_at(at, tag, sizeof tag))
            return "ends " + std::string(at == size ? "right after" : "inside") + " the group (no data set follows)" +
                   at_offset(at);
        if ((tag[0] | tag[1] << 8u) != 0x0002) {  // the data set begins
            walk.data_set_start = at;
            return {};
        }
        std::uint64_t length = 0;
        std::uint64_t value_at = 0;
        if (explicit_vr) {
            unsigned char vr_bytes[2];
            if (!bytes_at(at + 4, vr_bytes, sizeof vr_bytes)) return "ends inside an element's VR" + at_offset(at);
            const char vr_text[2] = {static_cast<char>(vr_bytes[0]), static_cast<char>(vr_bytes[1])};
            const gdcm::VR::VRType vr = gdcm::VR::GetVRTypeFromFile(vr_text);
            if (vr == gdcm::VR::INVALID || vr == gdcm::VR::VR_END)
                return "has an element whose VR is not two printable characters" + at_offset(at);
            if (vr == gdcm::VR::SQ) return "has a sequence (SQ), which PS3.10 7.1 does not allow there" + at_offset(at);
            // PS3.5 7.1.2: 2 reserved bytes and a 4-byte length for the long-form VRs, else a 2-byte length.
            const bool long_form = (vr & gdcm::VR::VL32) != 0;
            value_at = at + (long_form ? 12 : 8);
            if (!length_at(at + (long_form ? 8 : 6), long_form ? 4 : 2, length))
                return "ends inside an element's length" + at_offset(at);
        } else {
            value_at = at + 8;
            if (!length_at(at + 4, 4, length)) return "ends inside an element's length" + at_offset(at);
        }
        if (length == 0xffffffffu) return "has an element of undefined length" + at_offset(at);
        if (value_at + length > size)
            return "has an element of " + std::to_string(length) + " bytes that runs past the file's end" +
                   at_offset(at);
        if ((tag[2] | tag[3] << 8u) == 0x0010 && length <= 64) {
            walk.transfer_syntax.resize(static_cast<std::size_t>(length));
            bytes_at(value_at, reinterpret_cast<unsigned char*>(walk.transfer_syntax.data()), length);
            remove_padding(walk.transfer_syntax);
        }
        at = value_at + length;
    }
}

MetaGroupWalk walk_meta_group(std::istream& file, std::uint64_t size, std::uint64_t start) {
    MetaGroupWalk walk;
    walk.problem = meta_group_problem(file, size, start, walk);
    return walk;
}

// Every data element's declared length, checked against the bytes the file has left, before GDCM reads it: GDCM
// allocates a value's declared length before reading it, so a few corrupt bytes could ask for gigabytes (a
// fuzzed ~1 KiB file made it allocate 2.4 GB). Walks the data set as PS3.5 7.1 encodes it (explicit or implicit
// VR, little or big endian), into sequences and items of defined or undefined length (7.5) and encapsulated
// pixel data (A.4). A deflated data set (A.5) is inflated (within the memory budget) and walked.
class LengthWalk {
public:
    /// max_inflated_bytes: the most a deflated data set may inflate to (the memory budget).
    LengthWalk(const std::filesystem::path& path, std::uint64_t max_inflated_bytes)
        : path_(path), max_inflated_bytes_(max_inflated_bytes), disk_(path, std::ios::binary) {
        std::error_code error;
        size_ = std::filesystem::file_size(path, error);
        if (error) fail(path, "cannot read its size");
    }

    // Walks the data set that read_preamble found (its meta group already checked there).
    void run(const MetaGroup& meta) {
        if (meta.data_set_start == 0) return;
        const std::string& syntax = meta.transfer_syntax;
        file_->seekg(static_cast<std::streamoff>(meta.data_set_start));
        if (syntax == "1.2.840.10008.1.2.1.99") {
            // Deflated (PS3.5 A.5): GDCM inflates the data set and reads it from memory, so the walk does the same
            // and walks the inflated bytes (a fuzzed one with corrupt elements made GDCM allocate 2.2 GB).
            inflated_.str(inflate_data_set(meta.data_set_start));
            file_ = &inflated_;
            size_ = inflated_.str().size();
            file_->clear();
            file_->seekg(0);
            big_ = false;
            explicit_ = true;
            walk(size_, 0);
            return;
        }
        rle_ = syntax == "1.2.840.10008.1.2.5";
        // The byte order GDCM reads with comes from the transfer syntax (explicit VR big endian swaps); the VR
        // form as the first element shows it, as GDCM and pydicom fall back to (files in the wild do not always
        // match their syntax, e.g. GE's private 1.2.840.113619.5.2 written implicit little endian).
        const std::uint64_t start = position();
        unsigned char first[6];
        if (!read(first, sizeof first)) {
            if (start < size_) cut(start, 0, 0);  // a data set of fewer than 6 bytes: GDCM asserts on it
            return;
        }
        big_ = syntax == "1.2.840.10008.1.2.2";
        explicit_ = std::isupper(first[4]) && std::isupper(first[5]);
        file_->seekg(static_cast<std::streamoff>(start));
        walk(size_, 0);
    }

    // A file without the preamble and meta group (ACR-NEMA style), walked from its first byte in the encoding GDCM
    // chooses for such a file (gdcm::FileMetaInformation::ReadCompat, GDCM 3.0: the first tag read little endian,
    // and whether bytes 4-5 are a VR GDCM knows): group 0008 or a private creator (element 0010), little endian;
    // group 0800, big endian; any other tag with a known VR, big endian when a part of the tag read little endian
    // exceeds 0xff. Explicit VR when the VR is known. A file GDCM gives up on (no known VR for another tag, implicit
    // big endian) is left to it; one it reads as a meta group (group 0002) is checked as meta_group_problem says.
    // Returns false when an element reads past the file's end: the file is then not readable as DICOM (a fuzzed 21-byte
    // file, read big endian by GDCM, declared 2.3 GB) and GDCM must not read it.
    bool run_without_meta() {
        try {
            run_compat(0);
        } catch (const Error&) {
            return false;
        }
        return true;
    }

    // The elements from `start` as GDCM reads a file whose File Meta Information does not begin with
    // (0002,0000) UL (gdcm::FileMetaInformation::ReadCompat; byte 132 after a preamble, 0 without one). Group 0002
    // first: a meta group (meta_group_problem), then the data set in its transfer syntax. Otherwise the encoding
    // ReadCompat chooses as above. Throws volren::Error for what the walk refuses.
    void run_compat(std::uint64_t start) {
        file_->clear();
        file_->seekg(static_cast<std::streamoff>(start));
        unsigned char first[6];
        // Fewer than 6 bytes: not even a tag and a VR, and GDCM asserts on such a file (its stream fails while it
        // guesses the encoding).
        if (!read(first, sizeof first))
            fail(path_, "the file has " + std::to_string(size_ - std::min(size_, start)) + " bytes from byte " +
                            std::to_string(start) + ", too few for a data element");
        const unsigned group = first[0] | first[1] << 8u, element = first[2] | first[3] << 8u;
        const char vr_text[3] = {static_cast<char>(first[4]), static_cast<char>(first[5]), '\0'};
        const bool known_vr = gdcm::VR::GetVRType(vr_text) != gdcm::VR::VR_END;
        if (group == 0x0002) {
            const MetaGroupWalk meta_walk = walk_meta_group(*file_, size_, start);
            if (!meta_walk.problem.empty())
                fail(path_, "a DICOM file whose File Meta Information (group 0002) " + meta_walk.problem);
            MetaGroup meta;
            meta.state = Preamble::complete;
            meta.data_set_start = meta_walk.data_set_start;
            meta.transfer_syntax = meta_walk.transfer_syntax;
            file_->clear();
            run(meta);
            return;
        }
        if (group == 0x0000 && element == 0x0000 && !known_vr) {
            // ReadCompat reads a leading (0000,0000) of length 4 (a command group length, PS3.7 E.1), decides
            // again from the element after it, and asserts unless that one is implicit little endian (group 0008
            // or a private creator, without a VR it knows): anything else is refused here.
            unsigned char length_high[2];
            if (read(length_high, sizeof length_high) &&
                (first[4] | first[5] << 8u | length_high[0] << 16u | std::uint32_t(length_high[1]) << 24u) == 4) {
                unsigned char next[6] = {};
                file_->seekg(static_cast<std::streamoff>(start + 12));
                const bool has_next = read(next, sizeof next);
                const char next_vr[3] = {static_cast<char>(next[4]), static_cast<char>(next[5]), '\0'};
                const bool implicit_next =
                    has_next && ((next[0] | next[1] << 8u) == 0x0008 || (next[2] | next[3] << 8u) == 0x0010) &&
                    gdcm::VR::GetVRType(next_vr) == gdcm::VR::VR_END;
                if (!implicit_next)
                    fail(path_,
                         "it begins with a command group length (0000,0000) followed by an element GDCM "
                         "cannot read after one (it needs an implicit little-endian data set): corrupt");
            }
            return;  // GDCM's own reading of such a file: it gives up, or reads it implicit little endian
        }
        if (group == 0x0008 || element == 0x0010) {
            big_ = false;
            explicit_ = known_vr;
        } else if (group == 0x0800 && known_vr) {
            big_ = true;
            explicit_ = true;
        } else if (group != 0x0800 && known_vr) {
            big_ = group > 0xff || element > 0xff;
            explicit_ = true;
        } else {
            return;
        }
        file_->clear();
        file_->seekg(static_cast<std::streamoff>(start));
        walk(size_, 0);
    }

private:
    static constexpr std::uint64_t undefined = 0xffffffffu;

    std::uint64_t position() { return static_cast<std::uint64_t>(file_->tellg()); }
    bool read(void* out, std::size_t bytes) {
        return static_cast<bool>(file_->read(static_cast<char*>(out), static_cast<std::streamsize>(bytes)));
    }
    std::uint32_t word(const unsigned char* b, int bytes) const {
        std::uint32_t value = 0;
        for (int n = 0; n < bytes; ++n)
            value |= std::uint32_t(b[big_ ? bytes - 1 - n : n]) << (8 * n);
        return value;
    }
    // The length after a tag (and VR): PS3.5 7.1.2's long form for the VRs of Table 7.1-1, else 2 bytes.
    std::uint64_t read_length(const std::string& vr, bool big) {
        const bool saved = big_;
        big_ = big;
        unsigned char b[6];
        std::uint64_t length = undefined;
        if (has_long_length(vr)) {
            if (read(b, 6)) length = word(b + 2, 4);
        } else if (read(b, 2)) {
            length = word(b, 2);
        }
        big_ = saved;
        at_value_ = position();
        return length;
    }
    void check(std::uint64_t at, std::uint64_t length, std::uint16_t group, std::uint16_t element) {
        if (length != undefined && length > size_ - std::min(size_, at_value_)) {
            char tag[16];
            std::snprintf(tag, sizeof tag, "(%04X,%04X)", group, element);
            fail(path_, std::string("data element ") + tag + " at byte " + std::to_string(at) + " declares " +
                            std::to_string(length) + " bytes, more than the " +
                            std::to_string(size_ - std::min(size_, at_value_)) +
                            " left in the file: truncated or corrupt");
        }
    }
    // Elements up to `end` (a defined length) or up to the delimiter (undefined: end == 0 means "until one").
    // fragments: the items of encapsulated pixel data, whose values are compressed bytes, not elements.
    // Returns the number of items (FFFE,E000) among the elements it walked.
    int walk(std::uint64_t end, int depth, bool fragments = false) {
        if (depth > 32) fail(path_, "DICOM sequences nested more than 32 deep");
        const bool delimited = end == 0;
        int fragment_count = 0;
        int items = 0;
        while (delimited || position() < end) {
            const std::uint64_t at = position();
            unsigned char head[4];
            // The end of the file (one to three stray bytes after the last element are read by GDCM as the end too).
            if (!read(head, sizeof head)) return items;
            const auto group = static_cast<std::uint16_t>(word(head, 2));
            const auto element = static_cast<std::uint16_t>(word(head + 2, 2));
            if (group == 0xfffe) {
                // Group FFFE holds only the item, item delimiter and sequence delimiter tags (PS3.5 7.5); GDCM reads
                // another (a fuzzed (FFFE,6000) fragment) in ways this walk cannot follow (1.9 GB allocated).
                if (element != 0xe000 && element != 0xe00d && element != 0xe0dd) {
                    char tag[16];
                    std::snprintf(tag, sizeof tag, "(%04X,%04X)", group, element);
                    fail(path_, std::string("data element ") + tag + " at byte " + std::to_string(at) +
                                    " is in group FFFE but not an item or delimiter (PS3.5 7.5): corrupt");
                }
                unsigned char b[4];
                if (!read(b, 4)) cut(at, group, element);
                const std::uint64_t length = word(b, 4);
                at_value_ = position();
                // An item or sequence delimiter has length 0 (PS3.5 7.5); GDCM reads one with another length as
                // declared (a fuzzed 0xFF000000 on an encapsulated pixel data's delimiter took it to 4.4 GB), so
                // it is checked like any length.
                if (element == 0xe00d || element == 0xe0dd) {
                    check(at, length, group, element);
                    return items;
                }
                check(at, length, group, element);
                check_within(at, length, group, element, delimited ? 0 : end);
                ++items;
                if (fragments && length != undefined) {
                    // After the Basic Offset Table, each RLE fragment is one frame (PS3.5 A.4.2).
                    if (rle_ && fragment_count++ > 0) check_rle_header(at, length);
                    file_->seekg(static_cast<std::streamoff>(at_value_ + length));
                } else if (length == undefined) walk(0, depth + 1);
                else walk(at_value_ + length, depth + 1);  // an item's elements
                if (!*file_) return items;
                continue;
            }
            std::string vr;
            std::uint64_t length = undefined;
            if (explicit_) {
                char v[2];
                if (!read(v, 2)) cut(at, group, element);
                vr.assign(v, 2);
                // A VR that is none of PS3.5's sends GDCM down its fallback readings (a 16-bit VR, an implicit
                // element inside an explicit data set, ...), which size the value from other bytes than this walk
                // checked: a fuzzed file with "@N" for PN made it allocate 1.8 GB. Refused instead.
                const gdcm::VR::VRType type = gdcm::VR::GetVRType(vr.c_str());
                if (type == gdcm::VR::VR_END || type == gdcm::VR::INVALID) {
                    char tag[16];
                    std::snprintf(tag, sizeof tag, "(%04X,%04X)", group, element);
                    std::string shown;
                    for (char c : vr)
                        shown += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
                    fail(path_, std::string("data element ") + tag + " at byte " + std::to_string(at) + " has VR '" +
                                    shown + "', which is not a DICOM VR (PS3.5 6.2): corrupt");
                }
                require_compatible_vr(at, group, element, type);
                length = read_length(vr, big_);
                if (!*file_) cut(at, group, element);
                // What GDCM asserts (and Debian's GDCM keeps its assertions, so a failed one aborts the process):
                // an undefined length only on a sequence, on UN, or on encapsulated Pixel Data as OB or OW; and no
                // Pixel Data as a sequence (gdcm::ExplicitDataElement::ReadValue).
                const bool pixel_data = group == 0x7fe0 && element == 0x0010;
                const bool may_be_undefined =
                    (vr == "SQ" && !pixel_data) || vr == "UN" || (pixel_data && (vr == "OB" || vr == "OW"));
                if ((length == undefined && !may_be_undefined) || (pixel_data && vr == "SQ")) {
                    char tag[16];
                    std::snprintf(tag, sizeof tag, "(%04X,%04X)", group, element);
                    fail(path_,
                         std::string("data element ") + tag + " at byte " + std::to_string(at) + " has " +
                             (pixel_data && vr == "SQ" ? std::string("VR SQ, which Pixel Data cannot have")
                                                       : "an undefined length, which VR " + vr + " cannot have") +
                             " (PS3.5 7.1.2, A.4): corrupt");
                }
            } else {
                unsigned char b[4];
                if (!read(b, 4)) cut(at, group, element);
                length = word(b, 4);
                at_value_ = position();
            }
            check(at, length, group, element);
            check_within(at, length, group, element, delimited ? 0 : end);
            const bool read_as_sequence = is_read_as_sequence(group, element);
            if (read_as_sequence && explicit_ && vr != "SQ") refuse_sequence(at, group, element, "has VR " + vr);
            int sequence_items = -1;  // -1: not walked as a sequence
            if (length == undefined) {
                // A sequence, or encapsulated pixel data (OB/OW, PS3.5 A.4): items up to a delimiter.
                const bool encapsulated = vr == "OB" || vr == "OW" || (group == 0x7fe0 && element == 0x0010);
                sequence_items = walk(0, depth + 1, encapsulated);
            } else if (vr == "SQ" || (!explicit_ && is_sequence(group, element))) {
                sequence_items = walk(at_value_ + length, depth + 1);
            } else {
                file_->seekg(static_cast<std::streamoff>(at_value_ + length));
            }
            if (read_as_sequence && sequence_items == 0) refuse_sequence(at, group, element, "holds no item");
            if (!*file_) return items;
        }
        return items;
    }
    // The sequences GDCM's ImageHelper takes as a sequence and whose first item it reads unchecked
    // (gdcmImageHelper.cxx: assert(sqi), then GetItem(1)): the functional groups, plane position and orientation,
    // pixel measures, pixel value transformation and ultrasound regions. An empty one (a fuzzed (0028,9145) of
    // length 0) or one with another VR aborted the process.
    static bool is_read_as_sequence(std::uint16_t group, std::uint16_t element) {
        const std::uint32_t tag = std::uint32_t(group) << 16u | element;
        return tag == 0x52009229 || tag == 0x52009230 || tag == 0x00209113 || tag == 0x00209116 || tag == 0x00289145 ||
               tag == 0x00289110 || tag == 0x00186011;
    }
    [[noreturn]] void refuse_sequence(std::uint64_t at, std::uint16_t group, std::uint16_t element,
                                      const std::string& problem) const {
        char tag[16];
        std::snprintf(tag, sizeof tag, "(%04X,%04X)", group, element);
        fail(path_, std::string("data element ") + tag + " at byte " + std::to_string(at) + " " + problem +
                        ", but GDCM reads it as a sequence of at least one item (PS3.3 C.7.6.16): corrupt");
    }
    // An element or item of a defined-length sequence or item must end inside it (PS3.5 7.5): GDCM reads one that
    // runs past its parent's end by other rules than this walk (fuzzed items 1 byte longer than their sequence sent
    // it to assertions in gdcmItem.txx and ReadCompat). end == 0: the parent's length is undefined.
    void check_within(std::uint64_t at, std::uint64_t length, std::uint16_t group, std::uint16_t element,
                      std::uint64_t end) const {
        if (end == 0 || end >= size_ || length == undefined || at_value_ + length <= end) return;
        char tag[16];
        std::snprintf(tag, sizeof tag, "(%04X,%04X)", group, element);
        fail(path_, std::string("data element ") + tag + " at byte " + std::to_string(at) + " ends at byte " +
                        std::to_string(at_value_ + length) +
                        ", past the end of the sequence or item holding it (byte " + std::to_string(end) +
                        "): corrupt");
    }
    // A complete tag whose VR or length the file's end cuts off: GDCM asserts on it (ExplicitDataElement,
    // VR16ExplicitDataElement and ExplicitImplicitDataElement::ReadPreValue: a fuzzed file aborted the process),
    // where a file that ends inside a tag is read as ending before it.
    [[noreturn]] void cut(std::uint64_t at, std::uint16_t group, std::uint16_t element) {
        char tag[16];
        std::snprintf(tag, sizeof tag, "(%04X,%04X)", group, element);
        fail(path_, std::string("the file ends inside the header of data element ") + tag + " at byte " +
                        std::to_string(at) + ": truncated");
    }
    // gdcm::Attribute<group, element>::SetFromDataElement asserts that the element's VR is compatible with the
    // dictionary's, and GDCM's ImageHelper reads the image's geometry and pixel format through it (a fuzzed US
    // Samples per Pixel written as DS aborted the process). Checked for the elements it reads that way
    // (gdcmImageHelper.cxx, GDCM 3.0.21), wherever they are (functional groups included).
    void require_compatible_vr(std::uint64_t at, std::uint16_t group, std::uint16_t element,
                               gdcm::VR::VRType file_vr) const {
        static constexpr std::uint32_t read_by_attribute[] = {
            0x00080100, 0x00080104, 0x00180050, 0x00180088, 0x00181063, 0x0018602c, 0x0018602e, 0x00200032,
            0x00200037, 0x00280002, 0x00280005, 0x00280006, 0x00280008, 0x00280009, 0x00280010, 0x00280011,
            0x00280012, 0x00280030, 0x00280100, 0x00280101, 0x00280102, 0x00280103, 0x00281052, 0x00281053,
            0x00281054, 0x00409224, 0x00409225, 0x00480006, 0x00480007, 0x3004000c, 0x3004000e};
        const std::uint32_t tag = std::uint32_t(group) << 16u | element;
        if (std::find(std::begin(read_by_attribute), std::end(read_by_attribute), tag) == std::end(read_by_attribute))
            return;
        const gdcm::DictEntry& entry = gdcm::Global::GetInstance().GetDicts().GetDictEntry(gdcm::Tag(group, element));
        if (entry.GetVR().Compatible(gdcm::VR(file_vr))) return;
        char text[16];
        std::snprintf(text, sizeof text, "(%04X,%04X)", group, element);
        fail(path_, std::string("data element ") + text + " at byte " + std::to_string(at) + " has VR " +
                        gdcm::VR::GetVRString(file_vr) + ", but DICOM defines it as " +
                        gdcm::VR::GetVRString(entry.GetVR()) + " (PS3.6): corrupt");
    }
    // The RLE header of a fragment of `length` bytes whose value starts at at_value_ (PS3.5 G.5: the number of
    // segments, 1 to 15, then 15 offsets, the first 64, none past the fragment). GDCM's RLECodec::DecodeByStreams
    // divides by the segment count and reads at the offsets unchecked: fuzzed headers with 0 segments and with
    // offsets past the fragment stopped the process (SIGFPE, SIGSEGV).
    void check_rle_header(std::uint64_t at, std::uint64_t length) {
        auto refuse = [&](const std::string& problem) {
            fail(path_, "RLE fragment at byte " + std::to_string(at) + " " + problem + " (PS3.5 G.5): corrupt");
        };
        if (length < 64) refuse("is " + std::to_string(length) + " bytes, shorter than its 64-byte header");
        unsigned char header[64];
        if (!read(header, sizeof header)) refuse("is cut by the file's end");
        std::uint32_t fields[16];
        for (int n = 0; n < 16; ++n)
            fields[n] = header[4 * n] | header[4 * n + 1] << 8u | header[4 * n + 2] << 16u |
                        std::uint32_t(header[4 * n + 3]) << 24u;
        const std::uint32_t segments = fields[0];
        if (segments < 1 || segments > 15) refuse("has " + std::to_string(segments) + " segments, not 1 to 15");
        if (fields[1] != 64) refuse("has its first segment at offset " + std::to_string(fields[1]) + ", not 64");
        for (std::uint32_t n = 1; n <= segments; ++n)
            if (fields[n] > length || (n > 1 && fields[n] < fields[n - 1]))
                refuse("has segment " + std::to_string(n) + " at offset " + std::to_string(fields[n]) +
                       ", outside the fragment or before the segment before it");
    }
    static bool is_sequence(std::uint16_t group, std::uint16_t element) {
        const gdcm::DictEntry& entry = gdcm::Global::GetInstance().GetDicts().GetDictEntry(gdcm::Tag(group, element));
        return entry.GetVR() == gdcm::VR::SQ;
    }

    // The raw deflate stream (RFC 1951, no zlib header: PS3.5 A.5) from `offset` to the file's end, inflated; as
    // much as inflates cleanly (GDCM reads no further either), refused when it passes max_inflated_bytes_.
    std::string inflate_data_set(std::uint64_t offset) {
        std::string inflated;
        z_stream stream{};
        if (inflateInit2(&stream, -15) != Z_OK) fail(path_, "cannot initialise zlib");
        struct Guard {
            z_stream* stream;
            ~Guard() { inflateEnd(stream); }
        } guard{&stream};
        disk_.clear();
        disk_.seekg(static_cast<std::streamoff>(offset));
        std::vector<unsigned char> input(1 << 16), output(1 << 16);
        int status = Z_OK;
        while (status == Z_OK) {
            if (stream.avail_in == 0) {
                disk_.read(reinterpret_cast<char*>(input.data()), static_cast<std::streamsize>(input.size()));
                stream.avail_in = static_cast<uInt>(disk_.gcount());
                stream.next_in = input.data();
                if (stream.avail_in == 0) break;
            }
            stream.next_out = output.data();
            stream.avail_out = static_cast<uInt>(output.size());
            status = inflate(&stream, Z_NO_FLUSH);
            inflated.append(reinterpret_cast<const char*>(output.data()), output.size() - stream.avail_out);
            if (inflated.size() > max_inflated_bytes_)
                fail(path_, "its deflated data set inflates to more than the memory budget of " +
                                std::to_string(max_inflated_bytes_) + " bytes");
        }
        return inflated;
    }

    std::filesystem::path path_;
    std::uint64_t max_inflated_bytes_ = 0;
    std::ifstream disk_;
    std::istringstream inflated_;
    std::istream* file_ = &disk_;  ///< the file, or its inflated data set
    std::uint64_t size_ = 0;
    std::uint64_t at_value_ = 0;
    bool explicit_ = true;
    bool big_ = false;
    bool rle_ = false;  ///< RLE Lossless: each frame's fragment header is checked
};

// Reads one file's header; std::nullopt for a file that is not a DICOM image (not DICOM at all, or a DICOMDIR,
// report or presentation state without pixels), which the directory may hold beside the series.
std::optional<DicomFile> read_header(const std::filesystem::path& path, std::vector<Slice>& slices,
                                     std::uint64_t max_memory_bytes) {
    // A file with the DICOM magic is meant to be DICOM: say that it is broken rather than skip it (which would
    // surface, if at all, as a missing slice).
    const MetaGroup meta = read_preamble(path);
    const Preamble preamble = meta.state;
    if (preamble == Preamble::truncated)
        fail(path, "a DICOM file (DICM at byte 128) cut inside its File Meta Information (PS3.10 7.1): truncated?");
    // GDCM reads the meta group as FileMetaInformation::Read when it begins with (0002,0000) UL, else as
    // ReadCompat from byte 132; both read the same elements the same way up to what they assert on.
    if (preamble == Preamble::complete) LengthWalk(path, max_memory_bytes).run_compat(132);
    // Without a preamble a file may be an ACR-NEMA data set, or not DICOM at all; one whose elements run past its
    // end is not readable as either, and is passed over like any file that is not a DICOM image.
    if (preamble == Preamble::none && !LengthWalk(path, max_memory_bytes).run_without_meta()) return std::nullopt;
    gdcm::Reader reader;
    reader.SetFileName(path.c_str());
    // Pixel Data is skipped (GDCM seeks over its value): this pass reads headers only.
    if (!reader.ReadUpToTag(pixel_data_tag, {pixel_data_tag})) {
        if (preamble == Preamble::complete)
            fail(path, "a DICOM file (DICM at byte 128) that GDCM cannot parse: truncated or corrupt?");
        return std::nullopt;
    }
    const gdcm::File& gdcm_file = reader.GetFile();
    const gdcm::DataSet& data_set = gdcm_file.GetDataSet();
    if (!data_set.FindDataElement(rows_tag)) return std::nullopt;

    DicomFile file;
    file.path = path;
    file.series_uid = element_text(data_set, series_uid_tag).value_or("");
    file.series_description = element_text(data_set, series_description_tag).value_or("");
    file.transfer_syntax = element_text(gdcm_file.GetHeader(), transfer_syntax_tag).value_or("");
    const std::vector<unsigned> dims = gdcm::ImageHelper::GetDimensionsValue(gdcm_file);
    file.columns = dims.size() > 0 ? dims[0] : 0;
    file.rows = dims.size() > 1 ? dims[1] : 0;
    file.frames = dims.size() > 2 && dims[2] > 0 ? dims[2] : 1;
    if (file.columns == 0 || file.rows == 0) fail(path, "DICOM image has no pixels (Rows or Columns is 0)");
    // PixelFormat::SetSamplesPerPixel asserts that Samples per Pixel is 1, 3 or 4, and GetPixelFormatValue hands it
    // the file's value unchecked (a fuzzed one aborted the process): read as GetPixelFormatValue reads it, first.
    {
        gdcm::Attribute<0x0028, 0x0002> samples = {1};
        samples.SetFromDataSet(data_set);
        const unsigned value = samples.GetValue();
        if (value != 1 && value != 3 && value != 4)
            fail(path, "(0028,0002) Samples per Pixel is " + std::to_string(value) +
                           ", not 1 or 3 (PS3.3 C.7.6.3.1.1; 4 for retired colour models)");
    }
    file.pixel_format = gdcm::ImageHelper::GetPixelFormatValue(gdcm_file);
    // Debian's GDCM keeps its assertions, and PhotometricInterpretation::GetSamplesPerPixel asserts on a value
    // GetPIType does not know (a fuzzed one aborted the process): the value GDCM would parse, parsed first.
    const gdcm::Tag photometric_tag(0x0028, 0x0004);
    if (data_set.FindDataElement(photometric_tag)) {
        if (const gdcm::ByteValue* value = data_set.GetDataElement(photometric_tag).GetByteValue()) {
            const std::string text(value->GetPointer(), value->GetLength());
            if (text.empty() || text.find('\0') == 0 ||
                gdcm::PhotometricInterpretation::GetPIType(text.c_str()) == gdcm::PhotometricInterpretation::PI_END) {
                std::string shown;
                for (char c : text.substr(0, 32))
                    shown += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
                fail(path, "(0028,0004) Photometric Interpretation '" + shown +
                               "' is not one DICOM defines (PS3.3 C.7.6.3.1.2)");
            }
        }
    }
    file.photometric = gdcm::ImageHelper::GetPhotometricInterpretationValue(gdcm_file);
    // Native (uncompressed, not deflated) pixel data must lie whole in the file: GDCM reads a cut one without
    // complaint, leaving the missing voxels zero. The reader stopped where Pixel Data's values start (after its
    // tag and length, PS3.5 7.1.2-3); the values are Rows x Columns x frames x samples x BitsAllocated/8 bytes
    // (PS3.5 8.1.1).
    const gdcm::TransferSyntax syntax = gdcm_file.GetHeader().GetDataSetTransferSyntax();
    if (!syntax.IsEncapsulated() && syntax != gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian) {
        const std::uint64_t needed =
            std::uint64_t(reader.GetStreamCurrentPosition()) + std::uint64_t(file.columns) * file.rows * file.frames *
                                                                   (file.pixel_format.GetBitsAllocated() / 8) *
                                                                   file.pixel_format.GetSamplesPerPixel();
        const std::uint64_t size = checked_file_size(path);
        if (size < needed)
            fail(path, "pixel data cut short: the file has " + std::to_string(size) + " bytes, its " +
                           std::to_string(file.columns) + "x" + std::to_string(file.rows) + "x" +
                           std::to_string(file.frames) + " frames need at least " + std::to_string(needed));
    }
    if (const auto v = decimals(path, data_set, spacing_between_slices_tag, "SpacingBetweenSlices (0018,0088)", 1))
        file.spacing_between_slices = (*v)[0];
    if (const auto v = decimals(path, data_set, slice_thickness_tag, "SliceThickness (0018,0050)", 1))
        file.slice_thickness = (*v)[0];

    const Item shared = item(&data_set, shared_groups_tag);
    const bool enhanced = data_set.FindDataElement(per_frame_groups_tag);
    if (enhanced) {
        // PS3.3 C.7.6.16: each frame's plane position (and possibly orientation, pixel measures, rescale) in its
        // item of the Per-frame Functional Groups Sequence, the attributes common to all frames in the Shared one.
        const auto per_frame = data_set.GetDataElement(per_frame_groups_tag).GetValueAsSQ();
        if (!per_frame || per_frame->GetNumberOfItems() != file.frames)
            fail(path, "Per-frame Functional Groups Sequence (5200,9230) has " +
                           std::to_string(per_frame ? per_frame->GetNumberOfItems() : 0) + " items for " +
                           std::to_string(file.frames) + " frames");
        for (unsigned frame = 0; frame < file.frames; ++frame) {
            const gdcm::DataSet* frame_groups = &per_frame->GetItem(frame + 1).GetNestedDataSet();
            Slice slice;
            slice.frame = frame;
            bool has_position = false, has_orientation = false;
            // A functional group's macro: the frame's own item if it has one, else the shared item.
            const auto group = [&](const gdcm::Tag& macro) {
                Item own = item(frame_groups, macro);
                return own.data_set ? own : item(shared.data_set, macro);
            };
            const Item position = group(plane_position_tag), orientation = group(plane_orientation_tag),
                       measures = group(pixel_measures_tag), rescale = group(value_transformation_tag);
            // Top-level values first (some writers keep them there too), the functional groups override them.
            read_plane(path, nullptr, nullptr, &data_set, &data_set, slice.geometry, has_position, has_orientation);
            read_plane(path, position.data_set, orientation.data_set, measures.data_set, rescale.data_set,
                       slice.geometry, has_position, has_orientation);
            if (!has_position || !has_orientation)
                fail(path, "frame " + std::to_string(frame + 1) +
                               " has no Plane Position or Plane Orientation functional group (PS3.3 C.7.6.16.2.3-4): "
                               "volren cannot place it");
            if (measures.data_set)
                if (const auto v = decimals(path, *measures.data_set, spacing_between_slices_tag,
                                            "SpacingBetweenSlices (0018,0088)", 1))
                    file.spacing_between_slices = (*v)[0];
            slices.push_back(slice);
        }
        return file;
    }

    Slice first;
    bool has_position = false, has_orientation = false;
    read_plane(path, &data_set, &data_set, &data_set, &data_set, first.geometry, has_position, has_orientation);
    if (file.frames == 1) {
        if (!has_position || !has_orientation)
            fail(path, std::string("no ") +
                           (has_position ? "ImageOrientationPatient (0020,0037)" : "ImagePositionPatient (0020,0032)") +
                           ": volren cannot place the slice");
        slices.push_back(first);
        return file;
    }
    // A classic multi-frame object (no functional groups: legacy CT/MR multi-frame, NM, multi-frame secondary
    // capture): the first frame's position and the orientation at the top level, or for NM in the Detector
    // Information Sequence (PS3.3 C.8.4.11), and the frame spacing in SpacingBetweenSlices (C.8.4.15); frame f
    // lies at position + f * spacing * normal. GDCM's ImageHelper is not asked: where it finds no position (a
    // secondary capture) it returns (0, 0, 0) and spacing 1 without saying so.
    if (!has_position || !has_orientation) {
        const Item detector = item(&data_set, detector_information_tag);
        read_plane(path, detector.data_set, detector.data_set, nullptr, nullptr, first.geometry, has_position,
                   has_orientation);
    }
    if (!has_position || !has_orientation || !file.spacing_between_slices || !(*file.spacing_between_slices > 0.0))
        fail(path, "multi-frame object without " +
                       std::string(!has_position      ? "ImagePositionPatient (0020,0032)"
                                   : !has_orientation ? "ImageOrientationPatient (0020,0037)"
                                                      : "a positive SpacingBetweenSlices (0018,0088)") +
                       ": volren cannot place its frames");
    const double frame_spacing = *file.spacing_between_slices;
    const glm::dvec3 normal = glm::cross(first.geometry.row, first.geometry.column);
    for (unsigned frame = 0; frame < file.frames; ++frame) {
        Slice slice = first;
        slice.frame = frame;
        slice.geometry.position = first.geometry.position + double(frame) * frame_spacing * normal;
        slices.push_back(slice);
    }
    return file;
}

struct Series {
    std::string uid, description;
    std::vector<DicomFile> files;
    std::vector<Slice> slices;
};

std::string series_list(const std::map<std::string, Series>& all) {
    std::string text;
    for (const auto& [uid, series] : all) {
        if (!text.empty()) text += "; ";
        text += (uid.empty() ? std::string("(no SeriesInstanceUID)") : uid) + " \"" + one_line(series.description) +
                "\" " + std::to_string(series.slices.size()) + " slice" + (series.slices.size() == 1 ? "" : "s");
    }
    return text;
}

std::string format_number(double value) {
    std::ostringstream out;
    out.precision(6);
    out << value;
    return out.str();
}

std::string transfer_syntax_text(const std::string& uid) {
    gdcm::UIDs uids;
    const char* name = uids.SetFromUID(uid.c_str()) ? uids.GetName() : nullptr;
    return (uid.empty() ? std::string("(none given)") : one_line(uid)) + " (" +
           (name && *name ? std::string(name) : std::string("a transfer syntax GDCM 3.0 does not know")) + ")";
}

// Checks what every slice of the series must share with the first (PS3.3 C.7.6.2: a volume is a stack of
// parallel planes of one pixel grid) and refuses what volren cannot hold.
void check_series(const Series& series) {
    const DicomFile& first = series.files.front();
    for (const DicomFile& file : series.files) {
        // PS3.3 C.7.6.3.1.1-2: one sample per pixel for MONOCHROME1/2; PALETTE COLOR maps one sample to colour.
        if (file.pixel_format.GetSamplesPerPixel() != 1 ||
            file.photometric == gdcm::PhotometricInterpretation::PALETTE_COLOR)
            fail(file.path,
                 "colour image (SamplesPerPixel " + std::to_string(file.pixel_format.GetSamplesPerPixel()) +
                     ", PhotometricInterpretation " +
                     one_line(std::string(trim(gdcm::PhotometricInterpretation::GetPIString(file.photometric)))) +
                     ") is not supported: volren reads scalar (MONOCHROME1/MONOCHROME2) data");
        const unsigned bits = file.pixel_format.GetBitsAllocated();
        if (bits != 8 && bits != 16 && bits != 32)
            fail(file.path, "BitsAllocated " + std::to_string(bits) + " is not supported (8, 16 or 32)");
        if (file.columns != first.columns || file.rows != first.rows || bits != first.pixel_format.GetBitsAllocated() ||
            file.pixel_format.GetPixelRepresentation() != first.pixel_format.GetPixelRepresentation())
            fail(file.path, std::to_string(file.columns) + "x" + std::to_string(file.rows) + " " +
                                std::to_string(bits) + "-bit images differ from the series' first file " +
                                one_line(first.path.filename().string()) + " (" + std::to_string(first.columns) + "x" +
                                std::to_string(first.rows) + " " +
                                std::to_string(first.pixel_format.GetBitsAllocated()) + "-bit)");
    }
}

// The series' sorted slices and where they lie: spacing, origin and the direction matrix.
struct Placement {
    glm::dvec3 spacing{1.0};
    glm::dvec3 origin{0.0};
    glm::dmat3 direction{1.0};
};

Placement place(const std::filesystem::path& directory, const std::vector<DicomFile>& files,
                std::vector<Slice>& slices) {
    const Geometry& reference = slices.front().geometry;
    // ImageOrientationPatient holds two unit vectors at right angles (PS3.3 C.7.6.2.1.1), written as decimal strings
    // of at most 16 characters: 1e-3 admits writers that round to 4 decimals while still refusing a wrong header.
    constexpr double orientation_tolerance = 1e-3;
    const glm::dvec3 r = reference.row, c = reference.column;
    if (std::abs(glm::length(r) - 1.0) > orientation_tolerance ||
        std::abs(glm::length(c) - 1.0) > orientation_tolerance || std::abs(glm::dot(r, c)) > orientation_tolerance)
        fail(files[slices.front().file].path,
             "ImageOrientationPatient (0020,0037) is not two orthogonal unit vectors (PS3.3 C.7.6.2.1.1)");
    // Made exactly orthonormal (Gram-Schmidt) so that Volume::set_direction accepts it.
    const glm::dvec3 row = glm::normalize(r);
    const glm::dvec3 column = glm::normalize(c - glm::dot(c, row) * row);
    // The slice normal: PS3.3 C.7.6.2.1.1 defines the patient frame; row x column points from one slice to the
    // next when the slices are sorted by increasing position along it.
    const glm::dvec3 normal = glm::cross(row, column);

    for (Slice& slice : slices) {
        const Geometry& g = slice.geometry;
        if (glm::length(g.row - reference.row) > orientation_tolerance ||
            glm::length(g.column - reference.column) > orientation_tolerance)
            fail(directory, slice_name(files, slice) + " and " + slice_name(files, slices.front()) +
                                " have different ImageOrientationPatient: the slices are not parallel");
        // Pixel spacing is a decimal string too; relative 1e-4 is far above its rounding.
        if (glm::length(g.pixel_spacing - reference.pixel_spacing) > 1e-4 * glm::length(reference.pixel_spacing))
            fail(directory, slice_name(files, slice) + " and " + slice_name(files, slices.front()) +
                                " have different PixelSpacing");
        slice.along_normal = glm::dot(g.position, normal);
    }
    std::stable_sort(slices.begin(), slices.end(),
                     [](const Slice& a, const Slice& b) { return a.along_normal < b.along_normal; });

    Placement placement;
    placement.direction = glm::dmat3(row, column, normal);  // columns: the world directions of i, j, k
    placement.origin = slices.front().geometry.position;
    placement.spacing = glm::dvec3(reference.pixel_spacing, 1.0);
    if (slices.size() == 1) {
        // One slice: its thickness stands for the spacing along k (PS3.3 C.7.6.2.1.1 SliceThickness; C.8.4.10.1
        // SpacingBetweenSlices where a writer gives it).
        const DicomFile& file = files[slices.front().file];
        const double thickness = file.spacing_between_slices.value_or(file.slice_thickness.value_or(1.0));
        placement.spacing.z = thickness > 0.0 ? thickness : 1.0;
        return placement;
    }

    std::vector<double> gaps;
    for (std::size_t k = 1; k < slices.size(); ++k)
        gaps.push_back(slices[k].along_normal - slices[k - 1].along_normal);
    std::vector<double> sorted_gaps = gaps;
    std::nth_element(sorted_gaps.begin(), sorted_gaps.begin() + sorted_gaps.size() / 2, sorted_gaps.end());
    const double nominal_gap = sorted_gaps[sorted_gaps.size() / 2];  // the median: robust to the one gap that is off
    // A twentieth of the smallest voxel side: positions are decimal strings that writers give to 1e-3 mm or
    // better, far below this, while any defect worth refusing is far above it (a missing slice is a whole gap, and
    // a gantry tilt of 1 degree shifts slices by 1/57 of a gap each, past this within a few slices). An error this
    // small is below what trilinear sampling shows.
    const double tolerance =
        0.05 * std::min({reference.pixel_spacing.x, reference.pixel_spacing.y, std::max(nominal_gap, 0.0)});
    const std::string tolerance_text =
        " (tolerance " + format_number(tolerance) + " mm, a twentieth of the smallest voxel side)";
    for (std::size_t k = 1; k < slices.size(); ++k) {
        if (gaps[k - 1] <= tolerance)
            fail(directory, slice_name(files, slices[k - 1]) + " and " + slice_name(files, slices[k]) +
                                " lie at the same position along the slice normal" + tolerance_text +
                                ": two acquisitions in one series? (pick files of one acquisition into a directory)");
        if (std::abs(gaps[k - 1] - nominal_gap) > tolerance)
            fail(directory, slice_name(files, slices[k - 1]) + " and " + slice_name(files, slices[k]) + " are " +
                                format_number(gaps[k - 1]) + " mm apart, the series' other slices " +
                                format_number(nominal_gap) + " mm" + tolerance_text +
                                ": a missing slice or uneven spacing, which volren does not resample");
    }
    for (std::size_t k = 1; k < slices.size(); ++k) {
        // The slices must stack along the normal (PS3.3 C.7.6.2.1.1 gives no shear in a Volume's grid); a gantry
        // tilt moves each slice's first pixel across the plane.
        const glm::dvec3 offset = slices[k].geometry.position - placement.origin;
        const double across = glm::length(offset - glm::dot(offset, normal) * normal);
        if (across > tolerance)
            fail(directory, slice_name(files, slices[k]) + " is displaced " + format_number(across) +
                                " mm across the slice plane from the line through " + slice_name(files, slices[0]) +
                                " along the slice normal" + tolerance_text +
                                ": a gantry-tilted (sheared) series, which volren does not resample");
    }
    placement.spacing.z = (slices.back().along_normal - slices.front().along_normal) / double(slices.size() - 1);
    return placement;
}

template <class Stored>
void stored_range(const char* data, std::size_t count, double& low, double& high) {
    for (std::size_t n = 0; n < count; ++n) {
        Stored value;
        std::memcpy(&value, data + n * sizeof(Stored), sizeof(Stored));
        low = std::min(low, double(value));
        high = std::max(high, double(value));
    }
}

template <class Stored, class Target>
void convert(const char* data, std::size_t count, double slope, double intercept, Target* target) {
    for (std::size_t n = 0; n < count; ++n) {
        Stored value;
        std::memcpy(&value, data + n * sizeof(Stored), sizeof(Stored));
        // PS3.3 C.11.1.1.2: output units = m * stored value + b, applied here and only here.
        target[n] = static_cast<Target>(double(value) * slope + intercept);
    }
}

// Calls f with a null pointer of the stored value type (PS3.3 C.7.6.3.1: BitsAllocated, PixelRepresentation).
template <class F>
void with_stored_type(const gdcm::PixelFormat& format, F&& f) {
    const bool is_signed = format.GetPixelRepresentation() == 1;
    switch (format.GetBitsAllocated()) {
    case 8: return is_signed ? f(static_cast<std::int8_t*>(nullptr)) : f(static_cast<std::uint8_t*>(nullptr));
    case 16: return is_signed ? f(static_cast<std::int16_t*>(nullptr)) : f(static_cast<std::uint16_t*>(nullptr));
    default: return is_signed ? f(static_cast<std::int32_t*>(nullptr)) : f(static_cast<std::uint32_t*>(nullptr));
    }
}

// The smallest volren type that holds every rescaled value exactly: the stored type itself, int16 or uint16 when
// slope and intercept are integers and the values fit, else float32.
ScalarType output_type(const gdcm::PixelFormat& format, bool integer_rescale, bool identity, double low, double high) {
    if (!integer_rescale) return ScalarType::float32;
    const bool is_signed = format.GetPixelRepresentation() == 1;
    if (identity && format.GetBitsAllocated() == 8 && !is_signed) return ScalarType::uint8;
    if (identity && format.GetBitsAllocated() == 16) return is_signed ? ScalarType::int16 : ScalarType::uint16;
    if (low >= -32768.0 && high <= 32767.0) return ScalarType::int16;
    if (low >= 0.0 && high <= 65535.0) return ScalarType::uint16;
    return ScalarType::float32;
}

}  // namespace

Volume load_dicom_series(const std::filesystem::path& directory, const LoadOptions& options) {
    silence_gdcm();
    std::error_code error;
    std::vector<std::filesystem::path> paths;
    for (const auto& entry : std::filesystem::directory_iterator(directory, error))
        if (entry.is_regular_file(error)) paths.push_back(entry.path());
    if (error) fail(directory, "cannot list directory: " + error.message());
    std::sort(paths.begin(), paths.end());

    // Pass 1: headers, grouped by SeriesInstanceUID (PS3.3 C.7.3.1: one series, one UID).
    std::map<std::string, Series> all_series;
    for (const auto& path : paths) {
        std::vector<Slice> slices;
        std::optional<DicomFile> file = read_header(path, slices, options.max_memory_bytes);
        if (!file) continue;  // not a DICOM image: other files may share the directory
        Series& series = all_series[file->series_uid];
        series.uid = file->series_uid;
        if (series.description.empty()) series.description = file->series_description;
        for (Slice& slice : slices)
            slice.file = series.files.size();
        series.files.push_back(std::move(*file));
        series.slices.insert(series.slices.end(), slices.begin(), slices.end());
    }
    if (all_series.empty()) fail(directory, "no DICOM image files in directory");
    const std::string pick = "pick one with \"volume\": {\"path\": DIR, \"series\": UID}";
    Series* chosen = nullptr;
    if (!options.dicom_series.empty()) {
        const auto found = all_series.find(options.dicom_series);
        if (found == all_series.end())
            fail(directory, "no DICOM series " + one_line(options.dicom_series) + " in directory; it holds " +
                                series_list(all_series));
        chosen = &found->second;
    } else if (all_series.size() > 1) {
        fail(directory, std::to_string(all_series.size()) + " DICOM series in directory, " + pick + ": " +
                            series_list(all_series));
    } else {
        chosen = &all_series.begin()->second;
    }
    Series& series = *chosen;
    check_series(series);
    const Placement placement = place(directory, series.files, series.slices);

    const DicomFile& first = series.files.front();
    const glm::ivec3 dims(static_cast<int>(first.columns), static_cast<int>(first.rows),
                          static_cast<int>(std::min<std::size_t>(series.slices.size(), INT32_MAX)));
    // The decoded stored values (BitsAllocated/8 bytes a voxel) are held until the type is known, beside the
    // volume (at most 4 bytes a voxel, float32).
    const std::uint64_t stored_size = first.pixel_format.GetBitsAllocated() / 8;
    check_budget(directory, dims, stored_size + 4, options);

    // Pass 2: decode every file. GDCM picks the codec from the transfer syntax (PS3.5 8 and 10, Annex A).
    const std::size_t slice_values = std::size_t(first.columns) * first.rows;
    const std::size_t slice_bytes = slice_values * stored_size;
    std::vector<std::vector<char>> decoded(series.files.size());
    for (std::size_t f = 0; f < series.files.size(); ++f) {
        const DicomFile& file = series.files[f];
        const std::string syntax_text = "transfer syntax " + transfer_syntax_text(file.transfer_syntax);
        gdcm::ImageReader reader;
        reader.SetFileName(file.path.c_str());
        if (!reader.Read()) fail(file.path, "GDCM cannot read the pixel data (" + syntax_text + ")");
        const gdcm::Image& image = reader.GetImage();
        const std::size_t expected = slice_bytes * file.frames;
        if (image.GetBufferLength() != expected)
            fail(file.path, "pixel data decodes to " + std::to_string(image.GetBufferLength()) +
                                " bytes, the header's " + std::to_string(file.columns) + "x" +
                                std::to_string(file.rows) + "x" + std::to_string(file.frames) + " frames need " +
                                std::to_string(expected));
        decoded[f].resize(expected);
        if (!image.GetBuffer(decoded[f].data())) {
            // GDCM 3.0 has codecs for RLE, JPEG (baseline, extended, lossless), JPEG-LS and JPEG 2000; a failure
            // there is corrupt data, elsewhere (video, HTJ2K, JPEG XL, ...) a compression it does not decode.
            using TS = gdcm::TransferSyntax;
            const TS::TSType ts = TS::GetTSType(file.transfer_syntax.c_str());
            const bool has_codec = ts == TS::RLELossless || ts == TS::JPEGBaselineProcess1 ||
                                   ts == TS::JPEGExtendedProcess2_4 || ts == TS::JPEGLosslessProcess14 ||
                                   ts == TS::JPEGLosslessProcess14_1 || ts == TS::JPEGLSLossless ||
                                   ts == TS::JPEGLSNearLossless || ts == TS::JPEG2000Lossless || ts == TS::JPEG2000;
            if (has_codec)
                fail(file.path, "cannot decode the pixel data: GDCM's decoder for " + syntax_text +
                                    " failed on it (corrupt compressed data?)");
            fail(file.path, "cannot decode the pixel data: " + syntax_text + " is not one GDCM decodes");
        }
    }

    // The rescale (PS3.3 C.11.1.1.2 for single frames, C.7.6.16.2.9 Pixel Value Transformation for enhanced ones)
    // decides the type: the rescaled range over the values actually stored.
    bool integer_rescale = true, identity = true;
    double low = std::numeric_limits<double>::infinity(), high = -low;
    for (const Slice& slice : series.slices) {
        const double slope = slice.geometry.slope, intercept = slice.geometry.intercept;
        if (slope == 0.0)
            fail(series.files[slice.file].path, "RescaleSlope (0028,1053) is 0: every value would be the intercept");
        integer_rescale = integer_rescale && slope == std::round(slope) && intercept == std::round(intercept);
        identity = identity && slope == 1.0 && intercept == 0.0;
        double stored_low = std::numeric_limits<double>::infinity(), stored_high = -stored_low;
        const char* data = decoded[slice.file].data() + slice.frame * slice_bytes;
        with_stored_type(first.pixel_format, [&](auto* type) {
            stored_range<std::remove_pointer_t<decltype(type)>>(data, slice_values, stored_low, stored_high);
        });
        for (const double v : {stored_low * slope + intercept, stored_high * slope + intercept}) {
            low = std::min(low, v);
            high = std::max(high, v);
        }
    }
    const ScalarType type = output_type(first.pixel_format, integer_rescale, identity, low, high);

    Volume volume = make_volume(directory, dims, type, placement.spacing, placement.origin);
    try {
        volume.set_direction(placement.direction);
    } catch (const Error& e) {
        fail(directory, e.what());
    }
    for (std::size_t k = 0; k < series.slices.size(); ++k) {
        const Slice& slice = series.slices[k];
        const char* data = decoded[slice.file].data() + slice.frame * slice_bytes;
        with_stored_type(first.pixel_format, [&](auto* stored) {
            using Stored = std::remove_pointer_t<decltype(stored)>;
            const double m = slice.geometry.slope, b = slice.geometry.intercept;
            switch (type) {
            case ScalarType::uint8:
                convert<Stored>(data, slice_values, m, b, volume.data<std::uint8_t>().data() + k * slice_values);
                break;
            case ScalarType::uint16:
                convert<Stored>(data, slice_values, m, b, volume.data<std::uint16_t>().data() + k * slice_values);
                break;
            case ScalarType::int16:
                convert<Stored>(data, slice_values, m, b, volume.data<std::int16_t>().data() + k * slice_values);
                break;
            case ScalarType::float32:
                convert<Stored>(data, slice_values, m, b, volume.data<float>().data() + k * slice_values);
                break;
            }
        });
    }
    // Unlike the vtkDICOMImageReader path this replaces (which flipped rows to VTK's bottom-up order, then back,
    // and kept the volume axis-aligned with k along +z whatever the orientation), the file's order is kept as it
    // is: i along a row (IOP's row cosine), j down the columns (its column cosine), k along row x column, all three
    // in the direction matrix, so an oblique, sagittal or coronal series lands where the scanner put it.
    return volume;
}

}  // namespace volren::io
