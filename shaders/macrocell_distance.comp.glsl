// glray: one Jacobi step of the Chebyshev distance map over the empty macrocells (src/cpu/macrocells.cpp):
// r = 1 + the smallest radius among the cell and its 26 neighbours inside the grid, for empty cells (r != 0), capped
// at 255. Run max(cell grid size) + 1 times after macrocell_classify.comp.glsl it reaches the CPU's fixed point: a
// cell of radius r has only empty cells within Chebyshev distance r - 1, so a ray can leap that whole block.
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

layout(r8ui, binding = 0) uniform readonly uimage3D radius_in;
layout(r8ui, binding = 1) uniform writeonly uimage3D radius_out;

void main() {
    ivec3 cell = ivec3(gl_GlobalInvocationID);
    ivec3 dims = imageSize(radius_in);
    if (any(greaterThanEqual(cell, dims))) return;
    uint radius = imageLoad(radius_in, cell).r;
    if (radius != 0u) {
        uint smallest = 254u;
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    ivec3 neighbour = cell + ivec3(dx, dy, dz);
                    if (any(lessThan(neighbour, ivec3(0))) || any(greaterThanEqual(neighbour, dims))) continue;
                    smallest = min(smallest, imageLoad(radius_in, neighbour).r);
                }
        radius = min(radius, smallest + 1u);
    }
    imageStore(radius_out, cell, uvec4(radius));
}
