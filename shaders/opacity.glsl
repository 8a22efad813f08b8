// Opacity over a length of a medium, shared by slice.frag.glsl and raycast.frag.glsl (compiled ahead of them): the
// CPU raycaster's opacity correction (src/cpu/raycaster.cpp, shorten; Jonsson 2005 eq. 3.12), written so that no
// input in range gives NaN: GLSL leaves pow(0, 0) undefined, -log(1 - a) is infinite at a = 1, and 0 * inf is NaN.

// -log(1 - a) and 1 - exp(-y), the CPU's log1p and expm1: below 0.01 by their series (the terms left out are under
// 3e-7 relative), where 1 - a would round to 1 in float and lose a faint segment. extinction needs a < 1.
float extinction(float a) { return a < 0.01 ? a * (1.0 + a * (0.5 + a * (1.0 / 3.0))) : -log(1.0 - a); }
float opacity_of(float y) { return y < 0.01 ? y * (1.0 - y * (0.5 - y * (1.0 / 6.0))) : 1.0 - exp(-y); }

// The opacity of `steps` steps (any length >= 0, also more than one) of a medium whose opacity over one step is
// alpha: 1 - (1 - alpha)^steps. A zero-length segment contributes nothing, even an opaque one; alpha = 1 stays 1
// over any positive length.
float opacity_over(float alpha, float steps) {
    if (!(steps > 0.0) || !(alpha > 0.0)) return 0.0;
    if (steps == 1.0) return alpha;
    return alpha >= 1.0 ? 1.0 : opacity_of(extinction(alpha) * steps);
}

// A sample's associated colour and opacity made for one step, over `steps` steps of the same medium: opacity
// opacity_over, the colour scaled with it (never 0 / 0: alpha > 0 implies full.a > 0).
vec4 shorten(vec4 full, float steps) {
    float alpha = opacity_over(full.a, steps);
    return alpha > 0.0 ? vec4(full.rgb * (alpha / full.a), alpha) : vec4(0.0);
}
