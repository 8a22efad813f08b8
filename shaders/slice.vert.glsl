// Slice polygons (gl3d) and axis-aligned slices (gl2d): world positions relative to the volume's centre (so that
// volumes far from the origin keep float precision), to clip space and to normalised texture coordinates.
layout(location = 0) in vec3 position;  // world position minus the volume's centre

uniform mat4 view_projection;
// Voxel i of an axis sits at texture coordinate (i + 0.5) / n: texcoord = position * texture_scale + texture_offset.
uniform vec3 texture_scale;
uniform vec3 texture_offset;

out vec3 texcoord;

void main() {
    gl_Position = view_projection * vec4(position, 1.0);
    texcoord = position * texture_scale + texture_offset;
}
