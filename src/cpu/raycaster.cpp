#include <volren/raycaster.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <optional>
#include <type_traits>

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <volren/classification_table.h>
#include <volren/error.h>
#include <volren/gradient.h>

namespace volren {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

constexpr int tile_size = 32;

// Everything the inner loop reads, flattened into plain values and pointers: no virtual calls, no allocation.
struct SampleGrid {
    glm::ivec3 dims;
    glm::ivec3 max_base;     ///< largest lower-corner index per axis (dims - 2, or 0 for a 1-voxel axis)
    std::size_t stride_x;    ///< offset to the +x neighbour (0 on a 1-voxel axis, so it reads itself)
    std::size_t stride_y;
    std::size_t stride_z;
    std::size_t row;         ///< dims.x
    std::size_t slice;       ///< dims.x * dims.y
};

SampleGrid make_grid(glm::ivec3 dims) {
    SampleGrid grid;
    grid.dims = dims;
    grid.max_base = glm::max(dims - 2, glm::ivec3(0));
    grid.row = static_cast<std::size_t>(dims.x);
    grid.slice = grid.row * static_cast<std::size_t>(dims.y);
    grid.stride_x = dims.x > 1 ? 1 : 0;
    grid.stride_y = dims.y > 1 ? grid.row : 0;
    grid.stride_z = dims.z > 1 ? grid.slice : 0;
    return grid;
}

// Trilinear weights and the lower-corner voxel of a position in index space (clamped into the grid).
struct Cell {
    std::size_t base;
    glm::vec3 fraction;
};

inline Cell locate(const SampleGrid& grid, glm::vec3 p) {
    p = glm::clamp(p, glm::vec3(0.0f), glm::vec3(grid.dims - 1));
    const glm::ivec3 lower = glm::min(glm::ivec3(p), grid.max_base);
    return {static_cast<std::size_t>(lower.x) + grid.row * static_cast<std::size_t>(lower.y) +
                grid.slice * static_cast<std::size_t>(lower.z),
            p - glm::vec3(lower)};
}

template <class T> inline T trilinear(const T* data, const SampleGrid& grid, const Cell& cell) {
    const std::size_t b = cell.base, sx = grid.stride_x, sy = grid.stride_y, sz = grid.stride_z;
    const glm::vec3 f = cell.fraction;
    // Interpolate along x, then y, then z.
    const T c00 = glm::mix(T(data[b]), T(data[b + sx]), f.x);
    const T c10 = glm::mix(T(data[b + sy]), T(data[b + sy + sx]), f.x);
    const T c01 = glm::mix(T(data[b + sz]), T(data[b + sz + sx]), f.x);
    const T c11 = glm::mix(T(data[b + sz + sy]), T(data[b + sz + sy + sx]), f.x);
    return glm::mix(glm::mix(c00, c10, f.y), glm::mix(c01, c11, f.y), f.z);
}

template <class Voxel> inline float sample_trilinear(const Voxel* voxels, const SampleGrid& grid, const Cell& cell) {
    const std::size_t b = cell.base, sx = grid.stride_x, sy = grid.stride_y, sz = grid.stride_z;
    const glm::vec3 f = cell.fraction;
    auto v = [&](std::size_t n) { return static_cast<float>(voxels[n]); };
    const float c00 = v(b) + (v(b + sx) - v(b)) * f.x;
    const float c10 = v(b + sy) + (v(b + sy + sx) - v(b + sy)) * f.x;
    const float c01 = v(b + sz) + (v(b + sz + sx) - v(b + sz)) * f.x;
    const float c11 = v(b + sz + sy) + (v(b + sz + sy + sx) - v(b + sz + sy)) * f.x;
    const float c0 = c00 + (c10 - c00) * f.y;
    const float c1 = c01 + (c11 - c01) * f.y;
    return c0 + (c1 - c0) * f.z;
}

inline std::size_t nearest_index(const SampleGrid& grid, glm::vec3 p) {
    p = glm::clamp(p + 0.5f, glm::vec3(0.0f), glm::vec3(grid.dims) - 0.5f);
    const glm::ivec3 n = glm::min(glm::ivec3(p), grid.dims - 1);
    return static_cast<std::size_t>(n.x) + grid.row * static_cast<std::size_t>(n.y) +
           grid.slice * static_cast<std::size_t>(n.z);
}

struct ShadingTerms {
    float ambient, diffuse, specular, shininess;
    glm::vec3 to_light;   ///< unit, world space
    glm::vec3 to_viewer;  ///< unit, world space (orthographic; perspective uses it as the headlight direction)
    glm::vec3 halfway;    ///< Blinn's half vector for the two above
};

// Blinn-Phong (Phong 1975, Blinn 1977) with the negated gradient as the normal (Levoy 1988, eq. 5-6), turned
// to face the viewer so that a surface is lit from whichever side it is seen (two-sided lighting).
// A zero gradient has no surface: it is lit as if facing the light (ambient + diffuse, no highlight) so that
// homogeneous regions are not turned black.
inline glm::vec3 shade(glm::vec3 colour, glm::vec3 gradient, const ShadingTerms& terms) {
    const float length_squared = glm::dot(gradient, gradient);
    if (!(length_squared > 0.0f)) return glm::min(colour * (terms.ambient + terms.diffuse), glm::vec3(1.0f));
    glm::vec3 normal = gradient * (-1.0f / std::sqrt(length_squared));
    if (glm::dot(normal, terms.to_viewer) < 0.0f) normal = -normal;
    const float diffuse = std::max(glm::dot(normal, terms.to_light), 0.0f);
    const float specular_base = std::max(glm::dot(normal, terms.halfway), 0.0f);
    const float specular = terms.specular > 0.0f && specular_base > 0.0f
                               ? terms.specular * std::pow(specular_base, terms.shininess)
                               : 0.0f;
    return glm::min(colour * (terms.ambient + terms.diffuse * diffuse) + glm::vec3(specular), glm::vec3(1.0f));
}

} // namespace

class CpuRaycasterData {
public:
    std::shared_ptr<const Volume> volume;
    SampleGrid grid;
    glm::dvec3 spacing;
    glm::dvec3 origin;
    std::vector<glm::vec3> gradients;  ///< empty unless shaded
    std::optional<ClassificationTable> table;
    std::optional<PhongShading> shading;
    Filter filter = Filter::trilinear;
    double step_world = 0.0;
    float early_termination = 0.99f;
    double setup_seconds = 0.0;
};

namespace {

struct RayResult {
    glm::vec4 rgba;
    std::uint64_t samples;
};

// March one ray front to back. Samples sit at t_enter + n*step; sample n stands for the segment up to the next
// sample, and the last one for what is left of the chord, so the segments add up to exactly the chord length.
template <class Voxel, Filter filter, bool shaded>
RayResult march(const CpuRaycasterData& data, const Voxel* voxels, const Ray& world_ray, const ShadingTerms& terms) {
    // Work in index space, where voxel (i,j,k) sits at (i,j,k); t keeps measuring world distance.
    const Ray index_ray{(world_ray.origin - data.origin) / data.spacing, world_ray.direction / data.spacing};
    const auto interval = intersect_box(index_ray, glm::dvec3(0.0), glm::dvec3(data.grid.dims - 1));
    if (!interval) return {glm::vec4(0.0f), 0};
    const double chord = interval->t_exit - interval->t_enter;
    if (!(chord > 0.0)) return {glm::vec4(0.0f), 0};

    const double step = data.step_world;
    // The constructor bounds chord / step by max_samples_per_ray, so the count fits an int.
    const int count = static_cast<int>(std::max(1.0, std::ceil(chord / step)));
    const double last_length = chord - static_cast<double>(count - 1) * step;
    const float last_fraction = static_cast<float>(std::clamp(last_length / step, 0.0, 1.0));

    const glm::vec3 start(index_ray.origin + index_ray.direction * interval->t_enter);
    const glm::vec3 delta(index_ray.direction * step);
    const ClassificationTable& table = *data.table;
    const float termination = data.early_termination;

    glm::vec3 colour(0.0f);
    float opacity = 0.0f;
    int n = 0;
    for (; n < count; ++n) {
        const glm::vec3 p = start + delta * static_cast<float>(n);
        float value;
        Cell cell{};
        if constexpr (filter == Filter::nearest) {
            cell.base = nearest_index(data.grid, p);
            value = static_cast<float>(voxels[cell.base]);
        } else {
            cell = locate(data.grid, p);
            value = sample_trilinear(voxels, data.grid, cell);
        }
        // A reconstruction that touches a NaN or Inf voxel is not finite: such a sample is transparent.
        if constexpr (std::is_floating_point_v<Voxel>)
            if (!std::isfinite(value)) continue;
        const glm::vec4& entry = table.lookup(value);
        float alpha = entry.a;
        if (alpha <= 0.0f) continue;
        if (n + 1 == count && last_fraction < 1.0f)
            alpha = -std::expm1(std::log1p(-alpha) * last_fraction);  // the last, shorter segment
        glm::vec3 sample_colour(entry);
        if constexpr (shaded) {
            glm::vec3 gradient;
            if constexpr (filter == Filter::nearest) gradient = data.gradients[cell.base];
            else gradient = trilinear(data.gradients.data(), data.grid, cell);
            sample_colour = shade(sample_colour, gradient, terms);
        }
        // Front-to-back compositing with associated colours (Porter & Duff 1984 "over"; thesis eq. 3.10-3.11).
        const float weight = (1.0f - opacity) * alpha;
        colour += weight * sample_colour;
        opacity += weight;
        if (opacity >= termination) {
            ++n;
            break;
        }
    }
    return {glm::vec4(colour, opacity), static_cast<std::uint64_t>(std::min(n, count))};
}

template <class Voxel, Filter filter, bool shaded>
void render_tiles(const CpuRaycasterData& data, const CameraRays& rays, const ImageSettings& settings,
                  const RenderOptions& options, Image& image, std::atomic<std::uint64_t>& ray_count,
                  std::atomic<std::uint64_t>& sample_count) {
    const Voxel* voxels = data.volume->data<Voxel>().data();
    ShadingTerms terms{};
    if (data.shading) {
        const PhongShading& phong = *data.shading;
        terms.ambient = static_cast<float>(phong.ambient);
        terms.diffuse = static_cast<float>(phong.diffuse);
        terms.specular = static_cast<float>(phong.specular);
        terms.shininess = static_cast<float>(phong.shininess);
        terms.to_viewer = glm::vec3(-rays.view_direction());
        terms.to_light = phong.headlight ? terms.to_viewer : glm::vec3(phong.light_direction);
        terms.halfway = glm::normalize(terms.to_light + terms.to_viewer + glm::vec3(0.0f, 0.0f, 1e-12f));
    }
    const glm::vec3 background(settings.background);
    const int tiles_x = (settings.width + tile_size - 1) / tile_size;
    const int tiles_y = (settings.height + tile_size - 1) / tile_size;
    const int tile_count = tiles_x * tiles_y;
    std::atomic<int> tiles_done{0};

    tbb::parallel_for(tbb::blocked_range<int>(0, tile_count, 1), [&](const tbb::blocked_range<int>& range) {
        for (int tile = range.begin(); tile != range.end(); ++tile) {
            const int x0 = (tile % tiles_x) * tile_size, y0 = (tile / tiles_x) * tile_size;
            const int x1 = std::min(x0 + tile_size, settings.width), y1 = std::min(y0 + tile_size, settings.height);
            std::uint64_t tile_rays = 0, tile_samples = 0;
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x) {
                    const RayResult result = march<Voxel, filter, shaded>(data, voxels, rays.pixel_ray(x, y), terms);
                    tile_rays += result.samples > 0 ? 1 : 0;
                    tile_samples += result.samples;
                    const float transmittance = 1.0f - result.rgba.a;
                    image.at(x, y) = glm::vec4(glm::vec3(result.rgba) + transmittance * background, result.rgba.a);
                }
            ray_count += tile_rays;
            sample_count += tile_samples;
            const int done = ++tiles_done;
            if (options.progress) options.progress(static_cast<double>(done) / tile_count);
        }
    });
}

template <class Voxel>
void dispatch_kernel(const CpuRaycasterData& data, const CameraRays& rays, const ImageSettings& settings,
                     const RenderOptions& options, Image& image, std::atomic<std::uint64_t>& ray_count,
                     std::atomic<std::uint64_t>& sample_count) {
    const bool shaded = data.shading.has_value();
    if (data.filter == Filter::nearest) {
        if (shaded) render_tiles<Voxel, Filter::nearest, true>(data, rays, settings, options, image, ray_count, sample_count);
        else render_tiles<Voxel, Filter::nearest, false>(data, rays, settings, options, image, ray_count, sample_count);
    } else {
        if (shaded) render_tiles<Voxel, Filter::trilinear, true>(data, rays, settings, options, image, ray_count, sample_count);
        else render_tiles<Voxel, Filter::trilinear, false>(data, rays, settings, options, image, ray_count, sample_count);
    }
}

} // namespace

CpuRaycaster::CpuRaycaster(const Scene& scene) : data_(std::make_unique<CpuRaycasterData>()) {
    const auto start = Clock::now();
    if (!scene.volume) throw Error("cpu renderer: the scene's volume is not loaded");
    if (scene.classification != Classification::post)
        throw Error("cpu renderer: classification '" + std::string(to_string(scene.classification)) +
                    "' is not supported");
    CpuRaycasterData& data = *data_;
    data.volume = scene.volume;
    data.grid = make_grid(scene.volume->dims());
    data.spacing = scene.volume->spacing();
    data.origin = scene.volume->origin();
    data.shading = scene.shading;
    data.filter = scene.filter;
    data.early_termination = static_cast<float>(scene.sampling.early_termination);
    const double smallest_spacing = std::min({data.spacing.x, data.spacing.y, data.spacing.z});
    data.step_world = scene.sampling.step * smallest_spacing;
    if (!(data.step_world > 0.0) || !std::isfinite(data.step_world))
        throw Error("sampling.step: gives a world step of " + std::to_string(data.step_world) + ", not positive");
    // A bound on the work per ray, so that an absurdly small step is an error rather than a render that never ends.
    const glm::dvec3 extent = scene.volume->bounds_max() - scene.volume->bounds_min();
    constexpr double max_samples_per_ray = 1e8;  // also keeps the per-ray sample count within an int
    if (glm::length(extent) / data.step_world > max_samples_per_ray)
        throw Error("sampling.step: " + std::to_string(scene.sampling.step) + " voxels would take more than 1e8 "
                    "samples per ray through this volume");

    const VolumeStatistics stats = scene.volume->statistics();
    const bool integer_data = scene.volume->type() != ScalarType::float32;
    data.table.emplace(scene.transfer_function, stats.min, stats.max, data.step_world,
                       ClassificationTable::recommended_entries(stats.min, stats.max, integer_data));
    if (data.shading) data.gradients = compute_gradients(*scene.volume, scene.gradient);
    data.setup_seconds = seconds_since(start);
}

CpuRaycaster::~CpuRaycaster() = default;
CpuRaycaster::CpuRaycaster(CpuRaycaster&&) noexcept = default;
CpuRaycaster& CpuRaycaster::operator=(CpuRaycaster&&) noexcept = default;

double CpuRaycaster::setup_seconds() const { return data_->setup_seconds; }

Image CpuRaycaster::render(const Camera& camera, const ImageSettings& settings, const RenderOptions& options,
                           RenderStats* stats) const {
    const CameraRays rays(camera, settings.width, settings.height);
    Image image(settings.width, settings.height);
    std::atomic<std::uint64_t> ray_count{0}, sample_count{0};
    const int threads = options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
    const auto start = Clock::now();
    tbb::task_arena arena(threads);
    arena.execute([&] {
        switch (data_->volume->type()) {
        case ScalarType::uint8:
            dispatch_kernel<std::uint8_t>(*data_, rays, settings, options, image, ray_count, sample_count);
            break;
        case ScalarType::uint16:
            dispatch_kernel<std::uint16_t>(*data_, rays, settings, options, image, ray_count, sample_count);
            break;
        case ScalarType::int16:
            dispatch_kernel<std::int16_t>(*data_, rays, settings, options, image, ray_count, sample_count);
            break;
        case ScalarType::float32:
            dispatch_kernel<float>(*data_, rays, settings, options, image, ray_count, sample_count);
            break;
        }
    });
    if (stats) {
        stats->seconds = seconds_since(start);
        stats->setup_seconds = data_->setup_seconds;
        stats->rays = ray_count;
        stats->samples = sample_count;
        stats->threads = threads;
    }
    return image;
}

Image render_cpu(const Scene& scene, const RenderOptions& options, RenderStats* stats) {
    const CpuRaycaster raycaster(scene);
    return raycaster.render(resolve_camera(scene), scene.image, options, stats);
}

} // namespace volren
