#pragma once
// Internal: the light-transmittance volume behind shadows (thesis eq. 3.7).
//
// Each cell holds the transmittance exp(-integral of extinction) from its position to where a ray towards a
// directional light leaves the volume. It is built by one sweep through the volume, slice by slice away from the
// light along the axis the light direction is most aligned with (Behrens & Ratering 1998, "Adding shadows to a
// texture-based volume renderer"): a cell's transmittance is that of the point one slice nearer the light,
// bilinearly interpolated in the previous slice, times the slab between them. The cost is one pass over the cells,
// never a ray per sample.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <vector>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include "parallel.h"
#include "reconstruction.h"

namespace volren::cpu {

class LightVolume {
public:
    LightVolume() = default;
    /// grid: the volume's voxel grid; spacing: world size of a voxel; to_light: unit world vector towards the light;
    /// stride: at most this many voxels per light cell along each axis (1, 2 or 4); extinction(n): extinction
    /// coefficient (per world unit, finite, >= 0) at voxel n. The cells are spaced evenly from face to face
    /// (light_cell_spacing), each reading the voxels nearest to it across the sweep and their tent-weighted
    /// mean along it.
    /// Extinction is a callable float(std::size_t voxel) (a template so that the sweep's per-cell call inlines).
    template <class Extinction>
    LightVolume(const SampleGrid& grid, glm::dvec3 spacing, glm::dvec3 to_light, int stride,
                const Extinction& extinction);

    /// Trilinearly interpolated transmittance towards the light at index-space position p (inside the volume).
    float transmittance(const glm::vec3& p) const {
        // The cells are stored slice by slice along the sweep (see layout_), so that the sweep writes them in order.
        const glm::vec3 scaled = p * inverse_cell_spacing_;
        const glm::vec3 in_layout(scaled[layout_[0]], scaled[layout_[1]], scaled[layout_[2]]);
        const glm::vec3 q = glm::clamp(in_layout, glm::vec3(0.0f), max_position_);
        const glm::ivec3 base = glm::min(glm::ivec3(q), max_base_);
        const glm::vec3 f = q - glm::vec3(base);
        const std::size_t n = static_cast<std::size_t>(base.x) + row_ * base.y + slice_ * base.z;
        auto lerp = [](float a, float b, float t) { return a + (b - a) * t; };
        const float* t = cells_.data();
        const float c00 = lerp(t[n], t[n + step_.x], f.x);
        const float c10 = lerp(t[n + step_.y], t[n + step_.y + step_.x], f.x);
        const float c01 = lerp(t[n + step_.z], t[n + step_.z + step_.x], f.x);
        const float c11 = lerp(t[n + step_.z + step_.y], t[n + step_.z + step_.y + step_.x], f.x);
        return lerp(lerp(c00, c10, f.y), lerp(c01, c11, f.y), f.z);
    }

    bool empty() const { return cells_.empty(); }
    std::size_t bytes() const { return cells_.size() * sizeof(float); }
    /// Peak bytes while building: the cells plus two slices of extinction.
    std::size_t build_bytes() const { return build_bytes_; }

private:
    /// The sweep geometry, once per light direction.
    struct Sweep {
        int axis, u_axis, v_axis;
        double du, dv;
        float step_world;
        int towards_light;
        glm::dvec3 cell_spacing;  ///< voxels between cells (light_cell_spacing)
    };
    Sweep prepare(const SampleGrid& grid, glm::dvec3 spacing, glm::dvec3 to_light, int stride);
    /// Fills slice s from slice s_previous (one slice nearer the light) given both slices' extinction.
    void propagate(const Sweep& sweep, int s, int s_previous, const std::vector<float>& current,
                   const std::vector<float>& previous);
    std::size_t cell_index(int s, int u, int v) const {
        return static_cast<std::size_t>(u) + row_ * static_cast<std::size_t>(v) + slice_ * static_cast<std::size_t>(s);
    }

    std::vector<float> cells_;
    glm::ivec3 dims_{0};          ///< cells per volume axis (x, y, z)
    glm::ivec3 layout_{0, 1, 2};  ///< the volume axes of the storage's fastest, middle and slowest (sweep) axes
    glm::ivec3 max_base_{0};
    glm::vec3 max_position_{0.0f};
    glm::vec3 inverse_cell_spacing_{1.0f};  ///< light cells per voxel along each axis
    glm::ivec3 step_{0};                    ///< offsets to the +x, +y, +z neighbours (0 on a one-cell axis)
    std::size_t row_ = 0, slice_ = 0;
    std::size_t build_bytes_ = 0;
};

/// Cells of a light volume over grid_dims with at most `stride` voxels between cells along each axis.
glm::ivec3 light_volume_dims(glm::ivec3 grid_dims, int stride);
/// The voxels between neighbouring light cells along each axis: (dims - 1) / (cells - 1), at most stride, so that
/// the first and the last cell sit on the volume's faces and every cell interval is the same length. (Cells on
/// every stride-th voxel with the last clamped to the far face made the last interval shorter than the sweep and
/// the look-up took it to be, which over-darkened every shadow; issue 14.) 1 on a one-voxel axis.
glm::dvec3 light_cell_spacing(glm::ivec3 grid_dims, int stride);

template <class Extinction>
LightVolume::LightVolume(const SampleGrid& grid, glm::dvec3 spacing, glm::dvec3 to_light, int stride,
                         const Extinction& extinction) {
    const Sweep sweep = prepare(grid, spacing, to_light, stride);
    const glm::dvec3& cell_spacing = sweep.cell_spacing;
    const int slices = dims_[sweep.axis], nu = dims_[sweep.u_axis], nv = dims_[sweep.v_axis];
    // Two slices of extinction: the one being filled and the one nearer the light.
    std::vector<float> previous(static_cast<std::size_t>(nu) * nv), current(previous.size());
    build_bytes_ = bytes() + 2 * previous.size() * sizeof(float);
    // Along the sweep a cell's extinction is the tent-weighted mean of the voxels within one cell spacing (the
    // hat of the trapezoidal rule between the cells, whose hats sum to 1): the sweep's optical depth through a
    // structure is then the voxels' own, whatever the stride. Reading only the nearest voxel counted a 5-voxel slab
    // as 2 cells, 7.75 voxels of depth, at low quality (tests/cpu/shadows_reference_test.cpp). At stride 1 the tent
    // holds the voxel alone. Across the sweep the nearest voxel is read: errors there move a shadow's edge, not its
    // depth.
    const double along = cell_spacing[sweep.axis];
    const int sweep_voxels = grid.dims[sweep.axis];
    auto fill_extinction = [&](int s, std::vector<float>& out) {
        const double centre = s * along;
        const int first = std::max(static_cast<int>(std::floor(centre - along)) + 1, 0);
        const int last = std::min(static_cast<int>(std::ceil(centre + along)) - 1, sweep_voxels - 1);
        detail::parallel_for(0, nv, 8, [&](int v0, int v1) {
            glm::ivec3 cell;
            cell[sweep.axis] = s;
            for (int v = v0; v < v1; ++v) {
                cell[sweep.v_axis] = v;
                for (int u = 0; u < nu; ++u) {
                    cell[sweep.u_axis] = u;
                    glm::ivec3 voxel = glm::min(glm::ivec3(glm::round(glm::dvec3(cell) * cell_spacing)), grid.dims - 1);
                    float sum = 0.0f, weights = 0.0f;
                    for (int n = first; n <= last; ++n) {
                        voxel[sweep.axis] = n;
                        const float weight = static_cast<float>(1.0 - std::abs(n - centre) / along);
                        sum += weight * extinction(grid.index(voxel.x, voxel.y, voxel.z));
                        weights += weight;
                    }
                    out[static_cast<std::size_t>(v) * nu + u] = sum / weights;
                }
            }
        });
    };
    // The first slice faces the light: transmittance 1 (already set).
    int s = sweep.towards_light > 0 ? slices - 1 : 0;
    fill_extinction(s, previous);
    for (int n = 1; n < slices; ++n) {
        const int s_previous = s;
        s -= sweep.towards_light;
        fill_extinction(s, current);
        propagate(sweep, s, s_previous, current, previous);
        std::swap(previous, current);
    }
}

}  // namespace volren::cpu
