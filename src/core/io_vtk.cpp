// VTK glue: .vti (vtkXMLImageDataReader) and NIfTI-1 (vtkNIFTIImageReader); DICOM is read through GDCM (io_dicom.cpp).
// All VTK includes live in this file because they compile slowly. VTK's own logging is silenced and failures
// are detected here (an error observer, then checks of the output's dims, components and type), so that every
// problem reaches the caller as one "PATH: problem" line.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <mutex>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkExecutive.h>
#include <vtkImageData.h>
#include <vtkLogger.h>
#include <vtkMatrix3x3.h>
#include <vtkNIFTIImageReader.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLImageDataReader.h>

#include <volren/error.h>

#include "io_common.h"
#include "io_nifti.h"

namespace volren::io {
namespace {

void silence_vtk() {
    static std::once_flag once;
    std::call_once(once, [] {
        vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
        vtkObject::GlobalWarningDisplayOff();
    });
}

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
    return vtk_type == VTK_CHAR || vtk_type == VTK_SIGNED_CHAR || vtk_type == VTK_INT ||
           vtk_type == VTK_UNSIGNED_INT || vtk_type == VTK_DOUBLE;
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
        vtkTemplateMacro(convert_to_float(static_cast<const VTK_TT*>(array->GetVoidPointer(0)) + first, target,
                                          count, slope, intercept));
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

} // namespace

Volume load_vti(const std::filesystem::path& path, const LoadOptions& options) {
    checked_file_size(path);
    silence_vtk();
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
    for (int axis = 0; axis < 3; ++axis) {
        const long long low = std::stoll(match[1 + 2 * axis]), high = std::stoll(match[2 + 2 * axis]);
        if (high < low || high - low + 1 > INT32_MAX)
            fail(path, "WholeExtent " + std::to_string(low) + " " + std::to_string(high) +
                           " gives a non-positive size");
        dims[axis] = static_cast<int>(high - low + 1);
    }
    std::uint64_t bytes_per_voxel = 4;
    static const std::regex array_pattern(R"re(<PointData[^>]*>\s*<DataArray([^>]*)>)re");
    if (std::regex_search(prefix, match, array_pattern)) {
        const std::string attributes = match[1];
        static const std::regex type_pattern(R"re(type\s*=\s*"(\w+)")re"), components_pattern(
            R"re(NumberOfComponents\s*=\s*"(\d+)")re");
        std::smatch attribute;
        if (std::regex_search(attributes, attribute, type_pattern)) bytes_per_voxel = vtk_xml_type_size(attribute[1]);
        if (std::regex_search(attributes, attribute, components_pattern) && attribute[1] != "1")
            fail(path, "multi-component data (" + std::string(attribute[1]) +
                           " components per voxel) is not supported");
    }
    check_budget(path, dims, bytes_per_voxel, options);

    vtkNew<vtkXMLImageDataReader> reader;
    const auto observer = observe(reader);
    reader->SetFileName(path.c_str());
    reader->Update();
    if (!observer->error.empty()) fail(path, observer->error);
    vtkImageData* image = reader->GetOutput();
    vtkDataArray* scalars = single_component_scalars(path, image);
    if (image_dims(image) != dims)
        fail(path, "reader returned " + format_dims(image_dims(image)) + " voxels, WholeExtent says " +
                       format_dims(dims));
    check_values(path, scalars, dims);
    if (vtkMatrix3x3* direction = image->GetDirectionMatrix(); direction && !direction->IsIdentity())
        fail(path, "Direction is not the identity (only axis-aligned volumes are supported)");

    double spacing[3], origin[3];
    int extent[6];
    image->GetSpacing(spacing);
    image->GetOrigin(origin);
    image->GetExtent(extent);
    // VTK places point (i,j,k) of the extent at origin + i*spacing: an extent that does not start at 0 shifts
    // volren's origin (index 0) to the extent's first point.
    const glm::dvec3 s(spacing[0], spacing[1], spacing[2]);
    const glm::dvec3 o = glm::dvec3(origin[0], origin[1], origin[2]) + glm::dvec3(extent[0], extent[2], extent[4]) * s;
    Volume volume = make_volume(path, dims, volume_type(path, scalars, false), s, o);
    copy_values(scalars, 0, volume.voxel_count(), volume, 0);
    return volume;
}

Volume load_nifti(const std::filesystem::path& path, const LoadOptions& options) {
    silence_vtk();
    const NiftiHeader header = read_nifti_header(path, options);
    vtkNew<vtkNIFTIImageReader> reader;
    const auto observer = observe(reader);
    reader->SetFileName(path.c_str());
    reader->Update();
    if (!observer->error.empty()) fail(path, observer->error);
    vtkImageData* image = reader->GetOutput();
    vtkDataArray* scalars = single_component_scalars(path, image);
    if (image_dims(image) != header.dims)
        fail(path, "reader returned " + format_dims(image_dims(image)) + " voxels, the header says " +
                       format_dims(header.dims));
    check_values(path, scalars, header.dims);
    // vtkNIFTIImageReader keeps the file's voxel order (i fastest, as nibabel indexes it) except when the affine
    // is left-handed (QFac -1, e.g. a flipped sform): then it reverses the slices so that VTK's indices are
    // right-handed. volren keeps the file's order, so such slices are reversed back. Spacing and origin come from
    // our header parse (see read_nifti_header for the origin rule).
    Volume volume = make_volume(path, header.dims, volume_type(path, scalars, header.apply_scaling), header.spacing,
                                header.origin);
    const auto slice_voxels = static_cast<std::size_t>(header.dims.x) * static_cast<std::size_t>(header.dims.y);
    const auto slices = static_cast<std::size_t>(header.dims.z);
    const bool reversed = reader->GetQFac() < 0.0;
    for (std::size_t k = 0; k < slices; ++k)
        copy_values(scalars, (reversed ? slices - 1 - k : k) * slice_voxels, slice_voxels, volume, k * slice_voxels,
                    header.slope, header.intercept);
    return volume;
}

} // namespace volren::io
