// Pre-integrated segments as the CPU evaluates them (PreintegrationTable::segment, src/core/preintegration_table.cpp),
// shared by slice.frag.glsl and raycast.frag.glsl (compiled after opacity.glsl, ahead of them): the opacity exactly
// from the antiderivative of the extinction (Lum, Wilson & Ma 2004), for the segment's own length; the colour
// composited from four parts, each with the extinction-weighted mean colour from the antiderivative of colour x
// extinction, plus the self-attenuation correction interpolated between the table's entries. Uploaded by
// src/gl/preintegration_buffers.cpp.
uniform samplerBuffer preintegration_integrals;   // 4 texels per node: hi, lo of (T, K); the cell's shape; opaque
uniform samplerBuffer preintegration_correction;  // per entry (front fastest): correction per entry spanned
uniform vec4 preintegration_mapping;  // value_min, nodes per value, entries per value, step_world / unit distance
uniform ivec2 preintegration_sizes;   // node intervals, entries

// The antiderivatives at a node position, as PreintegrationTable::position: the cell's start as a float pair
// (hi + lo) so that differences keep their digits, the cell's own integral, and the share of it reached.
struct PreintegrationPosition {
    float node;
    int cell;
    vec4 base_hi, base_lo;  // (T, K) at the cell's first node
    vec4 cell_integral;     // (T, K) over the cell
    vec4 shape;             // the cell's shape coefficients
    vec4 reached;           // the share of the cell's integral reached at this position
    vec4 opaque;            // (width, colour x width) of the opaque ranges up to this position
    vec4 cell_opaque;       // the same over the cell
};

PreintegrationPosition preintegration_position(float node) {
    PreintegrationPosition p;
    p.node = node;
    p.cell = min(int(node), preintegration_sizes.x - 1);
    float t = node - float(p.cell);
    int a = 4 * p.cell;
    p.base_hi = texelFetch(preintegration_integrals, a);
    p.base_lo = texelFetch(preintegration_integrals, a + 1);
    p.shape = texelFetch(preintegration_integrals, a + 2);
    vec4 opaque_a = texelFetch(preintegration_integrals, a + 3);
    vec4 next_hi = texelFetch(preintegration_integrals, a + 4), next_lo = texelFetch(preintegration_integrals, a + 5);
    p.cell_integral = (next_hi - p.base_hi) + (next_lo - p.base_lo);
    p.reached = t + p.shape * (t * t - t);
    p.cell_opaque = texelFetch(preintegration_integrals, a + 7) - opaque_a;
    p.opaque = opaque_a + p.cell_opaque * t;
    return p;
}

// The mean colour (rgb) and mean extinction (a, per normalised value) between two positions, as
// PreintegrationTable::between; opaque when the range holds values of alpha 1 over an interval.
vec4 preintegration_between(PreintegrationPosition p, PreintegrationPosition q, out bool opaque) {
    bool ordered = p.node <= q.node;
    PreintegrationPosition lo = ordered ? p : q, hi = ordered ? q : p;
    precise vec4 integral;  // (extinction, colour x extinction) per node width
    vec4 opaque_measure;
    if (lo.cell == hi.cell) {
        float t_sum = (lo.node - float(lo.cell)) + (hi.node - float(lo.cell));
        integral = lo.cell_integral * (1.0 + lo.shape * (t_sum - 1.0));
        opaque_measure = lo.cell_opaque;
    } else {
        precise vec4 difference = ((hi.base_hi - lo.base_hi) + (hi.base_lo - lo.base_lo)) +
                                  (hi.cell_integral * hi.reached - lo.cell_integral * lo.reached);
        integral = difference / (hi.node - lo.node);
        opaque_measure = hi.opaque - lo.opaque;
    }
    opaque = opaque_measure.x > 0.0;
    if (opaque) return vec4(opaque_measure.yzw / opaque_measure.x, 0.0);
    if (!(integral.x > 0.0)) return vec4(0.0);
    return vec4(integral.yzw / integral.x, integral.x * float(preintegration_sizes.x));
}

// One of a segment's parts, between two positions, composited behind what `accumulated` holds (rgb, a).
void preintegration_add_piece(inout vec4 accumulated, PreintegrationPosition a, PreintegrationPosition b, float depth) {
    bool opaque;
    vec4 part = preintegration_between(a, b, opaque);
    float part_opacity = opaque ? 1.0 : opacity_of(part.a * depth);
    accumulated += (1.0 - accumulated.a) * part_opacity * vec4(part.rgb, 1.0);
}

// The self-attenuation correction of the mean colour (rgb; a = 0) for a segment from front to back: per entry
// spanned, bilinear between the entries around its (front, back) entry position, times the entries it spans.
vec4 preintegration_correction_at(vec2 position, float front, float back) {
    ivec2 base = min(ivec2(position), ivec2(preintegration_sizes.y - 2));
    vec2 f = position - vec2(base);
    int row = preintegration_sizes.y;
    int n = base.y * row + base.x;
    vec3 c00 = texelFetch(preintegration_correction, n).rgb, c10 = texelFetch(preintegration_correction, n + 1).rgb;
    vec3 c01 = texelFetch(preintegration_correction, n + row).rgb;
    vec3 c11 = texelFetch(preintegration_correction, n + row + 1).rgb;
    return vec4(mix(mix(c00, c10, f.x), mix(c01, c11, f.x), f.y) * ((back - front) * preintegration_mapping.z), 0.0);
}

// The segment from scalar front to back, length_fraction (>= 0) of the table's step long: associated colour and
// opacity. Zero length is exactly transparent; a segment through an opaque value range is opaque.
vec4 preintegrated_segment(float front, float back, float length_fraction) {
    if (!(length_fraction > 0.0)) return vec4(0.0);
    float intervals = float(preintegration_sizes.x);
    float node_front = clamp((front - preintegration_mapping.x) * preintegration_mapping.y, 0.0, intervals);
    float node_back = clamp((back - preintegration_mapping.x) * preintegration_mapping.y, 0.0, intervals);
    PreintegrationPosition p0 = preintegration_position(node_front), p4 = preintegration_position(node_back);
    bool opaque;
    vec4 whole = preintegration_between(p0, p4, opaque);
    if (!opaque && !(whole.a > 0.0)) return vec4(0.0);  // transparent: no parts to composite
    // A faint segment is composited whole (its self-attenuation errs by at most opacity^2 times its colours'
    // spread), as the CPU does below its single_part_opacity.
    if (!opaque) {
        float faint = opacity_of(whole.a * preintegration_mapping.w * length_fraction);
        if (faint < 0.03) {
            vec2 position = clamp((vec2(front, back) - preintegration_mapping.x) * preintegration_mapping.z, 0.0,
                                  float(preintegration_sizes.y - 1));
            vec3 colour = whole.rgb + preintegration_correction_at(position, front, back).rgb;
            return vec4(clamp(colour, 0.0, 1.0) * faint, faint);
        }
    }
    // The parts, each with its exact opacity and mean colour, front to back (PreintegrationTable::pieces). The
    // opacity accumulates as a += (1 - a) o, never as 1 - transmittance, which would lose a faint segment's digits
    // in float. Written out rather than looped: llvmpipe caps a shader's loop iterations at 65535 in all
    // (gallivm's loop limiter), and an inner loop here would leave a long ray's march a fifth of that.
    float depth = preintegration_mapping.w * length_fraction / float(PREINTEGRATION_PIECES);
    float step = (node_back - node_front) / float(PREINTEGRATION_PIECES);
    PreintegrationPosition p1 = preintegration_position(node_front + step);
    PreintegrationPosition p2 = preintegration_position(node_front + 2.0 * step);
    PreintegrationPosition p3 = preintegration_position(node_front + 3.0 * step);
    vec4 accumulated = vec4(0.0);
    preintegration_add_piece(accumulated, p0, p1, depth);
    preintegration_add_piece(accumulated, p1, p2, depth);
    preintegration_add_piece(accumulated, p2, p3, depth);
    preintegration_add_piece(accumulated, p3, p4, depth);
    float opacity = accumulated.a;
    if (!(opacity > 0.0)) return vec4(0.0);
    vec2 position = clamp((vec2(front, back) - preintegration_mapping.x) * preintegration_mapping.z, 0.0,
                          float(preintegration_sizes.y - 1));
    vec3 colour = accumulated.rgb / opacity + preintegration_correction_at(position, front, back).rgb;
    return vec4(clamp(colour, 0.0, 1.0) * opacity, opacity);
}
