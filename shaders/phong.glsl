// Blinn-Phong shading shared by slice.frag.glsl and raycast.frag.glsl (compiled ahead of them): the CPU
// raycaster's shading (src/cpu/shading.h, Phong 1975, Blinn 1977, normal from Levoy 1988 eq. 5-6).
uniform vec4 phong;  // ambient, diffuse, specular, shininess
uniform vec3 to_light;
uniform vec3 to_viewer;
uniform vec3 halfway;

// Normal = -gradient turned towards the viewer (two-sided); a zero or non-finite gradient is lit as ambient +
// diffuse. Returns (colour scale, specular).
vec2 lighting(vec3 gradient) {
    float length_squared = dot(gradient, gradient);
    if (!(length_squared > 0.0) || isinf(length_squared)) return vec2(phong.x + phong.y, 0.0);
    vec3 normal = -gradient * inversesqrt(length_squared);
    if (dot(normal, to_viewer) < 0.0) normal = -normal;
    float diffuse = max(dot(normal, to_light), 0.0);
    float specular_base = max(dot(normal, halfway), 0.0);
    float specular = phong.z > 0.0 && specular_base > 0.0 ? phong.z * pow(specular_base, phong.w) : 0.0;
    return vec2(phong.x + phong.y * diffuse, specular);
}

// Eq. 3.7 with Phong (src/cpu/shading.h, in_shadow): ambient stands for light from everywhere and is not shadowed.
vec2 in_shadow(vec2 light, float transmittance) {
    return vec2(phong.x + transmittance * (light.x - phong.x), transmittance * light.y);
}
