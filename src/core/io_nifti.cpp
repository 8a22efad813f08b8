// NIfTI-1 and NIfTI-2 reader: our own header parser and voxel reader, one pass through zlib's gzFile (which reads
// .nii and .nii.gz alike: gzread passes an uncompressed file through unchanged). References: nifti1.h
// (nifti.nimh.nih.gov/nifti-1) and nifti2.h (nifti.nimh.nih.gov/nifti-2); both headers fill one NiftiHeader, so
// every check and the placement below serve either version.

#include <algorithm>
#include <array>
#include <cassert>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <zlib.h>

#include <volren/core/error.h>

#include "io_common.h"

namespace volren::io {
namespace {

// Where the fields used here live: nifti1.h's struct nifti_1_header and nifti2.h's struct nifti_2_header. NIfTI-2
// widens dim to int64, every float to double and the form codes to int32; the field order is otherwise NIfTI-1's.
struct Layout {
    int version;
    std::size_t header_bytes, dim, datatype, bitpix, pixdim, vox_offset, scl_slope, scl_inter, qform_code, sform_code,
        quatern_b, srow_x;
};
constexpr Layout nifti1_layout{1, 348, 40, 70, 72, 76, 108, 112, 116, 252, 254, 256, 280};
constexpr Layout nifti2_layout{2, 540, 16, 12, 14, 104, 168, 176, 184, 344, 348, 352, 400};

// The header of either version, in the wider types.
struct NiftiHeader {
    int version = 1;
    bool swapped = false;  // written on a machine of the other byte order
    std::array<std::int64_t, 8> dim{};
    int datatype = 0, bitpix = 0;
    std::array<double, 8> pixdim{};
    double vox_offset = 0.0;  // NIfTI-1 stores a float, NIfTI-2 an int64 (bounded to 2^62 below, exact in double)
    double scl_slope = 0.0, scl_inter = 0.0;
    int qform_code = 0, sform_code = 0;
    std::array<double, 6> quatern{};  // quatern_b, _c, _d, qoffset_x, _y, _z
    std::array<std::array<double, 4>, 3> srow{};
};

template <class T>
T get(const unsigned char* bytes, std::size_t offset, bool swapped) {
    std::array<unsigned char, sizeof(T)> raw;
    std::memcpy(raw.data(), bytes + offset, sizeof(T));
    if (swapped) std::reverse(raw.begin(), raw.end());
    T value;
    std::memcpy(&value, raw.data(), sizeof(T));
    return value;
}

// gzread of up to `count` bytes; fails on a zlib error (a corrupt stream), returns how many came.
std::size_t read_some(const std::filesystem::path& path, gzFile file, void* out, std::size_t count) {
    std::size_t total = 0;
    auto* target = static_cast<unsigned char*>(out);
    while (total < count) {
        const auto chunk = static_cast<unsigned>(std::min<std::size_t>(count - total, 1u << 30));
        const int got = gzread(file, target + total, chunk);
        if (got < 0) {
            int code = 0;
            const char* text = gzerror(file, &code);
            fail(path, std::string("corrupt compressed data (zlib: ") + (text && *text ? text : "error") + ")");
        }
        if (got == 0) break;
        total += static_cast<std::size_t>(got);
    }
    return total;
}

struct GzFile {
    gzFile file = nullptr;
    ~GzFile() {
        if (file) gzclose(file);
    }
};

NiftiHeader read_header(const std::filesystem::path& path, gzFile file) {
    std::array<unsigned char, nifti2_layout.header_bytes> bytes{};
    const std::size_t got = read_some(path, file, bytes.data(), nifti1_layout.header_bytes);
    NiftiHeader header;
    const Layout* layout = nullptr;
    for (const bool swapped : {false, true}) {
        const auto sizeof_hdr = got >= 4 ? get<std::int32_t>(bytes.data(), 0, swapped) : 0;
        for (const Layout* candidate : {&nifti1_layout, &nifti2_layout})
            if (!layout && sizeof_hdr == static_cast<std::int32_t>(candidate->header_bytes)) {
                layout = candidate;
                header.swapped = swapped;
            }
    }
    if (!layout && got < nifti1_layout.header_bytes)
        fail(path, "truncated: not a NIfTI file (header is " + std::to_string(got) + " bytes, needs 348)");
    if (!layout) fail(path, "not a NIfTI file (sizeof_hdr is neither 348, NIfTI-1, nor 540, NIfTI-2)");
    header.version = layout->version;
    std::size_t total = got;
    if (layout->version == 2) total += read_some(path, file, bytes.data() + got, layout->header_bytes - got);
    if (total < layout->header_bytes)
        fail(path, "truncated: NIfTI-" + std::to_string(layout->version) + " header is " + std::to_string(total) +
                       " bytes, needs " + std::to_string(layout->header_bytes));

    // Magic: "n+1\0" at 344 (nifti1.h), "n+2\0\r\n\032\n" at 4 (nifti2.h; the \r\n\032\n catches a file mangled by
    // text-mode transfer). "ni1"/"ni2" mark a .hdr/.img pair, whose voxels live in another file.
    const bool wide = layout->version == 2;
    const unsigned char* magic = bytes.data() + (wide ? 4 : 344);
    if (wide ? std::memcmp(magic, "n+2\0\r\n\032\n", 8) != 0 : std::memcmp(magic, "n+1\0", 4) != 0)
        fail(path, std::string("not a single-file NIfTI-") + (wide ? "2" : "1") + " image (magic is not \"n+" +
                       (wide ? "2" : "1") + "\"; .hdr/.img pairs are not supported)");

    const bool s = header.swapped;
    const unsigned char* b = bytes.data();
    const auto real = [&](std::size_t offset) {
        return wide ? get<double>(b, offset, s) : static_cast<double>(get<float>(b, offset, s));
    };
    const std::size_t real_bytes = wide ? 8 : 4;
    for (std::size_t n = 0; n < 8; ++n) {
        header.dim[n] =
            wide ? get<std::int64_t>(b, layout->dim + 8 * n, s) : get<std::int16_t>(b, layout->dim + 2 * n, s);
        header.pixdim[n] = real(layout->pixdim + real_bytes * n);
    }
    header.datatype = get<std::int16_t>(b, layout->datatype, s);
    header.bitpix = get<std::int16_t>(b, layout->bitpix, s);
    if (wide) {
        const auto offset = get<std::int64_t>(b, layout->vox_offset, s);
        // Bounded so that the double holds it exactly and the offsets computed from it cannot overflow.
        header.vox_offset = offset >= 0 && offset <= (std::int64_t{1} << 62) ? static_cast<double>(offset) : -1.0;
        header.qform_code = get<std::int32_t>(b, layout->qform_code, s);
        header.sform_code = get<std::int32_t>(b, layout->sform_code, s);
    } else {
        header.vox_offset = get<float>(b, layout->vox_offset, s);
        header.qform_code = get<std::int16_t>(b, layout->qform_code, s);
        header.sform_code = get<std::int16_t>(b, layout->sform_code, s);
    }
    header.scl_slope = real(layout->scl_slope);
    header.scl_inter = real(layout->scl_inter);
    for (std::size_t n = 0; n < 6; ++n)
        header.quatern[n] = real(layout->quatern_b + real_bytes * n);
    for (std::size_t row = 0; row < 3; ++row)
        for (std::size_t column = 0; column < 4; ++column)
            header.srow[row][column] = real(layout->srow_x + real_bytes * (4 * row + column));
    return header;
}

struct Datatype {
    int code;
    const char* name;
    int bits;
    ScalarType type;  // what the volume holds without scaling
    bool converted;   // not a volren type: converted to float32
};

// nifti1.h DT_* codes (nifti2.h shares them). int8, int32 and float64 are converted to float32 (int32 beyond 2^24
// loses precision).
constexpr Datatype datatypes[] = {
    {2, "uint8", 8, ScalarType::uint8, false},      {4, "int16", 16, ScalarType::int16, false},
    {512, "uint16", 16, ScalarType::uint16, false}, {16, "float32", 32, ScalarType::float32, false},
    {256, "int8", 8, ScalarType::float32, true},    {8, "int32", 32, ScalarType::float32, true},
    {64, "float64", 64, ScalarType::float32, true},
};

// The grid: dims, and the frame count of a time series (dim[4]); every other dimension must be 1.
struct Grid {
    glm::ivec3 dims{0};
    std::int64_t frames = 1;
};

Grid read_grid(const std::filesystem::path& path, const NiftiHeader& header) {
    // dim[0] is the number of dimensions: 3, or 4 for a time series (dim[5..7] hold vector or matrix components).
    const std::int64_t ndim = header.dim[0];
    if (ndim < 3 || ndim > 7)
        fail(path, "dim[0] = " + std::to_string(ndim) + ": volumes need 3 dimensions (4 for a time series)");
    Grid grid;
    for (int axis = 0; axis < 3; ++axis) {
        const std::int64_t size = header.dim[static_cast<std::size_t>(axis) + 1];
        if (size <= 0)
            fail(path,
                 "dimensions must be positive, got dim[" + std::to_string(axis + 1) + "] = " + std::to_string(size));
        if (size > INT_MAX)
            fail(path, "dim[" + std::to_string(axis + 1) + "] = " + std::to_string(size) + " is above 2^31 - 1");
        grid.dims[axis] = static_cast<int>(size);
    }
    for (std::int64_t extra = 4; extra <= ndim; ++extra) {
        const std::int64_t size = header.dim[static_cast<std::size_t>(extra)];
        const std::string name = "dim[" + std::to_string(extra) + "] = " + std::to_string(size);
        // 0 or negative: an empty image, not a single volume.
        if (size < 1) fail(path, name + ": every dimension beyond the third must be at least 1");
        if (extra == 4) {
            if (size > INT_MAX) fail(path, name + ": more time frames than volren can index");
            grid.frames = size;
        } else if (size > 1) {
            fail(path, name + ": vector, matrix or multi-component data (dim[5..7] > 1) is not supported");
        }
    }
    return grid;
}

// nifti1.h, "Method 2": the rotation of the unit quaternion (a, b, c, d), a = sqrt(1 - b^2 - c^2 - d^2), times the
// voxel sizes, with qfac = pixdim[0] (-1 or 1; 0 is taken as 1) negating the third column. As nifti1_io.c's
// nifti_quatern_to_mat44 does, b, c, d whose squares sum past 1 (float rounding of a 180-degree turn) are
// renormalised with a = 0.
glm::dmat3 qform_matrix(const NiftiHeader& header, glm::dvec3 voxel_size) {
    double b = header.quatern[0], c = header.quatern[1], d = header.quatern[2];
    double a = 1.0 - (b * b + c * c + d * d);
    if (a < 1e-7) {
        const double scale = 1.0 / std::sqrt(b * b + c * c + d * d);
        b *= scale, c *= scale, d *= scale;
        a = 0.0;
    } else {
        a = std::sqrt(a);
    }
    const double qfac = header.pixdim[0] < 0.0 ? -1.0 : 1.0;
    // glm is column-major: m[column][row].
    glm::dmat3 r;
    r[0] = {a * a + b * b - c * c - d * d, 2 * b * c + 2 * a * d, 2 * b * d - 2 * a * c};
    r[1] = {2 * b * c - 2 * a * d, a * a + c * c - b * b - d * d, 2 * c * d + 2 * a * b};
    r[2] = {2 * b * d + 2 * a * c, 2 * c * d - 2 * a * b, a * a + d * d - c * c - b * b};
    return glm::dmat3(r[0] * voxel_size.x, r[1] * voxel_size.y, r[2] * (voxel_size.z * qfac));
}

GridPlacement read_placement(const std::filesystem::path& path, const NiftiHeader& header) {
    // Precedence (nibabel's Nifti1Header.get_best_affine): the sform (nifti1.h "Method 3") when sform_code > 0,
    // else the qform ("Method 2") when qform_code > 0, else "Method 1", the voxel sizes alone. nibabel's fallback
    // is Analyze's (x flipped, centred on the grid); volren follows nifti1.h's Method 1 (no flip, no offset), as
    // nifti1_io.c and ITK do.
    const auto voxel_sizes = [&] {
        glm::dvec3 size;
        for (int axis = 0; axis < 3; ++axis) {
            const double value = header.pixdim[static_cast<std::size_t>(axis) + 1];
            if (!(value > 0.0) || !std::isfinite(value))
                fail(path, "pixdim[" + std::to_string(axis + 1) + "] must be a positive spacing");
            size[axis] = value;
        }
        return size;
    };
    glm::dmat3 matrix;  // index (i,j,k) -> RAS world, before the translation; column a = index axis a
    glm::dvec3 translation(0.0);
    const char* source = "sform";
    if (header.sform_code > 0) {
        for (int column = 0; column < 3; ++column)
            for (int row = 0; row < 3; ++row)
                matrix[column][row] = header.srow[row][column];
        translation = {header.srow[0][3], header.srow[1][3], header.srow[2][3]};
    } else if (header.qform_code > 0) {
        source = "qform";
        matrix = qform_matrix(header, voxel_sizes());
        translation = {header.quatern[3], header.quatern[4], header.quatern[5]};
    } else {
        source = "pixdim";
        const glm::dvec3 size = voxel_sizes();
        matrix = glm::dmat3(glm::dvec3(size.x, 0, 0), glm::dvec3(0, size.y, 0), glm::dvec3(0, 0, size.z));
    }

    // NIfTI's world is RAS (+x right, +y anterior, +z superior: nifti1.h, "the x,y,z coordinates refer to ...
    // +x = Right, +y = Anterior, +z = Superior"); volren's is DICOM's LPS (docs/formats.md). x_LPS = F x_RAS with
    // F = diag(-1, -1, 1): the first two rows of the matrix and of the translation change sign.
    const glm::dmat3 ras_to_lps(glm::dvec3(-1, 0, 0), glm::dvec3(0, -1, 0), glm::dvec3(0, 0, 1));
    matrix = ras_to_lps * matrix;
    translation = ras_to_lps * translation;

    GridPlacement placement;
    placement.origin = translation;
    if (!std::isfinite(translation.x) || !std::isfinite(translation.y) || !std::isfinite(translation.z))
        fail(path, std::string("the ") + source + " translation is not finite");
    // Spacing from the column lengths, the direction checked for shear and snapped to a rotation (io_common).
    split_axis_steps(path, std::string("the ") + source, matrix, placement);
    return placement;
}

// Scaling (nifti1.h, scl_slope): "If the scl_slope field is nonzero, then each voxel value in the dataset should
// be scaled as y = scl_slope * x + scl_inter". Non-finite values are ignored, as nibabel does; (1, 0) is the
// identity and needs no conversion.
bool scaled(const NiftiHeader& header) {
    const double slope = header.scl_slope, intercept = header.scl_inter;
    return std::isfinite(slope) && std::isfinite(intercept) && slope != 0.0 && (slope != 1.0 || intercept != 0.0);
}

template <class Source>
void convert(const std::byte* source, float* target, std::size_t count, double slope, double intercept) {
    for (std::size_t n = 0; n < count; ++n) {
        Source value;
        std::memcpy(&value, source + n * sizeof(Source), sizeof(Source));
        target[n] = static_cast<float>(static_cast<double>(value) * slope + intercept);
    }
}

void convert_to_float(int datatype, const std::byte* source, float* target, std::size_t count, double slope,
                      double intercept) {
    switch (datatype) {
    case 2: return convert<std::uint8_t>(source, target, count, slope, intercept);
    case 4: return convert<std::int16_t>(source, target, count, slope, intercept);
    case 512: return convert<std::uint16_t>(source, target, count, slope, intercept);
    case 16: return convert<float>(source, target, count, slope, intercept);
    case 256: return convert<std::int8_t>(source, target, count, slope, intercept);
    case 8: return convert<std::int32_t>(source, target, count, slope, intercept);
    case 64: return convert<double>(source, target, count, slope, intercept);
    default: assert(false && "datatype checked against the table");
    }
}

// The header's datatype and the loaded volume's type; fails for a type volren cannot hold.
const Datatype& read_datatype(const std::filesystem::path& path, const NiftiHeader& header) {
    const Datatype* datatype = nullptr;
    for (const auto& d : datatypes)
        if (d.code == header.datatype) datatype = &d;
    if (!datatype)
        fail(path, "unsupported datatype " + std::to_string(header.datatype) +
                       " (supported: uint8, int16, uint16, float32; int8, int32, float64 become float32)");
    if (header.bitpix != datatype->bits)
        fail(path, "bitpix " + std::to_string(header.bitpix) + " does not match datatype " + datatype->name);
    return *datatype;
}

}  // namespace

int nifti_time_frames(const std::filesystem::path& path) {
    checked_file_size(path);
    GzFile file{gzopen(path.c_str(), "rb")};
    if (!file.file) fail(path, "cannot open for reading");
    return static_cast<int>(read_grid(path, read_header(path, file.file)).frames);
}

Volume load_nifti(const std::filesystem::path& path, const LoadOptions& options) {
    const std::uint64_t file_bytes = checked_file_size(path);
    GzFile file{gzopen(path.c_str(), "rb")};
    if (!file.file) fail(path, "cannot open for reading");
    gzbuffer(file.file, 1u << 17);  // zlib's default 8 KiB input buffer costs a read call per 8 KiB

    // Validate everything the header says before allocating anything.
    const NiftiHeader header = read_header(path, file.file);
    const Grid grid = read_grid(path, header);
    const Datatype& datatype = read_datatype(path, header);
    const bool apply_scaling = scaled(header);
    const ScalarType type = apply_scaling ? ScalarType::float32 : datatype.type;
    const GridPlacement placement = read_placement(path, header);
    const std::int64_t frame = select_time_frame(path, grid.frames, options);
    check_volume_size(path, grid.dims, type, options);
    const auto source_bytes = static_cast<std::uint64_t>(datatype.bits / 8);
    check_budget(path, grid.dims, source_bytes, options);  // also bounds the frame's file bytes below 2^64
    const std::uint64_t frame_bytes = static_cast<std::uint64_t>(grid.dims.x) *
                                      static_cast<std::uint64_t>(grid.dims.y) *
                                      static_cast<std::uint64_t>(grid.dims.z) * source_bytes;
    const std::uint64_t header_bytes = header.version == 2 ? nifti2_layout.header_bytes : nifti1_layout.header_bytes;
    // The data starts at vox_offset, at or after the header (nifti1.h: "vox_offset >= 352" with the extension
    // flag; the header's size is the least that can be right). A float as large as 1e29 would not convert to a
    // 64-bit offset (undefined behaviour), so the bound comes first.
    if (!(header.vox_offset >= static_cast<double>(header_bytes)) || !(header.vox_offset <= 0x1p62))
        fail(path, "bad vox_offset (must be at least " + std::to_string(header_bytes) + " and at most 2^62)");
    const auto data_start = static_cast<std::uint64_t>(header.vox_offset);
    // frames < 2^31 and frame_bytes is within the memory budget, yet with a large budget the whole series can
    // still pass 2^64 bytes: checked, not assumed.
    const auto frames = static_cast<std::uint64_t>(grid.frames);
    if (frame_bytes > (std::numeric_limits<std::uint64_t>::max() - data_start) / frames)
        fail(path, "the data size (" + std::to_string(frames) + " frames of " + std::to_string(frame_bytes) +
                       " bytes) overflows a 64-bit size");
    const std::uint64_t data_end = data_start + frames * frame_bytes;
    const std::string layout_text =
        format_dims(grid.dims) + " " + datatype.name + (frames > 1 ? " x " + std::to_string(frames) + " frames" : "");
    const bool compressed = gzdirect(file.file) == 0;
    // An uncompressed file must hold all the data its header describes. A compressed one is checked only as far
    // as the chosen frame: knowing its full size would mean inflating every later frame.
    if (!compressed && file_bytes < data_end)
        fail(path, "truncated: file holds " + std::to_string(file_bytes) + " bytes, the header needs " +
                       std::to_string(data_end) + " (" + layout_text + ")");

    Volume volume = make_volume(path, grid.dims, type, placement);

    // Only the chosen frame is read: gzseek skips the others (on a compressed stream by inflating them into a
    // discarded buffer, as it must; on a plain file by seeking).
    const std::uint64_t frame_start = data_start + static_cast<std::uint64_t>(frame) * frame_bytes;
    static_assert(sizeof(z_off_t) >= 8, "64-bit file offsets");
    const z_off_t reached = gzseek(file.file, static_cast<z_off_t>(frame_start), SEEK_SET);
    const auto truncated = [&](std::uint64_t available) {
        fail(path, std::string("truncated: ") + (compressed ? "decompressed data holds " : "file holds ") +
                       std::to_string(available) + " bytes, the header needs " +
                       std::to_string(compressed ? frame_start + frame_bytes : data_end) + " (" + layout_text + ")");
    };
    if (reached < 0 || static_cast<std::uint64_t>(reached) != frame_start) {
        // gzseek past the end of a stream fails or stops short; how far it got is what the stream holds.
        const z_off_t at = gztell(file.file);
        truncated(at > 0 ? static_cast<std::uint64_t>(at) : 0);
    }
    const bool direct = !apply_scaling && !datatype.converted;
    if (direct) {
        const std::size_t got = read_some(path, file.file, volume.bytes().data(), volume.bytes().size());
        if (got < volume.bytes().size()) truncated(frame_start + got);
        if (header.swapped) swap_bytes(volume.bytes(), source_bytes);
        return volume;
    }
    // Converted (int8, int32, float64) or scaled: through a buffer of whole voxels.
    const std::size_t chunk_voxels = (1u << 20) / source_bytes;
    std::vector<std::byte> buffer(chunk_voxels * source_bytes);
    float* target = volume.data<float>().data();
    const double slope = apply_scaling ? header.scl_slope : 1.0, intercept = apply_scaling ? header.scl_inter : 0.0;
    std::uint64_t done = 0;
    for (std::size_t first = 0; first < volume.voxel_count(); first += chunk_voxels) {
        const std::size_t count = std::min(chunk_voxels, volume.voxel_count() - first);
        const std::size_t bytes = count * source_bytes;
        const std::size_t got = read_some(path, file.file, buffer.data(), bytes);
        if (got < bytes) truncated(frame_start + done + got);
        done += got;
        if (header.swapped) swap_bytes({buffer.data(), bytes}, source_bytes);
        convert_to_float(datatype.code, buffer.data(), target + first, count, slope, intercept);
    }
    return volume;
}

}  // namespace volren::io
