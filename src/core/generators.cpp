#include <volren/core/generators.h>

#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include <volren/core/error.h>
#include <volren/core/voxel_file.h>

#include "parallel.h"

namespace volren {

namespace {

constexpr std::array<std::string_view, 5> names = {"marschner_lobb", "sphere", "constant", "ramp", "engine_like"};

// Coordinates in [-1, 1] across the grid (the centre of a 1-voxel axis is 0).
double normalised(int n, int size) {
    return size > 1 ? -1.0 + 2.0 * n / (size - 1) : 0.0;
}

// Marschner & Lobb 1994, "An evaluation of reconstruction filters for volume rendering", eq. 1-2: fM = 6,
// alpha = 0.25, scaled from [0,1] to [0,255].
double marschner_lobb(double x, double y, double z) {
    constexpr double fm = 6.0, alpha = 0.25, pi = std::numbers::pi;
    const double r = std::sqrt(x * x + y * y);
    const double rho = std::cos(2.0 * pi * fm * std::cos(pi * r / 2.0));
    return 255.0 * (1.0 - std::sin(pi * z / 2.0) + alpha * (1.0 + rho)) / (2.0 * (1.0 + alpha));
}

double sphere(double x, double y, double z) {
    // A smooth edge 0.1 wide around radius 0.8: a band of values for transfer functions to pick out.
    const double r = std::sqrt(x * x + y * y + z * z);
    const double t = std::clamp((0.85 - r) / 0.1, 0.0, 1.0);
    return 255.0 * t * t * (3.0 - 2.0 * t);
}

// A counter-based hash (SplitMix64 finaliser): the same noise for a voxel whatever order voxels are filled in.
std::uint64_t mix(std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}
double unit_uniform(std::uint64_t bits) {
    return (static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53;
}
double gaussian_noise(std::uint64_t voxel) {
    // Box-Muller from two hashed uniforms.
    const double u1 = unit_uniform(mix(2 * voxel)), u2 = unit_uniform(mix(2 * voxel + 1));
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

// Occupancy in [0,1] from a signed distance (negative inside), with a soft edge of width w.
double soft(double distance, double w = 0.015) {
    return 1.0 / (1.0 + std::exp(distance / w));
}

// A cast block with three cylinder bores holding denser liners, and a shaft: two materials (housing ~110,
// liners/shaft ~220), smooth edges and mild noise, like the CT engine of the literature's benchmarks.
double engine_like(double x, double y, double z, std::uint64_t voxel) {
    const double block = std::max({std::abs(x) - 0.8, std::abs(y) - 0.55, std::abs(z) - 0.7});
    double bores = 1e9;
    for (double c : {-0.45, 0.0, 0.45})
        bores = std::min(bores, std::hypot(x - c, y) - 0.18);
    const double liner_cylinder = std::max(bores - 0.05, std::abs(z) - 0.9);
    const double housing = soft(std::max(block, -bores));
    const double liner = soft(std::max(liner_cylinder, -(bores + 0.05)));
    const double shaft = soft(std::max(std::hypot(y + 0.4, z) - 0.08, std::abs(x) - 0.95));
    double v = std::clamp(110.0 * housing + 220.0 * std::max(liner, shaft), 0.0, 255.0);
    if (v > 5.0) v += 3.0 * gaussian_noise(voxel);
    return std::clamp(v, 0.0, 255.0);
}

glm::ivec3 default_dims(std::string_view name) {
    if (name == "marschner_lobb") return {41, 41, 41};
    if (name == "engine_like") return {256, 256, 110};
    return {64, 64, 64};
}

}  // namespace

std::span<const std::string_view> generator_names() {
    return names;
}

namespace {

void check_generator(std::string_view name, const GeneratorOptions& options) {
    if (std::find(names.begin(), names.end(), name) == names.end()) {
        std::string known;
        for (auto n : names)
            known += (known.empty() ? "" : ", ") + std::string(n);
        throw Error("unknown generator '" + std::string(name) + "' (known: " + known + ")");
    }
    if (options.axis < 0 || options.axis > 2) throw Error("generator axis must be 0, 1 or 2");
}

// Voxel (i, j, k) of the named volume of `dims`; the noise is keyed to the voxel's linear index in the whole grid,
// so a slab of it holds the same values as the whole.
double generated_value(std::string_view name, const GeneratorOptions& options, glm::ivec3 dims, int i, int j, int k) {
    const double x = normalised(i, dims.x), y = normalised(j, dims.y), z = normalised(k, dims.z);
    if (name == "marschner_lobb") return marschner_lobb(x, y, z);
    if (name == "sphere") return sphere(x, y, z);
    if (name == "constant") return options.value;
    if (name == "ramp") return 255.0 * 0.5 * (normalised(glm::ivec3(i, j, k)[options.axis], dims[options.axis]) + 1.0);
    const std::uint64_t voxel =
        static_cast<std::uint64_t>(i) +
        static_cast<std::uint64_t>(dims.x) * (static_cast<std::uint64_t>(j) + static_cast<std::uint64_t>(dims.y) * k);
    return engine_like(x, y, z, voxel);
}

// Slices [first_slice, first_slice + slab.dims().z) of the volume of `dims` into slab.
void fill_slab(std::string_view name, const GeneratorOptions& options, glm::ivec3 dims, int first_slice, Volume& slab) {
    detail::parallel_for(0, slab.dims().z, 1, [&](int first, int end) {
        for (int k = first; k != end; ++k)
            for (int j = 0; j < dims.y; ++j)
                for (int i = 0; i < dims.x; ++i)
                    slab.set_value(i, j, k, generated_value(name, options, dims, i, j, first_slice + k));
    });
}

}  // namespace

Volume generate(std::string_view name, const GeneratorOptions& options) {
    check_generator(name, options);
    const glm::ivec3 dims = options.dims == glm::ivec3(0) ? default_dims(name) : options.dims;
    Volume volume(dims, options.type, options.spacing, options.origin);
    fill_slab(name, options, dims, 0, volume);
    return volume;
}

GeneratedFile generate_to_nrrd(std::string_view name, const GeneratorOptions& options,
                               const std::filesystem::path& path, std::uint64_t max_buffer_bytes) {
    check_generator(name, options);
    const glm::ivec3 dims = options.dims == glm::ivec3(0) ? default_dims(name) : options.dims;
    const VolumeGrid grid(dims, options.spacing, options.origin);  // checks dims, spacing and origin
    const std::uint64_t slice_bytes = static_cast<std::uint64_t>(dims.x) * dims.y * scalar_size(options.type);
    const int slices = static_cast<int>(std::clamp<std::uint64_t>(max_buffer_bytes / slice_bytes, 1, dims.z));
    NrrdStreamWriter writer(path, dims, options.type, options.spacing, options.origin, glm::dmat3(1.0));
    for (int k = 0; k < dims.z; k += slices) {
        Volume slab({dims.x, dims.y, std::min(slices, dims.z - k)}, options.type, options.spacing, options.origin);
        fill_slab(name, options, dims, k, slab);
        writer.append(slab.bytes());
    }
    writer.finish();
    return {dims, slice_bytes * static_cast<std::uint64_t>(slices)};
}

}  // namespace volren
