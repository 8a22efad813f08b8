// Cropping and clipping (include/volren/core/cut_region.h): the scene's crop box (six half-spaces) and clip planes as
// half-spaces normal . p + offset >= 0, in the space each shader works in (glray: voxel index space, as the CPU
// raycaster; the slicers: texture coordinates). src/gl/gl_resources.cpp (set_cut_uniforms) fills them.
uniform int cut_count;              // 0: no cut
uniform vec4 cut_half_spaces[12];   // xyz: normal, w: offset (CUT_HALF_SPACES = 6 crop + 6 clip planes)

bool inside_cut(vec3 p) {
    for (int n = 0; n < cut_count; ++n)
        if (dot(cut_half_spaces[n].xyz, p) + cut_half_spaces[n].w < 0.0) return false;
    return true;
}

// [t_enter, t_exit] of origin + t * direction narrowed to the cut, as the CPU's cut_interval; false when nothing of
// it is left. A ray parallel to a plane is kept or dropped whole by its origin's side.
bool cut_interval(vec3 origin, vec3 direction, inout float t_enter, inout float t_exit) {
    for (int n = 0; n < cut_count; ++n) {
        vec4 h = cut_half_spaces[n];
        float s = dot(h.xyz, origin) + h.w;
        float r = dot(h.xyz, direction);
        if (r == 0.0) {
            if (!(s >= 0.0)) return false;
            continue;
        }
        float t = -s / r;
        if (r > 0.0) t_enter = max(t_enter, t);
        else t_exit = min(t_exit, t);
        if (!(t_enter <= t_exit)) return false;
    }
    return true;
}

// The fraction in [0, 1] of the segment from p (inside the cut) to p + d that stays inside it.
float cut_fraction(vec3 p, vec3 d) {
    float fraction = 1.0;
    for (int n = 0; n < cut_count; ++n) {
        float r = dot(cut_half_spaces[n].xyz, d);
        if (r < 0.0) fraction = min(fraction, (dot(cut_half_spaces[n].xyz, p) + cut_half_spaces[n].w) / -r);
    }
    return clamp(fraction, 0.0, 1.0);
}
