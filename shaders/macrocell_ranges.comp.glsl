// glray: the min-max macrocell grid (Levoy 1990's empty-space skipping, one level, as src/cpu/macrocells.h builds
// it): per cell of cell_size^3 voxels, the range of every voxel a reconstruction filter can read from a sample
// inside the cell, widened by one voxel more on every side (float rounding of a sample position), and the largest
// gradient magnitude there when a 2D function classifies. Run once per volume.
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

uniform sampler3D value_texture;
uniform sampler3D gradient_texture;
uniform int cell_size;
uniform int filter_behind;  // voxels before the lower corner a filter reads (0, or 1 for cubic), plus 1 of margin
uniform int filter_reach;   // voxels beyond it (1, or 2 for cubic), plus 1 of margin
uniform bool track_gradient;
layout(rgba32f, binding = 0) uniform writeonly image3D ranges;  // value min, value max, gradient max, unused

void main() {
    ivec3 cell = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(cell, imageSize(ranges)))) return;
    ivec3 dims = textureSize(value_texture, 0);
    ivec3 lo = max(cell * cell_size - filter_behind, ivec3(0));
    ivec3 hi = min(cell * cell_size + (cell_size - 1) + filter_reach, dims - 1);
    float value_min = 3.4e38, value_max = -3.4e38, gradient_max = 0.0;
    for (int k = lo.z; k <= hi.z; ++k)
        for (int j = lo.y; j <= hi.y; ++j)
            for (int i = lo.x; i <= hi.x; ++i) {
                float v = texelFetch(value_texture, ivec3(i, j, k), 0).r;
                // NaN/Inf voxels are ignored: a sample touching them is transparent anyway.
                if (!isnan(v) && !isinf(v)) {
                    value_min = min(value_min, v);
                    value_max = max(value_max, v);
                }
                if (track_gradient) gradient_max = max(gradient_max, length(texelFetch(gradient_texture, ivec3(i, j, k), 0).rgb));
            }
    if (!(value_min <= value_max)) value_min = value_max = 0.0;
    imageStore(ranges, cell, vec4(value_min, value_max, gradient_max, 0.0));
}
