// glray: marks each macrocell empty when the current classification table gives zero opacity to every entry a
// value (and gradient magnitude) in the cell's range can map to, one entry more on every side (the CPU tables'
// transparent_over). Run whenever the transfer function changes. Variants: CLASSIFY_2D, PREINTEGRATED, ISOSURFACE
// (the isosurface blend: empty when the range holds none of iso_values, as the CPU classifies its cells).
// Writes 255 for an empty cell, 0 otherwise: the start of the distance map (macrocell_distance.comp.glsl).
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

layout(rgba32f, binding = 0) uniform readonly image3D ranges;
layout(r8ui, binding = 1) uniform writeonly uimage3D cell_empty;
// 1D: opaque_count[n] = entries before n with non-zero opacity (n = 0 .. entries).
// 2D: the summed-area table of (opacity > 0), (value_entries + 1) x (gradient_entries + 1).
uniform usamplerBuffer opaque_count;
uniform samplerBuffer preintegration;  // front fastest
uniform vec3 value_index;     // minimum, scale, last entry
uniform vec3 gradient_index;  // 0, scale, last entry
uniform int value_entries;
#if ISOSURFACE
uniform int iso_count;
uniform float iso_values[16];
#endif


void main() {
    ivec3 cell = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(cell, imageSize(ranges)))) return;
    vec4 range = imageLoad(ranges, cell);
    int first = max(table_entry(range.x, value_index) - 1, 0);
    int last = min(table_entry(range.y, value_index) + 1, int(value_index.z));
    bool empty;
#if ISOSURFACE
    // Every reconstruction within the cell lies in its range: a segment with both ends in such cells (adjacent
    // ones' ranges overlap) has both on one side of each value, so it brackets no crossing.
    empty = true;
    for (int v = 0; v < iso_count; ++v)
        if (iso_values[v] >= range.x && iso_values[v] <= range.y) empty = false;
#elif PREINTEGRATED
    // Entry (first, last) integrates the function over the whole ramp between them: zero opacity there means zero
    // extinction over [first, last], so every segment with both ends in the range contributes nothing.
    int n = value_entries;
    empty = !(texelFetch(preintegration, last * n + first).a > 0.0) && !(texelFetch(preintegration, first * n + last).a > 0.0);
#elif CLASSIFY_2D
    int g_last = min(table_entry(range.z, gradient_index) + 1, int(gradient_index.z));
    int stride = value_entries + 1;
    uint count = texelFetch(opaque_count, (g_last + 1) * stride + last + 1).r - texelFetch(opaque_count, last + 1).r -
                 texelFetch(opaque_count, (g_last + 1) * stride + first).r + texelFetch(opaque_count, first).r;
    empty = count == 0u;
#else
    empty = texelFetch(opaque_count, last + 1).r == texelFetch(opaque_count, first).r;
#endif
    imageStore(cell_empty, cell, uvec4(empty ? 255u : 0u));
}
