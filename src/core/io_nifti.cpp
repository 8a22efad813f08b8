#include "io_nifti.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <zlib.h>

#include "io_common.h"

namespace volren::io {
namespace {

// Byte offsets of the NIfTI-1 header fields used here (nifti1.h, struct nifti_1_header).
constexpr std::size_t header_size = 348;
constexpr std::size_t off_dim = 40, off_datatype = 70, off_bitpix = 72, off_pixdim = 76, off_vox_offset = 108,
                      off_scl_slope = 112, off_scl_inter = 116, off_qform_code = 252, off_sform_code = 254,
                      off_quatern_b = 256, off_srow_x = 280, off_magic = 344;

class HeaderBytes {
public:
    HeaderBytes(const std::array<unsigned char, header_size>& bytes, bool swapped) : bytes_(bytes), swapped_(swapped) {}
    template <class T> T get(std::size_t offset) const {
        std::array<unsigned char, sizeof(T)> raw;
        std::memcpy(raw.data(), bytes_.data() + offset, sizeof(T));
        if (swapped_) std::reverse(raw.begin(), raw.end());
        T value;
        std::memcpy(&value, raw.data(), sizeof(T));
        return value;
    }
    std::int16_t i16(std::size_t offset) const { return get<std::int16_t>(offset); }
    float f32(std::size_t offset) const { return get<float>(offset); }

private:
    const std::array<unsigned char, header_size>& bytes_;
    bool swapped_;
};

struct Datatype {
    int code;
    const char* name;
    int bits;
    ScalarType type;
    bool converted;  // stored type is not a volren type: converted to float32
};

// nifti1.h DT_* codes. int8, int32 and float64 are converted to float32 (int32 beyond 2^24 loses precision).
constexpr Datatype datatypes[] = {
    {2, "uint8", 8, ScalarType::uint8, false},          {4, "int16", 16, ScalarType::int16, false},
    {512, "uint16", 16, ScalarType::uint16, false},     {16, "float32", 32, ScalarType::float32, false},
    {256, "int8", 8, ScalarType::float32, true},        {8, "int32", 32, ScalarType::float32, true},
    {64, "float64", 64, ScalarType::float32, true},
};

// True when the 3x3 part is a pure positive diagonal scale: no rotation, no shear, no flip.
bool positive_diagonal(const double m[3][3]) {
    const double scale = std::max({std::fabs(m[0][0]), std::fabs(m[1][1]), std::fabs(m[2][2])});
    if (!(scale > 0.0)) return false;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            if (r == c ? !(m[r][c] > 0.0) : std::fabs(m[r][c]) > 1e-6 * scale) return false;
    return true;
}

} // namespace

NiftiHeader read_nifti_header(const std::filesystem::path& path, const LoadOptions& options) {
    const std::uint64_t file_bytes = checked_file_size(path);
    std::array<unsigned char, header_size> bytes{};
    {
        // gzopen reads plain files unchanged, so one path serves .nii and .nii.gz.
        gzFile file = gzopen(path.c_str(), "rb");
        if (!file) fail(path, "cannot open for reading");
        const int got = gzread(file, bytes.data(), header_size);
        gzclose(file);
        if (got != static_cast<int>(header_size))
            fail(path, "truncated: not a NIfTI-1 file (header is " + std::to_string(std::max(got, 0)) +
                           " bytes, needs 348)");
    }
    std::int32_t sizeof_hdr;
    std::memcpy(&sizeof_hdr, bytes.data(), 4);
    bool swapped = false;
    if (sizeof_hdr != 348) {
        std::array<unsigned char, 4> raw;
        std::memcpy(raw.data(), bytes.data(), 4);
        std::reverse(raw.begin(), raw.end());
        std::memcpy(&sizeof_hdr, raw.data(), 4);
        if (sizeof_hdr != 348) fail(path, "not a NIfTI-1 file (sizeof_hdr is not 348)");
        swapped = true;  // the file was written on a machine of the other byte order
    }
    const HeaderBytes h(bytes, swapped);
    if (std::memcmp(bytes.data() + off_magic, "n+1\0", 4) != 0)
        fail(path, "not a single-file NIfTI-1 image (magic is not \"n+1\"; .hdr/.img pairs are not supported)");

    // dim[0] is the number of dimensions: 3, or 4 with a single time point.
    const int ndim = h.i16(off_dim);
    NiftiHeader header;
    if (ndim < 3 || ndim > 7) fail(path, "dim[0] = " + std::to_string(ndim) + ": volumes need 3 dimensions");
    for (int axis = 0; axis < 3; ++axis) {
        header.dims[axis] = h.i16(off_dim + 2 * (axis + 1));
        if (header.dims[axis] <= 0)
            fail(path, "dimensions must be positive, got dim[" + std::to_string(axis + 1) + "] = " +
                           std::to_string(header.dims[axis]));
    }
    for (int extra = 4; extra <= ndim; ++extra) {
        const int size = h.i16(off_dim + 2 * extra);
        if (size > 1)
            fail(path, "dim[" + std::to_string(extra) + "] = " + std::to_string(size) +
                           ": only single 3D volumes are supported (no time series or vectors)");
        // 0 or negative: an empty 4D..7D image. vtkNIFTIImageReader crashes on dim[5..7] = 0.
        if (size < 1)
            fail(path, "dim[" + std::to_string(extra) + "] = " + std::to_string(size) +
                           ": every dimension beyond the third must be 1");
    }

    header.datatype = h.i16(off_datatype);
    const Datatype* datatype = nullptr;
    for (const auto& d : datatypes)
        if (d.code == header.datatype) datatype = &d;
    if (!datatype)
        fail(path, "unsupported datatype " + std::to_string(header.datatype) +
                       " (supported: uint8, int16, uint16, float32; int8, int32, float64 become float32)");
    if (h.i16(off_bitpix) != datatype->bits)
        fail(path, "bitpix " + std::to_string(h.i16(off_bitpix)) + " does not match datatype " + datatype->name);
    header.source_bytes_per_voxel = static_cast<std::uint64_t>(datatype->bits / 8);

    // NIfTI-1: scaling applies when scl_slope is non-zero; the identity (1, 0) needs no conversion.
    const double slope = h.f32(off_scl_slope), intercept = h.f32(off_scl_inter);
    if (std::isfinite(slope) && std::isfinite(intercept) && slope != 0.0 && (slope != 1.0 || intercept != 0.0)) {
        header.apply_scaling = true;
        header.slope = slope;
        header.intercept = intercept;
    }
    header.type = header.apply_scaling ? ScalarType::float32 : datatype->type;

    for (int axis = 0; axis < 3; ++axis) {
        const double spacing = std::fabs(h.f32(off_pixdim + 4 * (axis + 1)));
        if (!(spacing > 0.0) || !std::isfinite(spacing))
            fail(path, "pixdim[" + std::to_string(axis + 1) + "] must be a positive spacing");
        header.spacing[axis] = spacing;
    }

    // Origin (volren's decision; docs/formats.md): the sform (method 3) when sform_code > 0, else the qform
    // (method 2) when qform_code > 0. Its translation becomes the origin only when the 3x3 part is a pure
    // positive diagonal scale, i.e. the voxel axes already run along +x, +y, +z; for a rotated or flipped
    // affine an origin alone would put the volume in the wrong place, so the origin stays 0.
    double m[3][3] = {};
    glm::dvec3 translation(0.0);
    bool have_affine = false;
    if (h.i16(off_sform_code) > 0) {
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) m[r][c] = h.f32(off_srow_x + 16 * r + 4 * c);
            translation[r] = h.f32(off_srow_x + 16 * r + 12);
        }
        have_affine = true;
    } else if (h.i16(off_qform_code) > 0) {
        // nifti1.h, method 2: R from the quaternion (b, c, d), a = sqrt(1 - b^2 - c^2 - d^2); qfac = pixdim[0]
        // (0 taken as 1) negates the third column.
        const double b = h.f32(off_quatern_b), c = h.f32(off_quatern_b + 4), d = h.f32(off_quatern_b + 8);
        const double a = std::sqrt(std::max(0.0, 1.0 - (b * b + c * c + d * d)));
        const double qfac = h.f32(off_pixdim) < 0.0f ? -1.0 : 1.0;
        const double r[3][3] = {{a * a + b * b - c * c - d * d, 2 * b * c - 2 * a * d, 2 * b * d + 2 * a * c},
                                {2 * b * c + 2 * a * d, a * a + c * c - b * b - d * d, 2 * c * d - 2 * a * b},
                                {2 * b * d - 2 * a * c, 2 * c * d + 2 * a * b, a * a + d * d - c * c - b * b}};
        for (int row = 0; row < 3; ++row)
            for (int col = 0; col < 3; ++col)
                m[row][col] = r[row][col] * header.spacing[col] * (col == 2 ? qfac : 1.0);
        for (int axis = 0; axis < 3; ++axis) translation[axis] = h.f32(off_quatern_b + 12 + 4 * axis);
        have_affine = true;
    }
    if (have_affine && positive_diagonal(m) && std::isfinite(translation.x) && std::isfinite(translation.y) &&
        std::isfinite(translation.z))
        header.origin = translation;

    // Sizes: the budget before anything is allocated (the larger of VTK's buffer and ours), and for an
    // uncompressed file the data must be there in full.
    check_budget(path, header.dims, std::max<std::uint64_t>(header.source_bytes_per_voxel, scalar_size(header.type)),
                 options);
    const double vox_offset = h.f32(off_vox_offset);
    // Bounded above as well: a float as large as 1e29 does not convert to a 64-bit offset (undefined behaviour).
    if (!(vox_offset >= 348.0) || !(vox_offset <= 0x1p62))
        fail(path, "bad vox_offset (must be at least 348 and at most 2^62)");
    const std::uint64_t data_bytes = static_cast<std::uint64_t>(header.dims.x) *
                                     static_cast<std::uint64_t>(header.dims.y) *
                                     static_cast<std::uint64_t>(header.dims.z) * header.source_bytes_per_voxel;
    const std::string name = path.filename().string();
    const bool compressed = name.size() > 3 && name.compare(name.size() - 3, 3, ".gz") == 0;
    const auto data_start = static_cast<std::uint64_t>(vox_offset);
    std::uint64_t available = file_bytes;
    if (compressed) {
        // vtkNIFTIImageReader reads a truncated .nii.gz without an error (the missing voxels are garbage), so
        // count the decompressed bytes first: one extra pass of inflate, small next to the reading itself.
        available = 0;
        gzFile file = gzopen(path.c_str(), "rb");
        if (!file) fail(path, "cannot open for reading");
        std::vector<unsigned char> buffer(1 << 20);
        int got = 0;
        while (available < data_start + data_bytes &&
               (got = gzread(file, buffer.data(), static_cast<unsigned>(buffer.size()))) > 0)
            available += static_cast<std::uint64_t>(got);
        gzclose(file);
    }
    if (available < data_start + data_bytes)
        fail(path, std::string("truncated: ") + (compressed ? "decompressed data holds " : "file holds ") +
                       std::to_string(available) + " bytes, the header needs " +
                       std::to_string(data_start + data_bytes) + " (" + format_dims(header.dims) + " " +
                       datatype->name + ")");
    return header;
}

} // namespace volren::io
