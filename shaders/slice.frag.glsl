// Classification by dependent texture lookup after interpolation, per-fragment Blinn-Phong, premultiplied output
// for glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA). Variants by #define (set by the program before #line 1):
//   STACK_2D        gl2d: 2D array textures, one layer per voxel slice along stack_axis; otherwise a 3D texture
//   CLASSIFY_2D     table over (value, gradient magnitude); otherwise a 1D table over the value
//   GRADIENT_OPACITY the 1D table's opacity modulated by a factor of the gradient magnitude, opacity_over(alpha,
//                   factor) (include/volren/core/gradient_opacity.h), before the slab's length is applied
//   PREINTEGRATED   table over (front value, back value) of associated colour and opacity (Engel et al. 2001)
//   SHADING         Phong with the gradient texture
//   ABSORPTION      thesis eq. 3.2: (0, alpha), the colour unused; blended "over", the pixel is background * T
//   EMISSION        thesis eq. 3.4: (colour * optical depth, 0); blended "over" with alpha 0, emission adds up
//   MAXIMUM_INTENSITY  1 + the normalised value, kept by glBlendEquation(GL_MAX) and classified after read-back
//   MINIMUM_INTENSITY  2 - the normalised value, kept by GL_MAX (the largest is the smallest value), classified after
//   AVERAGE_INTENSITY  (value x length, length) of the fragment's slab, summed by GL_ONE, GL_ONE: the mean is their
//                   ratio, classified after read-back (values outside average_range are left out)
//   ADDITIVE        (normalised value x unit-distance opacity x length / opacity unit, 0): summed by "over" with
//                   alpha 0, the pixel is background + the integral
//   (none of the three: emission-absorption, eq. 3.6)
//   SHADOWS         gl3d half-angle slicing's eye pass: thesis eq. 3.7, the light reaching the sample is the light
//                   buffer's transmittance (diffuse and specular scaled by it, ambient not; unshaded, the colour)
//   LIGHT_PASS      half-angle slicing's light pass: (0, alpha) of the slab along the light, multiplied into the
//                   light buffer's transmittance by glBlendFunc(GL_ZERO, GL_ONE_MINUS_SRC_ALPHA)
in vec3 texcoord;
layout(location = 0) out vec4 fragment;
#if SHADOWS
in vec2 light_coordinate;
uniform sampler2D light_buffer;  // transmittance towards the light through the slices drawn so far (red)

// Kniss et al. 2003: the transmittance the light buffer holds for the slices nearer the light, times half of this
// slab's own (the sample stands for the middle of its slab, as the CPU light volume's trapezoidal rule has it).
float light_transmittance(float slab_alpha) {
    return texture(light_buffer, light_coordinate).r * sqrt(max(1.0 - slab_alpha, 0.0));
}
#endif

#if STACK_2D
uniform sampler2DArray value_layers;
uniform sampler2DArray gradient_layers;
uniform int stack_axis;     // the axis the layers follow
uniform ivec2 plane_axes;   // the two axes of each layer's image
uniform int layer_count;

// Texture coordinate t along the stack axis -> layer index; between layers (intermediate slices) the two
// neighbouring layers are blended linearly, on a layer exactly the layer itself.
vec4 stack_sample(sampler2DArray layers, vec3 coordinate) {
    vec2 uv = vec2(coordinate[plane_axes.x], coordinate[plane_axes.y]);
    float layer = clamp(coordinate[stack_axis] * float(layer_count) - 0.5, 0.0, float(layer_count - 1));
    float lower = floor(layer + 1e-4);
    float fraction = clamp(layer - lower, 0.0, 1.0);
    vec4 a = texture(layers, vec3(uv, lower));
    if (fraction < 1e-4) return a;
    vec4 b = texture(layers, vec3(uv, min(lower + 1.0, float(layer_count - 1))));
    return mix(a, b, fraction);
}
float sample_value(vec3 coordinate) { return stack_sample(value_layers, coordinate).r; }
vec3 sample_gradient(vec3 coordinate) { return stack_sample(gradient_layers, coordinate).rgb; }
#else
uniform sampler3D value_texture;
uniform sampler3D gradient_texture;
float sample_value(vec3 coordinate) { return texture(value_texture, coordinate).r; }
vec3 sample_gradient(vec3 coordinate) { return texture(gradient_texture, coordinate).rgb; }
#endif

uniform samplerBuffer transfer_1d;  // the CPU's 1D table, entry for entry (up to 65536 entries)
uniform sampler2D transfer_2d;
#if GRADIENT_OPACITY
uniform samplerBuffer gradient_opacity_table;  // GradientOpacityTable entries
uniform vec3 gradient_opacity_index;           // 0, scale, last entry along the gradient magnitude (world units)
#endif
uniform vec2 value_mapping;    // t = (value - value_mapping.x) * value_mapping.y maps the data range to [0,1]
uniform float gradient_scale;  // 1 / the 2D table's largest gradient magnitude
uniform vec3 back_offset;      // texture-coordinate offset from a slab's front to its back (pre-integration)

// The entry of an n-entry table for t in [0,1], entries at t = k / (n - 1) (nearest, like the CPU tables).
float table_coordinate(float t, float n) { return (clamp(t, 0.0, 1.0) * (n - 1.0) + 0.5) / n; }

uniform float opacity_unit;        // the transfer function's opacity unit distance, world units (ADDITIVE)
uniform vec2 average_range;        // AVERAGE_INTENSITY: the values averaged (the data range when none is given)

uniform vec3 box_min;  // texture coordinates of the first and the last voxel centres: the volume's box
uniform vec3 box_max;

// The fraction in [0, 1] of the segment from p to p + d (texture coordinates) that lies inside the box and the
// scene's cut (cut.glsl: a cut weights its partial slabs as the box's faces do).
float inside_fraction(vec3 p, vec3 d) {
    float fraction = cut_fraction(p, d);
    for (int axis = 0; axis < 3; ++axis) {
        if (d[axis] > 0.0) fraction = min(fraction, (box_max[axis] - p[axis]) / d[axis]);
        else if (d[axis] < 0.0) fraction = min(fraction, (box_min[axis] - p[axis]) / d[axis]);
    }
    return clamp(fraction, 0.0, 1.0);
}

#if !SHADOWS && !LIGHT_PASS
// The slab a fragment stands for, measured along the fragment's own ray. Slices lie slab_spacing apart along
// slab_normal (gl3d: the central view direction; gl2d: the stack's axis), but a ray at angle phi to the normal
// crosses them slab_spacing / cos(phi) apart; correcting the opacity once for the central direction leaves the
// optical depth too low by cos(phi) off centre (issue 14, item 4). Half-angle slicing (SHADOWS) keeps its
// spacing along the view (src/gl/half_angle.h).
in vec3 world_position;     // relative to the volume's centre
uniform bool perspective;
uniform vec3 eye;           // the camera's position relative to the volume's centre
uniform vec3 view_forward;  // the central view direction: every orthographic ray's
uniform float near_depth;   // the projection's near plane, a depth along view_forward: nearer fragments are clipped
uniform vec3 slab_normal;   // unit normal of the slice planes
uniform float slab_spacing; // world distance between neighbouring slice planes
uniform float table_step;   // world length the classification table's opacities are for
uniform vec3 texture_scale; // world -> texture coordinates (as in slice.vert.glsl)

struct SlabPath {
    float length;   // world distance between this slice's plane and the next along the ray
    float steps;    // length / table_step: the table's opacity is for one such step
    vec3 offset;    // texture-coordinate offset from here to the next plane along the ray
    float to_start; // world distance back along the ray to where it starts (the eye, or the orthographic plane)
    bool before_clipped;  // the plane before along the ray is nearer than the near plane (so it is not drawn)
};

SlabPath slab_path() {
    vec3 direction = perspective ? normalize(world_position - eye) : view_forward;
    SlabPath path;
    path.length = slab_spacing / max(abs(dot(direction, slab_normal)), 1e-6);
    path.steps = path.length / table_step;
    path.offset = direction * path.length * texture_scale;
    path.to_start = max(dot(world_position - eye, direction), 0.0);
    path.before_clipped = dot(world_position - direction * path.length - eye, view_forward) <= near_depth;
    return path;
}

// The fraction of a slab (in units of path.length) this fragment integrates: from its plane to the next or to where
// the ray leaves the box, plus, when the plane before is not drawn on this ray (it meets the ray outside the box,
// or nearer than the near plane: the ray starts between the two), the lead from where the ray enters the box or
// starts. The slabs along a ray then add up to its chord exactly, as the CPU's lattice does with its partial first
// and last segments. A plane before that lies on the box's face (gl2d's first voxel layer) is reached at a
// fraction rounding to just below 1: within 1e-3 of a whole slab it counts as inside (costing at most 1e-3 of a
// slab where a plane really ends that close to the face).
float slab_fraction(SlabPath path) {
    float tail = inside_fraction(texcoord, path.offset);
    float inside = inside_fraction(texcoord, -path.offset);
    bool before_drawn = inside >= 0.999 && !path.before_clipped;
    return tail + (before_drawn ? 0.0 : min(inside, path.to_start / path.length));
}
#endif

void main() {
    // Cut away by the crop box or a clip plane (cut.glsl): no colour, and (light pass) no shadow.
    if (!inside_cut(texcoord)) discard;
    float value = sample_value(texcoord);
    // NaN/Inf voxels reconstruct to NaN/Inf: transparent, as on the CPU.
    if (isnan(value) || isinf(value)) discard;
    float t = (value - value_mapping.x) * value_mapping.y;
#if MAXIMUM_INTENSITY
    fragment = vec4(1.0 + clamp(t, 0.0, 1.0), 0.0, 0.0, 0.0);
    return;
#endif
#if MINIMUM_INTENSITY
    fragment = vec4(2.0 - clamp(t, 0.0, 1.0), 0.0, 0.0, 0.0);
    return;
#endif
#if !SHADOWS && !LIGHT_PASS
    SlabPath path = slab_path();
    float path_steps = path.steps;
#if AVERAGE_INTENSITY || ADDITIVE
    // The world length of the ray this fragment stands for (its slab, cut at the box and the eye).
    float covered = slab_fraction(path) * path.length;
#endif
#if AVERAGE_INTENSITY
    if (value < average_range.x || value > average_range.y) discard;
    fragment = vec4(value * covered, covered, 0.0, 0.0);
    return;
#endif
#if ADDITIVE
    float unit_alpha = texelFetch(transfer_1d, int(clamp(t, 0.0, 1.0) * float(textureSize(transfer_1d) - 1) + 0.5)).a;
    fragment = vec4(vec3(clamp(t, 0.0, 1.0) * unit_alpha * covered / opacity_unit), 0.0);
    return;
#endif
#else
    float path_steps = 1.0;  // half-angle slices: the table's step is the slab's length along the view and the light
#endif
#if PREINTEGRATED
    // The slab from this slice to the next along back_offset, cut where the ray leaves the volume's box; where the
    // ray entered the box after the previous slice (whose polygon then misses it) this fragment also adds the lead
    // from the entry point, in front. The CPU's rays start at their entry point and end with a partial segment.
    float tail = inside_fraction(texcoord, back_offset);
    float back = sample_value(texcoord + back_offset * tail);
    if (isnan(back) || isinf(back)) discard;
    vec4 entry = preintegrated_segment(value, back, tail * path_steps);
    float lead = inside_fraction(texcoord, -back_offset);
    if (lead > 0.0 && lead < 1.0) {
        float entry_value = sample_value(texcoord - back_offset * lead);
        if (isnan(entry_value) || isinf(entry_value)) discard;
        vec4 front = preintegrated_segment(entry_value, value, lead * path_steps);
        entry = vec4(front.rgb + (1.0 - front.a) * entry.rgb, front.a + (1.0 - front.a) * entry.a);
    }
    if (!(entry.a > 0.0)) discard;
#if LIGHT_PASS
    // back_offset runs along the light here: the slab the light crosses.
    fragment = vec4(0.0, 0.0, 0.0, entry.a);
    return;
#endif
    vec3 associated = entry.rgb;
#if SHADOWS
    // The slab along the light is as long as along the view (HalfAngleSlicing::spacing): its opacity stands in.
    float transmittance = light_transmittance(entry.a);
#endif
#if SHADING
    vec2 light = lighting(0.5 * (sample_gradient(texcoord) + sample_gradient(texcoord + back_offset)));
#if SHADOWS
    light = in_shadow(light, transmittance);
#endif
    associated = min(associated * light.x + vec3(light.y * entry.a), vec3(entry.a));
#elif SHADOWS
    associated *= transmittance;
#endif
#if ABSORPTION
    fragment = vec4(0.0, 0.0, 0.0, entry.a);
#else
    fragment = vec4(associated, entry.a);
#endif
#else
#if CLASSIFY_2D
    vec3 gradient = sample_gradient(texcoord);
    vec2 size = vec2(textureSize(transfer_2d, 0));
    vec4 entry = texture(transfer_2d, vec2(table_coordinate(t, size.x),
                                           table_coordinate(length(gradient) * gradient_scale, size.y)));
#else
    vec4 entry = texelFetch(transfer_1d, int(clamp(t, 0.0, 1.0) * float(textureSize(transfer_1d) - 1) + 0.5));
#endif
    if (!(entry.a > 0.0)) discard;
#if GRADIENT_OPACITY
    vec3 gradient = sample_gradient(texcoord);
    entry.a = opacity_over(entry.a, texelFetch(gradient_opacity_table,
                                               table_entry(length(gradient), gradient_opacity_index)).r);
    if (!(entry.a > 0.0)) discard;
#endif
#if LIGHT_PASS
    fragment = vec4(0.0, 0.0, 0.0, entry.a);
    return;
#endif
    // The slab's length in table steps: along the fragment's ray and cut at the box and the eye (slab_fraction).
#if !SHADOWS && !LIGHT_PASS
    float steps = slab_fraction(path) * path_steps;
#else
    float steps = 1.0;
#endif
    if (!(steps > 0.0)) discard;  // a slab of length 0 contributes nothing, whatever its opacity
    float alpha = opacity_over(entry.a, steps);
    vec3 colour = entry.rgb;
#if SHADOWS
    // The table's opacity is for step_world, which is also the slab's length along the light.
    float transmittance = light_transmittance(entry.a);
#endif
#if SHADING
#if !CLASSIFY_2D && !GRADIENT_OPACITY
    vec3 gradient = sample_gradient(texcoord);
#endif
    vec2 light = lighting(gradient);
#if SHADOWS
    light = in_shadow(light, transmittance);
#endif
    colour = min(colour * light.x + vec3(light.y), vec3(1.0));
#elif SHADOWS
    colour *= transmittance;
#endif
#if ABSORPTION
    fragment = vec4(0.0, 0.0, 0.0, alpha);
#elif EMISSION
    // The slab's optical depth -ln(1 - alpha) per step times its steps, alpha kept below 1 as on the CPU
    // (src/cpu/raycaster.cpp), so that alpha = 1 gives a finite depth.
    fragment = vec4(colour * (extinction(min(entry.a, 0.99999994)) * steps), 0.0);
#else
    fragment = vec4(colour * alpha, alpha);
#endif
#endif
}
