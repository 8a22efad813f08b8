// glray: single-pass raycasting in the fragment shader (Krüger & Westermann 2003; Röttger et al. 2003), one ray per
// pixel through a full-screen triangle, with the CPU raycaster's lattice, classification, shading and compositing
// (src/cpu/raycaster.cpp), so that the two agree to float rounding and texture filtering. Variants by #define:
//   FILTER          0 nearest, 1 trilinear (hardware), 2 tricubic B-spline from 8 trilinear fetches
//                   (Sigg & Hadwiger 2005, GPU Gems 2 ch. 20)
//   CLASSIFY_2D     table over (value, gradient magnitude); otherwise a 1D table over the value
//   GRADIENT_OPACITY the 1D table's opacity modulated by a factor of the gradient magnitude, opacity_over(alpha,
//                   factor) (include/volren/core/gradient_opacity.h)
//   PREINTEGRATED   segments classified by (front, back) value (Engel, Kraus & Ertl 2001)
//   SHADING         Blinn-Phong with the gradient texture
//   BLEND_MODE      VTK's blend modes (src/cpu/raycaster.cpp has each one's reference): 1 maximum, 2 minimum
//                   intensity (the extremum of the point samples, classified once), 3 average intensity
//                   (trapezoidal per segment within average_range, classified once), 4 additive (the trapezoidal
//                   integral of normalised value x unit-distance opacity per opacity_unit), 5 isosurface (each
//                   iso_values entry's first crossing, bisected between bracketing samples, shaded, "over")
//   SHADOWS         thesis eq. 3.7: the light reaching a sample is the light volume's transmittance (swept by
//                   light_volume.comp.glsl as the CPU sweeps it): diffuse and specular scaled, ambient not;
//                   unshaded, the colour
layout(location = 0) out vec4 fragment;

uniform sampler3D value_texture;
uniform sampler3D gradient_texture;
uniform samplerBuffer table_1d;        // ClassificationTable entries
uniform samplerBuffer table_2d;        // ClassificationTable2D entries, value fastest
#if GRADIENT_OPACITY
uniform samplerBuffer gradient_opacity_table;  // GradientOpacityTable entries
uniform vec3 gradient_opacity_index;           // 0, scale, last entry along the gradient magnitude
#endif
uniform usampler3D cell_radius;        // 0: the macrocell is not empty; r: empty, and so is every cell within r - 1
#if SHADOWS
uniform sampler3D light_volume;        // transmittance towards the light, one cell every 1 / inverse_cell_spacing voxels
uniform vec3 inverse_cell_spacing;
#endif

// Table indexing, as the CPU tables compute it: entry = clamp((value - minimum) * scale + 0.5, 0, last).
uniform vec3 value_index;     // minimum, scale, last entry
uniform vec3 gradient_index;  // 2D table: 0, scale, last entry along the gradient magnitude
uniform int value_entries;    // 2D table row length

// The ray of pixel (i, j), j from the top, as CameraRays gives it; world units relative to the volume's origin.
uniform ivec2 image_size;
uniform bool perspective;
uniform vec3 eye;
uniform vec3 forward;
uniform vec3 right;   // world length of the image width
uniform vec3 down;    // world length of the image height
uniform vec3 spacing;
uniform float step_world;
uniform float termination;  // early ray termination threshold (2 when off)
uniform bool jitter;
uniform vec3 background;
uniform int cell_size;
// Empty-space skipping over the macrocells the table makes transparent. A uniform, not a variant, so that the
// image with and without it comes from the same instructions: bit-identical (skipped samples are transparent).
uniform bool skipping;
#if BLEND_MODE
uniform vec2 average_range;    // 3: the values averaged
uniform float opacity_unit;    // 4: the transfer function's opacity unit distance, world units
uniform int iso_count;         // 5: the values, at most 16
uniform float iso_values[16];
#endif

// Per image row: samples (low, high word), skipped (low, high), rays that entered, rays terminated early.
layout(std430, binding = 0) buffer Counters { uint counters[]; };

ivec3 dims;
vec3 inverse_dims;

// ---- Reconstruction, at index-space position p (voxel centres at integers) ----
#if FILTER == 2
// Sigg & Hadwiger 2005: the cubic B-spline's four weights per axis folded into two linear fetches, at positions
// h0 (between voxels lower - 1 and lower) and h1 (between lower + 1 and lower + 2) with weights g0 and g1.
struct CubicFetch {
    vec3 h0, h1, g0;
};
CubicFetch cubic_fetch(vec3 p) {
    vec3 lower = floor(p);
    vec3 t = p - lower;
    vec3 t2 = t * t, t3 = t2 * t;
    // Uniform cubic B-spline weights for offsets -1, 0, 1, 2 (src/cpu/reconstruction.h, bspline_kernel).
    vec3 w0 = (-t3 + 3.0 * t2 - 3.0 * t + 1.0) / 6.0;
    vec3 w1 = (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0;
    vec3 w2 = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0;
    vec3 w3 = t3 / 6.0;
    vec3 g0 = w0 + w1, g1 = w2 + w3;
    CubicFetch f;
    f.h0 = (lower - 1.0 + w1 / g0 + 0.5) * inverse_dims;
    f.h1 = (lower + 1.0 + w3 / g1 + 0.5) * inverse_dims;
    f.g0 = g0;
    return f;
}
#define CUBIC_SAMPLE(sampler, f, swizzle)                                                                      \
    mix(mix(mix(texture(sampler, vec3(f.h1.x, f.h1.y, f.h1.z)).swizzle,                                     \
                texture(sampler, vec3(f.h0.x, f.h1.y, f.h1.z)).swizzle, f.g0.x),                            \
            mix(texture(sampler, vec3(f.h1.x, f.h0.y, f.h1.z)).swizzle,                                     \
                texture(sampler, vec3(f.h0.x, f.h0.y, f.h1.z)).swizzle, f.g0.x), f.g0.y),                   \
        mix(mix(texture(sampler, vec3(f.h1.x, f.h1.y, f.h0.z)).swizzle,                                     \
                texture(sampler, vec3(f.h0.x, f.h1.y, f.h0.z)).swizzle, f.g0.x),                            \
            mix(texture(sampler, vec3(f.h1.x, f.h0.y, f.h0.z)).swizzle,                                     \
                texture(sampler, vec3(f.h0.x, f.h0.y, f.h0.z)).swizzle, f.g0.x), f.g0.y), f.g0.z)
float sample_value(vec3 p) {
    CubicFetch f = cubic_fetch(p);
    return CUBIC_SAMPLE(value_texture, f, r);
}
vec3 sample_gradient(vec3 p) {
    CubicFetch f = cubic_fetch(p);
    return CUBIC_SAMPLE(gradient_texture, f, rgb);
}
#else
// Nearest and trilinear: the texture unit's filter; voxel i of an axis sits at texture coordinate (i + 0.5) / n.
float sample_value(vec3 p) { return texture(value_texture, (p + 0.5) * inverse_dims).r; }
vec3 sample_gradient(vec3 p) { return texture(gradient_texture, (p + 0.5) * inverse_dims).rgb; }
#endif

// ---- Classification and shading (lighting() from phong.glsl) ----

#if SHADOWS
// The light volume at index-space p, trilinear with its cells clamped (the CPU's LightVolume::transmittance).
float light_transmittance(vec3 p) {
    return texture(light_volume, (p * inverse_cell_spacing + 0.5) / vec3(textureSize(light_volume, 0))).r;
}
#endif

// Post-classification of the sample at p: associated colour and opacity for one full step; false if transparent.
bool classify_point(vec3 p, out vec4 sample_rgba) {
#if FILTER == 2
    CubicFetch f = cubic_fetch(p);
    float value = CUBIC_SAMPLE(value_texture, f, r);
#define GRADIENT_AT_P CUBIC_SAMPLE(gradient_texture, f, rgb)
#else
    float value = sample_value(p);
#define GRADIENT_AT_P sample_gradient(p)
#endif
    // A reconstruction touching a NaN or Inf voxel is not finite: such a sample is transparent, as on the CPU.
    if (isnan(value) || isinf(value)) return false;
#if CLASSIFY_2D
    vec3 gradient = GRADIENT_AT_P;
    vec4 entry = texelFetch(table_2d, table_entry(length(gradient), gradient_index) * value_entries +
                                          table_entry(value, value_index));
#else
    vec4 entry = texelFetch(table_1d, table_entry(value, value_index));
#endif
    if (!(entry.a > 0.0)) return false;
#if GRADIENT_OPACITY
    // The gradient only for a sample the value leaves visible, as on the CPU.
    vec3 gradient = GRADIENT_AT_P;
    entry.a = opacity_over(entry.a, texelFetch(gradient_opacity_table,
                                               table_entry(length(gradient), gradient_opacity_index)).r);
    if (!(entry.a > 0.0)) return false;
#endif
    vec3 colour = entry.rgb;
#if SHADOWS
    float transmittance = light_transmittance(p);
#endif
#if SHADING
#if !CLASSIFY_2D && !GRADIENT_OPACITY
    vec3 gradient = GRADIENT_AT_P;
#endif
    vec2 light = lighting(gradient);
#if SHADOWS
    if (transmittance != 1.0) light = in_shadow(light, transmittance);  // as src/cpu/shading.h's shade()
#endif
    colour = min(colour * light.x + vec3(light.y), vec3(1.0));
#elif SHADOWS
    colour *= transmittance;
#endif
    sample_rgba = vec4(colour * entry.a, entry.a);
    return true;
}

// extinction, opacity_of and shorten (a segment shorter than the step) come from opacity.glsl.

// Front to back (Porter & Duff 1984 "over"; thesis eq. 3.10-3.11): C += (1 - A) c, A += (1 - A) alpha.
void composite(inout vec4 accumulated, vec4 sample_rgba) {
    float transparency = 1.0 - accumulated.a;
    accumulated.rgb += transparency * sample_rgba.rgb;
    accumulated.a += transparency * sample_rgba.a;
}

// The CPU's per-pixel lattice offset (src/cpu/raycaster.cpp, pixel_jitter): the same hash, the same fraction.
float pixel_jitter(uint x, uint y) {
    uint h = x * 0x8da6b343u ^ y * 0xd8163841u;
    h ^= h >> 16;
    h *= 0x7feb352du;
    h ^= h >> 15;
    h *= 0x846ca68bu;
    h ^= h >> 16;
    return float(h >> 8) * (1.0 / 16777216.0);
}

// Slab method (Kay & Kajiya 1986) on the index-space box [0, dims - 1], clipped to t >= 0, zero direction
// components handled as in src/core/ray.cpp. Returns false on a miss.
bool intersect_box(vec3 origin, vec3 direction, out float t_enter, out float t_exit) {
    t_enter = 0.0;
    t_exit = 3.4e38;
    vec3 box_max = vec3(dims - 1);
    for (int axis = 0; axis < 3; ++axis) {
        float o = origin[axis], d = direction[axis];
        if (d == 0.0) {
            if (o < 0.0 || o > box_max[axis]) return false;
            continue;
        }
        float t0 = (0.0 - o) / d, t1 = (box_max[axis] - o) / d;
        t_enter = max(t_enter, min(t0, t1));
        t_exit = min(t_exit, max(t0, t1));
        if (t_enter > t_exit) return false;
    }
    return t_exit < 3.4e38;
}

// The CPU's RayLattice (src/cpu/ray_march.h): points t_first + n * step for first <= n < count, after a leading
// segment from t_lead (the box's face, or where the cut begins) of lead_length.
struct Lattice {
    vec3 origin, direction;  // index space; t measures world distance
    vec3 inverse_direction;
    float t_enter, t_lead, t_first, lead_length, last_fraction;
    int first, count;
    vec3 start, delta;
};

// Lattice point n. precise: no contraction into a fused multiply-add, so that every place computing point n gets
// the same position (as the CPU does: start + delta * n in float).
vec3 lattice_point(Lattice lattice, int n) {
    precise vec3 p = lattice.start + lattice.delta * float(n);
    return p;
}

// The first lattice index at or after n that may lie outside the empty block of `radius` around the cell: every
// sample in [n, result) is inside the block with at least one step of margin (src/cpu/raycaster.cpp, skip_past).
int skip_past(Lattice lattice, ivec3 cell, int radius, int n) {
    float t_exit = 3.4e38;
    for (int axis = 0; axis < 3; ++axis) {
        float inverse = lattice.inverse_direction[axis];
        if (isinf(inverse)) continue;
        int bound = inverse > 0.0 ? cell[axis] + radius : cell[axis] - radius + 1;
        t_exit = min(t_exit, (float(bound * cell_size) - lattice.origin[axis]) * inverse);
    }
    float last_inside = ceil((t_exit - lattice.t_first) / step_world) - 2.0;
    return last_inside >= float(n) ? int(last_inside) + 1 : n + 1;
}

// The empty radius of the cell holding p (0: not empty).
int empty_radius(vec3 p, out ivec3 cell) {
    cell = min(ivec3(clamp(p, vec3(0.0), vec3(dims - 1))) / cell_size, textureSize(cell_radius, 0) - 1);
    return int(texelFetch(cell_radius, cell, 0).r);
}

void add_wide(uint row_offset, uint value) {
    uint before = atomicAdd(counters[row_offset], value);
    if (before + value < before) atomicAdd(counters[row_offset + 1u], 1u);  // carry into the high word
}

void main() {
    dims = textureSize(value_texture, 0);
    inverse_dims = 1.0 / vec3(dims);
    int i = int(gl_FragCoord.x), j = image_size.y - 1 - int(gl_FragCoord.y);
    // ((i + 0.5) / W - 0.5) * right as (2i + 1 - W) * right / 2W: exact where the CPU's double result is (a ray
    // meant to run exactly in a face of the box stays in it).
    vec3 offset = float(2 * i + 1 - image_size.x) * right / float(2 * image_size.x) +
                  float(2 * j + 1 - image_size.y) * down / float(2 * image_size.y);
    vec3 world_origin = perspective ? eye : eye + offset;
    vec3 world_direction = perspective ? normalize(forward + offset) : forward;

    Lattice lattice;
    lattice.origin = world_origin / spacing;
    lattice.direction = world_direction / spacing;
    vec4 accumulated = vec4(0.0);
    uint samples = 0u, skipped = 0u;
    bool entered = false, terminated = false;
    float t_exit;
    bool hit = intersect_box(lattice.origin, lattice.direction, lattice.t_enter, t_exit) && t_exit - lattice.t_enter > 0.0;
    if (hit) {
        // Set up the lattice: samples at t_first + n * step, after a leading part of jitter * step.
        float chord = t_exit - lattice.t_enter;
        float fraction = jitter ? pixel_jitter(uint(i), uint(j)) : 0.0;
        lattice.lead_length = min(fraction * step_world, chord);
        lattice.t_first = lattice.t_enter + lattice.lead_length;
        lattice.t_lead = lattice.t_enter;
        lattice.first = 0;
        float last_length;
        if (cut_count == 0) {
            float remaining = chord - lattice.lead_length;
            lattice.count = remaining > 0.0 ? int(max(1.0, ceil(remaining / step_world))) : 0;
            last_length = remaining - float(lattice.count - 1) * step_world;
        } else {
            // The part [a, b] of the chord inside the cut, on the uncut lattice (the CPU's make_lattice).
            float a = lattice.t_enter, b = t_exit;
            hit = cut_interval(lattice.origin, lattice.direction, a, b) && b - a > 0.0;
            float from_first = b - lattice.t_first;
            lattice.count = from_first > 0.0 ? int(max(1.0, ceil(from_first / step_world))) : 0;
            last_length = from_first - float(lattice.count - 1) * step_world;
            lattice.first = a > lattice.t_first ? int(ceil((a - lattice.t_first) / step_world)) : 0;
            lattice.t_lead = a;
            if (lattice.first >= lattice.count) {
                lattice.first = lattice.count;
                lattice.lead_length = b - a;
            } else {
                // Rounding can put point `first` just before a: then there is no leading segment.
                float to_first = lattice.t_first + float(lattice.first) * step_world - a;
                lattice.lead_length = to_first > 1e-6 * step_world ? to_first : 0.0;
            }
        }
        lattice.last_fraction = clamp(last_length / step_world, 0.0, 1.0);
    }
    if (hit) {
        entered = true;
        lattice.start = lattice.origin + lattice.direction * lattice.t_first;
        lattice.delta = lattice.direction * step_world;
        lattice.inverse_direction = 1.0 / lattice.direction;  // +-inf where a component is 0
        vec3 entry_point = lattice.origin + lattice.direction * lattice.t_lead;
        // Where the leading segment ends: lattice point `first`, or the end of the interval.
        vec3 lead_end = lattice.first < lattice.count
                            ? lattice_point(lattice, lattice.first)
                            : lattice.origin + lattice.direction * (lattice.t_lead + lattice.lead_length);
        ivec3 cell;
        int radius;
#if BLEND_MODE
        vec3 exit_point = lattice.origin + lattice.direction *
                                           (lattice.t_first + (float(lattice.count - 1) + lattice.last_fraction) * step_world);
#if BLEND_MODE <= 2
        // The extremum of the point samples: the leading one and the lattice points (not the exit), as on the CPU.
        float extremum = BLEND_MODE == 1 ? -3.4e38 : 3.4e38;
        bool any = false;
        for (int n = lattice.lead_length > 0.0 ? lattice.first - 1 : lattice.first; n < lattice.count; ++n) {
            float v = sample_value(n < lattice.first ? entry_point : lattice_point(lattice, n));
            ++samples;
            if (isnan(v) || isinf(v)) continue;
            any = true;
            extremum = BLEND_MODE == 1 ? max(extremum, v) : min(extremum, v);
        }
        if (any) {
            vec4 entry = texelFetch(table_1d, table_entry(extremum, value_index));
            accumulated = vec4(entry.rgb * entry.a, entry.a);
        }
#else
        // Segments: the leading one, then one per lattice point (the last ends at the exit).
        vec3 front_point = entry_point;
        float front = sample_value(front_point);
        float weighted = 0.0, in_range = 0.0, sum = 0.0;
        uint found = 0u;
        for (int n = lattice.lead_length > 0.0 ? lattice.first - 1 : lattice.first; n < lattice.count; ++n) {
            if (BLEND_MODE == 5 && accumulated.a >= termination) {
                terminated = true;
                break;
            }
#if BLEND_MODE == 5
            // Segments with both ends in a block of cells holding none of the values bracket no crossing (the
            // CPU's walk_segments): passed over, the end after them read afresh.
            ivec3 iso_cell;
            int iso_radius;
            if (skipping && n >= lattice.first && (iso_radius = empty_radius(lattice_point(lattice, n), iso_cell)) != 0) {
                int next = min(skip_past(lattice, iso_cell, iso_radius, n) - 1, lattice.count - 1);
                if (next > n) {
                    skipped += uint(next - n);
                    front_point = lattice_point(lattice, next);
                    front = sample_value(front_point);
                    n = next - 1;  // the loop's ++n makes it next
                    continue;
                }
            }
#endif
            bool lead = n < lattice.first;
            bool last = n + 1 == lattice.count;
            vec3 back_point = lead ? lead_end : last ? exit_point : lattice_point(lattice, n + 1);
            float length = lead ? lattice.lead_length : last ? lattice.last_fraction * step_world : step_world;
            float back = sample_value(back_point);
            ++samples;
            bool finite = !isnan(front) && !isinf(front) && !isnan(back) && !isinf(back);
#if BLEND_MODE == 3
            if (finite && front >= average_range.x && front <= average_range.y && back >= average_range.x &&
                back <= average_range.y) {
                weighted += 0.5 * (front + back) * length;
                in_range += length;
            }
#elif BLEND_MODE == 4
            if (finite) {
                // (v - minimum) * scale / last: the value normalised to the table's domain, the data range.
                float u0 = value_index.z > 0.0 ? clamp((front - value_index.x) * value_index.y / value_index.z, 0.0, 1.0) : 0.0;
                float u1 = value_index.z > 0.0 ? clamp((back - value_index.x) * value_index.y / value_index.z, 0.0, 1.0) : 0.0;
                float d0 = u0 * texelFetch(table_1d, table_entry(front, value_index)).a;
                float d1 = u1 * texelFetch(table_1d, table_entry(back, value_index)).a;
                sum += 0.5 * (d0 + d1) * length / opacity_unit;
            }
#else
            if (finite) {
                // Each value's first crossing in this segment, by bisection, composited nearest first.
                float hit_s[16];
                int hit_value[16];
                int hits = 0;
                for (int v = 0; v < iso_count; ++v) {
                    if ((found & (1u << uint(v))) != 0u) continue;
                    float iso = iso_values[v];
                    bool front_below = front <= iso;
                    if (front_below == (back <= iso)) continue;
                    float lo = 0.0, hi = 1.0;
                    for (int halving = 0; halving < 24; ++halving) {  // float: 2^-24 of a step is its resolution
                        float mid = 0.5 * (lo + hi);
                        if ((sample_value(front_point + (back_point - front_point) * mid) <= iso) == front_below) lo = mid;
                        else hi = mid;
                    }
                    // Insertion by distance along the segment.
                    int at = hits++;
                    while (at > 0 && hit_s[at - 1] > 0.5 * (lo + hi)) {
                        hit_s[at] = hit_s[at - 1];
                        hit_value[at] = hit_value[at - 1];
                        --at;
                    }
                    hit_s[at] = 0.5 * (lo + hi);
                    hit_value[at] = v;
                    found |= 1u << uint(v);
                }
                for (int h = 0; h < hits; ++h) {
                    vec4 entry = texelFetch(table_1d, table_entry(iso_values[hit_value[h]], value_index));
                    if (!(entry.a > 0.0)) continue;
                    vec3 colour = entry.rgb;
#if SHADING
                    vec2 light = lighting(sample_gradient(front_point + (back_point - front_point) * hit_s[h]));
                    colour = min(colour * light.x + vec3(light.y), vec3(1.0));
#endif
                    composite(accumulated, vec4(colour * entry.a, entry.a));
                }
                // Every value crossed: nothing further adds to the pixel (exact, as on the CPU).
                if (found == (1u << uint(iso_count)) - 1u) break;
            }
#endif
            front = back;
            front_point = back_point;
        }
#if BLEND_MODE == 3
        if (in_range > 0.0) {
            vec4 entry = texelFetch(table_1d, table_entry(weighted / in_range, value_index));
            accumulated = vec4(entry.rgb * entry.a, entry.a);
        }
#elif BLEND_MODE == 4
        accumulated = vec4(vec3(sum), 0.0);
#endif
#endif
#elif PREINTEGRATED
        // Segments from lattice point n to n + 1 (the last ends at the exit), classified by their end values.
        vec3 exit_point = lattice.origin + lattice.direction *
                                           (lattice.t_first + (float(lattice.count - 1) + lattice.last_fraction) * step_world);
        vec3 front_point = entry_point;
        float front = sample_value(front_point);
        // first - 1: the leading part before point `first`
        int n = lattice.lead_length > 0.0 ? lattice.first - 1 : lattice.first;
        while (n < lattice.count) {
            if (accumulated.a >= termination) {
                terminated = true;
                break;
            }
            if (skipping && n >= lattice.first && (radius = empty_radius(lattice_point(lattice, n), cell)) != 0) {
                // Segments with both ends inside an empty block contribute exactly nothing.
                int next = min(skip_past(lattice, cell, radius, n) - 1, lattice.count - 1);
                if (next > n) {
                    skipped += uint(next - n);
                    front_point = lattice_point(lattice, next);
                    front = sample_value(front_point);
                    n = next;
                    continue;
                }
            }
            bool last = n + 1 == lattice.count;
            bool lead = n < lattice.first;
            vec3 back_point = lead ? lead_end : last ? exit_point : lattice_point(lattice, n + 1);
            float back = sample_value(back_point);
            float segment = lead ? lattice.lead_length / step_world : last ? lattice.last_fraction : 1.0;
            ++samples;
            if (!isnan(front) && !isinf(front) && !isnan(back) && !isinf(back)) {
                // The CPU's PreintegrationTable::segment (preintegration.glsl): exact opacity for its own length.
                vec4 entry = preintegrated_segment(front, back, segment);
                if (entry.a > 0.0) {
#if SHADOWS
                    // The segment's light: the mean of both ends (like its gradient), as on the CPU.
                    float transmittance =
                        0.5 * (light_transmittance(front_point) + light_transmittance(back_point));
#endif
#if SHADING
                    vec2 light = lighting(0.5 * (sample_gradient(front_point) + sample_gradient(back_point)));
#if SHADOWS
                    light = in_shadow(light, transmittance);
#endif
                    entry.rgb = min(entry.rgb * light.x + vec3(light.y * entry.a), vec3(entry.a));
#elif SHADOWS
                    entry.rgb *= transmittance;
#endif
                    composite(accumulated, entry);
                }
            }
            front = back;
            front_point = back_point;
            ++n;
        }
#else
        vec4 sample_rgba;
        if (lattice.lead_length > 0.0) {
            ++samples;
            if (classify_point(entry_point, sample_rgba))
                composite(accumulated, shorten(sample_rgba, lattice.lead_length / step_world));
        }
        int n = lattice.first;
        while (n < lattice.count) {
            if (accumulated.a >= termination) {
                terminated = true;  // samples n.. are not taken
                break;
            }
            vec3 p = lattice_point(lattice, n);
            if (skipping && (radius = empty_radius(p, cell)) != 0) {
                int next = min(skip_past(lattice, cell, radius, n), lattice.count);
                skipped += uint(next - n);
                n = next;
                continue;
            }
            ++samples;
            if (classify_point(p, sample_rgba)) {
                if (n + 1 == lattice.count && lattice.last_fraction < 1.0)
                    sample_rgba = shorten(sample_rgba, lattice.last_fraction);
                composite(accumulated, sample_rgba);
            }
            ++n;
        }
#endif
    }
    uint row = uint(j) * uint(COUNTERS_PER_ROW);
    if (entered) {
        add_wide(row, samples);
        add_wide(row + 2u, skipped);
        atomicAdd(counters[row + 4u], 1u);
        if (terminated) atomicAdd(counters[row + 5u], 1u);
    }
    fragment = vec4(accumulated.rgb + (1.0 - accumulated.a) * background, accumulated.a);
}
