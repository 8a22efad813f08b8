#include "light_volume.h"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

namespace volren::cpu {

glm::ivec3 light_volume_dims(glm::ivec3 grid_dims, int stride) {
    glm::ivec3 dims;
    for (int axis = 0; axis < 3; ++axis)
        dims[axis] = (grid_dims[axis] - 1 + stride - 1) / stride + 1;
    return dims;
}

glm::dvec3 light_cell_spacing(glm::ivec3 grid_dims, int stride) {
    const glm::ivec3 cells = light_volume_dims(grid_dims, stride);
    glm::dvec3 spacing(1.0);
    for (int axis = 0; axis < 3; ++axis)
        if (cells[axis] > 1) spacing[axis] = static_cast<double>(grid_dims[axis] - 1) / (cells[axis] - 1);
    return spacing;
}

LightVolume::Sweep LightVolume::prepare(const SampleGrid& grid, glm::dvec3 spacing, glm::dvec3 to_light, int stride) {
    dims_ = light_volume_dims(grid.dims, stride);
    Sweep sweep{};
    sweep.cell_spacing = light_cell_spacing(grid.dims, stride);
    const glm::dvec3& cell_spacing = sweep.cell_spacing;
    inverse_cell_spacing_ = glm::vec3(1.0 / cell_spacing);

    // The light direction in light-cell units; the sweep runs along its largest component.
    const glm::dvec3 cell_size = spacing * cell_spacing;
    const glm::dvec3 direction = to_light / cell_size;
    sweep.axis = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(direction[a]) > std::abs(direction[sweep.axis])) sweep.axis = a;
    sweep.u_axis = (sweep.axis + 1) % 3;
    sweep.v_axis = (sweep.axis + 2) % 3;
    // One slice towards the light: offset (du, dv) within the slice, and the world length of that step.
    const glm::dvec3 one_slice = direction / std::abs(direction[sweep.axis]);
    sweep.du = one_slice[sweep.u_axis];
    sweep.dv = one_slice[sweep.v_axis];
    sweep.step_world = static_cast<float>(glm::length(one_slice * cell_size));
    sweep.towards_light = direction[sweep.axis] > 0.0 ? 1 : -1;

    // Storage in sweep order: u fastest, then v, then the slices.
    layout_ = {sweep.u_axis, sweep.v_axis, sweep.axis};
    const glm::ivec3 layout_dims(dims_[sweep.u_axis], dims_[sweep.v_axis], dims_[sweep.axis]);
    max_base_ = glm::max(layout_dims - 2, glm::ivec3(0));
    max_position_ = glm::vec3(layout_dims - 1);
    row_ = static_cast<std::size_t>(layout_dims.x);
    slice_ = row_ * static_cast<std::size_t>(layout_dims.y);
    step_ = {layout_dims.x > 1 ? 1 : 0, layout_dims.y > 1 ? static_cast<int>(row_) : 0,
             layout_dims.z > 1 ? static_cast<int>(slice_) : 0};
    cells_.assign(slice_ * static_cast<std::size_t>(layout_dims.z), 1.0f);
    return sweep;
}

void LightVolume::propagate(const Sweep& sweep, int s, int s_previous, const std::vector<float>& current,
                            const std::vector<float>& previous) {
    const int nu = dims_[sweep.u_axis], nv = dims_[sweep.v_axis];
    const double du = sweep.du, dv = sweep.dv;
    const float step_world = sweep.step_world;
    detail::parallel_for(0, nv, 8, [&](int v_first, int v_end) {
        for (int v = v_first; v < v_end; ++v)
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
                const int v0 = std::min(static_cast<int>(pv), std::max(nv - 2, 0));
                const float fu = static_cast<float>(pu - u0), fv = static_cast<float>(pv - v0);
                const int u1 = std::min(u0 + 1, nu - 1), v1 = std::min(v0 + 1, nv - 1);
                auto bilinear = [&](auto at) {
                    const float a = at(u0, v0) + (at(u1, v0) - at(u0, v0)) * fu;
                    const float b = at(u0, v1) + (at(u1, v1) - at(u0, v1)) * fu;
                    return a + (b - a) * fv;
                };
                const float light_in = bilinear([&](int a, int b) { return cells_[cell_index(s_previous, a, b)]; });
                const float extinction_in =
                    bilinear([&](int a, int b) { return previous[static_cast<std::size_t>(b) * nu + a]; });
                // Trapezoidal rule for the optical depth of the slab between the two slices.
                cells_[cell_index(s, u, v)] = light_in * std::exp(-0.5f * (own + extinction_in) * step_world);
            }
    });
}

}  // namespace volren::cpu
