#include "light_volume.h"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "parallel.h"

namespace volren::cpu {

glm::ivec3 light_volume_dims(glm::ivec3 grid_dims, int stride) {
    glm::ivec3 dims;
    for (int axis = 0; axis < 3; ++axis) dims[axis] = (grid_dims[axis] - 1 + stride - 1) / stride + 1;
    return dims;
}

LightVolume::LightVolume(const SampleGrid& grid, glm::dvec3 spacing, glm::dvec3 to_light, int stride,
                         const std::function<float(std::size_t voxel)>& extinction) {
    dims_ = light_volume_dims(grid.dims, stride);
    max_base_ = glm::max(dims_ - 2, glm::ivec3(0));
    max_position_ = glm::vec3(dims_ - 1);
    inverse_stride_ = glm::vec3(1.0f / static_cast<float>(stride));
    row_ = static_cast<std::size_t>(dims_.x);
    slice_ = row_ * static_cast<std::size_t>(dims_.y);
    step_ = {dims_.x > 1 ? 1 : 0, dims_.y > 1 ? static_cast<int>(row_) : 0, dims_.z > 1 ? static_cast<int>(slice_) : 0};
    cells_.assign(slice_ * static_cast<std::size_t>(dims_.z), 1.0f);

    // The light direction in light-cell units; the sweep runs along its largest component.
    const glm::dvec3 cell_size = spacing * static_cast<double>(stride);
    const glm::dvec3 direction = to_light / cell_size;
    int axis = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(direction[a]) > std::abs(direction[axis])) axis = a;
    const int u_axis = (axis + 1) % 3, v_axis = (axis + 2) % 3;
    // One slice towards the light: offset (du, dv) within the slice, and the world length of that step.
    const glm::dvec3 one_slice = direction / std::abs(direction[axis]);
    const double du = one_slice[u_axis], dv = one_slice[v_axis];
    const float step_world = static_cast<float>(glm::length(one_slice * cell_size));
    const int towards_light = direction[axis] > 0.0 ? 1 : -1;
    const int slices = dims_[axis], nu = dims_[u_axis], nv = dims_[v_axis];
    const std::size_t strides[3] = {1, row_, slice_};

    auto cell_index = [&](int s, int u, int v) {
        return strides[axis] * static_cast<std::size_t>(s) + strides[u_axis] * static_cast<std::size_t>(u) +
               strides[v_axis] * static_cast<std::size_t>(v);
    };
    auto voxel_of = [&](int s, int u, int v) {
        glm::ivec3 cell;
        cell[axis] = s;
        cell[u_axis] = u;
        cell[v_axis] = v;
        const glm::ivec3 voxel = glm::min(cell * stride, grid.dims - 1);
        return grid.index(voxel.x, voxel.y, voxel.z);
    };
    // Two slices of extinction: the one being filled and the one nearer the light.
    std::vector<float> previous(static_cast<std::size_t>(nu) * nv), current(previous.size());
    build_bytes_ = bytes() + 2 * previous.size() * sizeof(float);
    auto fill_extinction = [&](int s, std::vector<float>& out) {
        detail::parallel_for(0, nv, 8, [&](int v0, int v1) {
            for (int v = v0; v < v1; ++v)
                for (int u = 0; u < nu; ++u) out[static_cast<std::size_t>(v) * nu + u] = extinction(voxel_of(s, u, v));
        });
    };
    // The first slice faces the light: transmittance 1 (already set).
    int s = towards_light > 0 ? slices - 1 : 0;
    fill_extinction(s, previous);
    for (int n = 1; n < slices; ++n) {
        const int s_previous = s;
        s -= towards_light;
        fill_extinction(s, current);
        detail::parallel_for(0, nv, 8, [&](int v0, int v1) {
            for (int v = v0; v < v1; ++v)
                for (int u = 0; u < nu; ++u) {
                    const double pu = u + du, pv = v + dv;
                    const float own = current[static_cast<std::size_t>(v) * nu + u];
                    if (!(pu >= 0.0 && pv >= 0.0 && pu <= nu - 1 && pv <= nv - 1)) {
                        // The path to the light leaves through a side face before the previous slice: the light
                        // enters unattenuated there and crosses only the fraction t of the step inside.
                        double t = 1.0;
                        if (pu < 0.0) t = std::min(t, u / -du);
                        if (pu > nu - 1) t = std::min(t, (nu - 1 - u) / du);
                        if (pv < 0.0) t = std::min(t, v / -dv);
                        if (pv > nv - 1) t = std::min(t, (nv - 1 - v) / dv);
                        cells_[cell_index(s, u, v)] = std::exp(-own * static_cast<float>(t) * step_world);
                        continue;
                    }
                    // Bilinear in the previous slice.
                    const int u0 = std::min(static_cast<int>(pu), std::max(nu - 2, 0));
                    const int v0b = std::min(static_cast<int>(pv), std::max(nv - 2, 0));
                    const float fu = static_cast<float>(pu - u0), fv = static_cast<float>(pv - v0b);
                    const int u1 = std::min(u0 + 1, nu - 1), v1b = std::min(v0b + 1, nv - 1);
                    auto bilinear = [&](auto at) {
                        const float a = at(u0, v0b) + (at(u1, v0b) - at(u0, v0b)) * fu;
                        const float b = at(u0, v1b) + (at(u1, v1b) - at(u0, v1b)) * fu;
                        return a + (b - a) * fv;
                    };
                    const float light_in = bilinear([&](int a, int b) { return cells_[cell_index(s_previous, a, b)]; });
                    const float extinction_in = bilinear(
                        [&](int a, int b) { return previous[static_cast<std::size_t>(b) * nu + a]; });
                    // Trapezoidal rule for the optical depth of the slab between the two slices.
                    cells_[cell_index(s, u, v)] = light_in * std::exp(-0.5f * (own + extinction_in) * step_world);
                }
        });
        std::swap(previous, current);
    }
}

} // namespace volren::cpu
