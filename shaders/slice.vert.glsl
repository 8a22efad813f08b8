// Slice polygons (gl3d) and axis-aligned slices (gl2d): world positions relative to the volume's centre (so that
// volumes far from the origin keep float precision), to clip space and to normalised texture coordinates.
layout(location = 0) in vec3 position;  // world position minus the volume's centre

uniform mat4 view_projection;
// Voxel i of an axis sits at texture coordinate (i + 0.5) / n: texcoord = position * texture_scale + texture_offset.
uniform vec3 texture_scale;
uniform vec3 texture_offset;

out vec3 texcoord;
out vec3 world_position;  // relative to the volume's centre: the fragment's ray from the eye (slice.frag.glsl)
#if SHADOWS
// Half-angle slicing's eye pass: where the light buffer holds this point's transmittance towards the light (the
// light's projection is orthographic, so w = 1).
uniform mat4 light_view_projection;
out vec2 light_coordinate;
#endif

void main() {
    gl_Position = view_projection * vec4(position, 1.0);
    texcoord = position * texture_scale + texture_offset;
    world_position = position;
#if SHADOWS
    light_coordinate = (light_view_projection * vec4(position, 1.0)).xy * 0.5 + 0.5;
#endif
}
