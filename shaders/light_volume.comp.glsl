// glray's light volume (thesis eq. 3.7): the transmittance from each light cell towards a directional light, swept
// one slice per dispatch away from the light along the axis the light is most aligned with, exactly as the CPU's
// LightVolume (src/cpu/light_volume.{h,cpp}; Behrens & Ratering 1998): a cell's transmittance is the previous
// slice's, bilinear at the point one slice nearer the light, times exp(-(own + previous) / 2 * step) (trapezoidal
// rule); a path leaving through a side face first crosses only the part inside. Cells are stored in volume axis
// order, spaced evenly from face to face (cell_spacing voxels apart, the CPU's light_cell_spacing), each reading
// the voxels nearest to it across the sweep and their tent-weighted mean along it. The first slice is cleared to
// 1 beforehand.
//   CLASSIFY_2D  extinction from the 2D unit-distance table over (value, gradient magnitude); otherwise the 1D one
//   GRADIENT_OPACITY  the 1D table's opacity modulated by the voxel's gradient-opacity factor (opacity_over), as
//                the CPU's base_classification
layout(local_size_x = 8, local_size_y = 8) in;

uniform sampler3D value_texture;
uniform sampler3D gradient_texture;
uniform samplerBuffer base_table;  // the transfer function's entries for one opacity unit distance
uniform vec3 value_index;          // minimum, scale, last entry (table_index.glsl)
uniform vec3 gradient_index;
uniform int value_entries;
#if GRADIENT_OPACITY
uniform samplerBuffer gradient_opacity_table;  // GradientOpacityTable entries
uniform vec3 gradient_opacity_index;
#endif
uniform float inverse_unit;        // 1 / opacity_unit_distance
uniform vec3 cell_spacing;          // voxels between neighbouring cells along each axis
uniform ivec3 axes;                // the sweep axis, then the slice's u and v axes
uniform int slice, previous_slice;
uniform vec2 offset;               // (du, dv): one slice towards the light, in cells
uniform float step_world;          // the world length of that step
layout(r32f, binding = 0) uniform image3D light;


// -log1p(-a) (the CPU's), by its series below 0.01 where 1 - a rounds in float.
float optical_depth(float a) { return a < 0.01 ? a * (1.0 + a * (0.5 + a * (1.0 / 3.0))) : -log(1.0 - a); }

ivec3 cell_at(int s, int u, int v) {
    ivec3 cell;
    cell[axes.x] = s;
    cell[axes.y] = u;
    cell[axes.z] = v;
    return cell;
}

// Sigma = -ln(1 - alpha) / unit (Max 1995) of a voxel; an opaque voxel capped so that its depth stays finite;
// NaN and Inf voxels transparent; voxels outside the scene's cut too.
float voxel_extinction(ivec3 voxel) {
    if (!inside_cut(vec3(voxel))) return 0.0;  // cut away (cut.glsl): it casts no shadow, as on the CPU
    float value = texelFetch(value_texture, voxel, 0).r;
    if (isnan(value) || isinf(value)) return 0.0;
#if CLASSIFY_2D
    float magnitude = length(texelFetch(gradient_texture, voxel, 0).rgb);
    float alpha = texelFetch(base_table, table_entry(magnitude, gradient_index) * value_entries +
                                             table_entry(value, value_index)).a;
#else
    float alpha = texelFetch(base_table, table_entry(value, value_index)).a;
#endif
#if GRADIENT_OPACITY
    float factor = texelFetch(gradient_opacity_table,
                              table_entry(length(texelFetch(gradient_texture, voxel, 0).rgb), gradient_opacity_index)).r;
    alpha = opacity_over(alpha, factor);
#endif
    return optical_depth(min(alpha, 1.0 - 1e-6)) * inverse_unit;
}

// A cell's extinction: the voxel nearest to it across the sweep, the tent-weighted mean of the voxels within one
// cell spacing along it (the CPU's LightVolume: the sweep's optical depth is then the voxels' own at any stride).
float extinction(ivec3 cell) {
    ivec3 size = textureSize(value_texture, 0);
    ivec3 voxel = min(ivec3(round(vec3(cell) * cell_spacing)), size - 1);
    float along = cell_spacing[axes.x], centre = float(cell[axes.x]) * along;
    int first = max(int(floor(centre - along)) + 1, 0), last = min(int(ceil(centre + along)) - 1, size[axes.x] - 1);
    float sum = 0.0, weights = 0.0;
    for (int n = first; n <= last; ++n) {
        voxel[axes.x] = n;
        float weight = 1.0 - abs(float(n) - centre) / along;
        sum += weight * voxel_extinction(voxel);
        weights += weight;
    }
    return sum / weights;
}

void main() {
    ivec3 size = imageSize(light);
    int nu = size[axes.y], nv = size[axes.z];
    int u = int(gl_GlobalInvocationID.x), v = int(gl_GlobalInvocationID.y);
    if (u >= nu || v >= nv) return;
    float own = extinction(cell_at(slice, u, v));
    float pu = float(u) + offset.x, pv = float(v) + offset.y;
    float transmittance;
    if (!(pu >= 0.0 && pv >= 0.0 && pu <= float(nu - 1) && pv <= float(nv - 1))) {
        float t = 1.0;
        if (pu < 0.0) t = min(t, float(u) / -offset.x);
        if (pu > float(nu - 1)) t = min(t, float(nu - 1 - u) / offset.x);
        if (pv < 0.0) t = min(t, float(v) / -offset.y);
        if (pv > float(nv - 1)) t = min(t, float(nv - 1 - v) / offset.y);
        transmittance = exp(-own * t * step_world);
    } else {
        int u0 = min(int(pu), max(nu - 2, 0)), v0 = min(int(pv), max(nv - 2, 0));
        float fu = pu - float(u0), fv = pv - float(v0);
        int u1 = min(u0 + 1, nu - 1), v1 = min(v0 + 1, nv - 1);
        float t00 = imageLoad(light, cell_at(previous_slice, u0, v0)).r;
        float t10 = imageLoad(light, cell_at(previous_slice, u1, v0)).r;
        float t01 = imageLoad(light, cell_at(previous_slice, u0, v1)).r;
        float t11 = imageLoad(light, cell_at(previous_slice, u1, v1)).r;
        float e00 = extinction(cell_at(previous_slice, u0, v0)), e10 = extinction(cell_at(previous_slice, u1, v0));
        float e01 = extinction(cell_at(previous_slice, u0, v1)), e11 = extinction(cell_at(previous_slice, u1, v1));
        float light_a = t00 + (t10 - t00) * fu, light_b = t01 + (t11 - t01) * fu;
        float extinction_a = e00 + (e10 - e00) * fu, extinction_b = e01 + (e11 - e01) * fu;
        float light_in = light_a + (light_b - light_a) * fv;
        float extinction_in = extinction_a + (extinction_b - extinction_a) * fv;
        transmittance = light_in * exp(-0.5 * (own + extinction_in) * step_world);
    }
    imageStore(light, cell_at(slice, u, v), vec4(transmittance));
}
