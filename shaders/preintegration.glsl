// Pre-integrated segments as the CPU evaluates them (PreintegrationTable::segment, src/core/preintegration_table.cpp),
// shared by slice.frag.glsl and raycast.frag.glsl (compiled after opacity.glsl, ahead of them): the opacity exactly
// from the antiderivative of the extinction (Lum, Wilson & Ma 2004), for the segment's own length; the colour
// composited from four parts, each with the extinction-weighted mean colour from the antiderivative of colour x
// extinction, plus the self-attenuation correction interpolated between the table's entries. Uploaded by
// src/gl/preintegration_buffers.cpp.
uniform samplerBuffer preintegration_integrals;   // 4 texels per node: hi, lo of (T, K); point (tau, c tau); opaque
uniform samplerBuffer preintegration_correction;  // per entry (front fastest): correction per entry spanned
uniform vec4 preintegration_mapping;  // value_min, nodes per value, entries per value, step_world / unit distance
uniform ivec2 preintegration_sizes;   // node intervals, entries

// The share of a cell's integral reached at fraction t when its integrand runs linearly from a to b.
float preintegration_shape(float a, float b, float t) {
    float mean = 0.5 * (a + b);
    return mean > 0.0 ? (a * t + 0.5 * (b - a) * t * t) / mean : t;
}
vec4 preintegration_shape(vec4 a, vec4 b, float t) {
    return vec4(preintegration_shape(a.x, b.x, t), preintegration_shape(a.y, b.y, t), preintegration_shape(a.z, b.z, t),
                preintegration_shape(a.w, b.w, t));
}
// Its mean slope over [t0, t1], without a quotient (t0 == t1: the point's slope).
vec4 preintegration_slope(vec4 a, vec4 b, float t0, float t1) {
    vec4 mean = 0.5 * (a + b);
    vec4 slope = (a + (b - a) * (0.5 * (t0 + t1))) / max(mean, vec4(1e-30));
    return mix(vec4(1.0), slope, greaterThan(mean, vec4(0.0)));
}

// The mean colour (rgb) and mean extinction (a, per normalised value) of the scalar range between nodes a and b,
// as PreintegrationTable::means; opaque when the range holds values of alpha 1 over an interval.
vec4 preintegration_means(float node_a, float node_b, out bool opaque) {
    float lo = min(node_a, node_b), hi = max(node_a, node_b);
    int k_lo = min(int(lo), preintegration_sizes.x - 1), k_hi = min(int(hi), preintegration_sizes.x - 1);
    float t_lo = lo - float(k_lo), t_hi = hi - float(k_hi);
    int a = 4 * k_lo;
    vec4 lo_hi0 = texelFetch(preintegration_integrals, a), lo_lo0 = texelFetch(preintegration_integrals, a + 1);
    vec4 lo_point0 = texelFetch(preintegration_integrals, a + 2), lo_opaque0 = texelFetch(preintegration_integrals, a + 3);
    vec4 lo_hi1 = texelFetch(preintegration_integrals, a + 4), lo_lo1 = texelFetch(preintegration_integrals, a + 5);
    vec4 lo_point1 = texelFetch(preintegration_integrals, a + 6), lo_opaque1 = texelFetch(preintegration_integrals, a + 7);
    // The low cell's integral as (hi - hi) + (lo - lo): each difference of neighbours keeps its digits.
    precise vec4 cell_lo = (lo_hi1 - lo_hi0) + (lo_lo1 - lo_lo0);
    precise vec4 integral;  // (extinction, colour x extinction) per node width over [lo, hi]
    vec4 opaque_measure;    // (width, colour x width) of the opaque values over [lo, hi]
    if (k_lo == k_hi) {
        integral = cell_lo * preintegration_slope(lo_point0, lo_point1, t_lo, t_hi);
        opaque_measure = lo_opaque1 - lo_opaque0;
    } else {
        int b = 4 * k_hi;
        vec4 hi_hi0 = texelFetch(preintegration_integrals, b), hi_lo0 = texelFetch(preintegration_integrals, b + 1);
        vec4 hi_point0 = texelFetch(preintegration_integrals, b + 2), hi_opaque0 = texelFetch(preintegration_integrals, b + 3);
        vec4 hi_hi1 = texelFetch(preintegration_integrals, b + 4), hi_lo1 = texelFetch(preintegration_integrals, b + 5);
        vec4 hi_point1 = texelFetch(preintegration_integrals, b + 6), hi_opaque1 = texelFetch(preintegration_integrals, b + 7);
        precise vec4 cell_hi = (hi_hi1 - hi_hi0) + (hi_lo1 - hi_lo0);
        precise vec4 between = (hi_hi0 - lo_hi0) + (hi_lo0 - lo_lo0);
        precise vec4 difference = between + cell_hi * preintegration_shape(hi_point0, hi_point1, t_hi) -
                                  cell_lo * preintegration_shape(lo_point0, lo_point1, t_lo);
        integral = difference / (hi - lo);
        opaque_measure = (hi_opaque0 - lo_opaque0) + (hi_opaque1 - hi_opaque0) * t_hi - (lo_opaque1 - lo_opaque0) * t_lo;
    }
    opaque = opaque_measure.x > 0.0;
    if (opaque) return vec4(opaque_measure.yzw / opaque_measure.x, 0.0);
    if (!(integral.x > 0.0)) return vec4(0.0);
    return vec4(integral.yzw / integral.x, integral.x * float(preintegration_sizes.x));
}

// One of a segment's parts, from node a to node b, composited behind what `accumulated` holds (associated rgb, a).
void preintegration_add_piece(inout vec4 accumulated, float node_a, float node_b, float depth) {
    bool opaque;
    vec4 part = preintegration_means(node_a, node_b, opaque);
    float part_opacity = opaque ? 1.0 : opacity_of(part.a * depth);
    accumulated += (1.0 - accumulated.a) * part_opacity * vec4(part.rgb, 1.0);
}

// The segment from scalar front to back, length_fraction (>= 0) of the table's step long: associated colour and
// opacity. Zero length is exactly transparent; a segment through an opaque value range is opaque.
const int preintegration_pieces = 4;  // the CPU's segment_pieces
vec4 preintegrated_segment(float front, float back, float length_fraction) {
    if (!(length_fraction > 0.0)) return vec4(0.0);
    float intervals = float(preintegration_sizes.x);
    float node_front = clamp((front - preintegration_mapping.x) * preintegration_mapping.y, 0.0, intervals);
    float node_back = clamp((back - preintegration_mapping.x) * preintegration_mapping.y, 0.0, intervals);
    // The parts, each with its exact opacity and mean colour, front to back (PreintegrationTable::pieces).
    float depth = preintegration_mapping.w * length_fraction / float(preintegration_pieces);
    float step = (node_back - node_front) / float(preintegration_pieces);
    // The opacity accumulates as a += (1 - a) o, never as 1 - transmittance, which would lose a faint segment's
    // digits in float. Written out rather than looped: llvmpipe caps a shader's loop iterations at 65535 in all
    // (gallivm's loop limiter), and an inner loop here would leave a long ray's march a fifth of that.
    vec4 accumulated = vec4(0.0);
    preintegration_add_piece(accumulated, node_front, node_front + step, depth);
    preintegration_add_piece(accumulated, node_front + step, node_front + 2.0 * step, depth);
    preintegration_add_piece(accumulated, node_front + 2.0 * step, node_front + 3.0 * step, depth);
    preintegration_add_piece(accumulated, node_front + 3.0 * step, node_back, depth);
    vec3 rgb = accumulated.rgb;
    float opacity = accumulated.a;
    if (!(opacity > 0.0)) return vec4(0.0);
    // The correction per entry spanned, bilinear between the entries around (front, back), times the entries
    // this segment spans.
    float last = float(preintegration_sizes.y - 1);
    vec2 position = clamp((vec2(front, back) - preintegration_mapping.x) * preintegration_mapping.z, 0.0, last);
    ivec2 base = min(ivec2(position), ivec2(preintegration_sizes.y - 2));
    vec2 f = position - vec2(base);
    int row = preintegration_sizes.y;
    int n = base.y * row + base.x;
    vec3 c00 = texelFetch(preintegration_correction, n).rgb, c10 = texelFetch(preintegration_correction, n + 1).rgb;
    vec3 c01 = texelFetch(preintegration_correction, n + row).rgb;
    vec3 c11 = texelFetch(preintegration_correction, n + row + 1).rgb;
    vec3 correction = mix(mix(c00, c10, f.x), mix(c01, c11, f.x), f.y) * ((back - front) * preintegration_mapping.z);
    return vec4(clamp(rgb / opacity + correction, 0.0, 1.0) * opacity, opacity);
}
