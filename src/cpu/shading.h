#pragma once
// Internal: Blinn-Phong shading of a sample from its gradient.

#include <algorithm>
#include <array>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <volren/core/scene.h>

namespace volren::cpu {

/// Intervals of the specular table over N.H in [0, 1].
inline constexpr int specular_table_intervals = 4096;
/// Above this shininess the highlight is too narrow for the table (its error would pass 1/255): powf is used.
inline constexpr float specular_table_max_shininess = 256.0f;

struct ShadingTerms {
    float ambient = 0.0f, diffuse = 0.0f, specular = 0.0f, shininess = 1.0f;
    glm::vec3 to_light{0.0f, 0.0f, 1.0f};   ///< unit, world space
    glm::vec3 to_viewer{0.0f, 0.0f, 1.0f};  ///< unit, world space: minus the camera's view direction
    glm::vec3 halfway{0.0f, 0.0f, 1.0f};    ///< Blinn's half vector of the two
    /// specular * (n / intervals)^shininess at n = 0..intervals, read with linear interpolation: powf was a fifth
    /// of a shaded frame's time (perf, docs/vtk-race.md). The table's error grows with the shininess, as the
    /// square of the interval times the power's curvature: tests/cpu/shading_test.cpp bounds it.
    std::array<float, specular_table_intervals + 1> specular_table{};
};

/// The terms for a view direction (camera forward, world space).
inline ShadingTerms make_shading_terms(const PhongShading& phong, const glm::dvec3& view_direction) {
    ShadingTerms terms;
    terms.ambient = static_cast<float>(phong.ambient);
    terms.diffuse = static_cast<float>(phong.diffuse);
    terms.specular = static_cast<float>(phong.specular);
    terms.shininess = static_cast<float>(phong.shininess);
    terms.to_viewer = glm::vec3(-view_direction);
    terms.to_light = phong.headlight ? terms.to_viewer : glm::vec3(phong.light_direction);
    const glm::vec3 sum = terms.to_light + terms.to_viewer;
    // A light exactly behind the surface from the viewer has no half vector; any unit vector then gives 0.
    terms.halfway = glm::dot(sum, sum) > 0.0f ? glm::normalize(sum) : terms.to_viewer;
    for (int n = 0; n <= specular_table_intervals; ++n)
        terms.specular_table[n] = static_cast<float>(
            phong.specular * std::pow(static_cast<double>(n) / specular_table_intervals, phong.shininess));
    return terms;
}

/// Blinn-Phong (Phong 1975, Blinn 1977) with the negated gradient as the normal (Levoy 1988, eq. 5-6), turned to
/// face the viewer so that a surface is lit from whichever side it is seen (two-sided lighting). Returns the
/// factors (diffuse-and-ambient multiplier of the colour, additive white specular).
/// A zero gradient has no surface: it is lit as if facing the light (ambient + diffuse, no highlight) so that
/// homogeneous regions are not turned black.
struct Lighting {
    float colour_scale;
    float specular;
};

/// specular * cos_halfway^shininess for cos_halfway in (0, 1], from the table.
[[gnu::always_inline]] inline float specular_term(float cos_halfway, const ShadingTerms& terms) {
    if (terms.shininess > specular_table_max_shininess) return terms.specular * std::pow(cos_halfway, terms.shininess);
    const float position = std::min(cos_halfway, 1.0f) * specular_table_intervals;
    const int below = std::min(static_cast<int>(position), specular_table_intervals - 1);
    const float fraction = position - static_cast<float>(below);
    return terms.specular_table[below] + fraction * (terms.specular_table[below + 1] - terms.specular_table[below]);
}

[[gnu::always_inline]] inline Lighting light(const glm::vec3& gradient, const ShadingTerms& terms) {
    const float length_squared = glm::dot(gradient, gradient);
    if (!(length_squared > 0.0f) || !std::isfinite(length_squared)) return {terms.ambient + terms.diffuse, 0.0f};
    glm::vec3 normal = gradient * (-1.0f / std::sqrt(length_squared));
    if (glm::dot(normal, terms.to_viewer) < 0.0f) normal = -normal;
    const float diffuse = std::max(glm::dot(normal, terms.to_light), 0.0f);
    const float specular_base = std::max(glm::dot(normal, terms.halfway), 0.0f);
    const float specular = terms.specular > 0.0f && specular_base > 0.0f ? specular_term(specular_base, terms) : 0.0f;
    return {terms.ambient + terms.diffuse * diffuse, specular};
}

/// Thesis eq. 3.7 with Phong: the light reaching a sample is attenuated by the transmittance towards the light, so
/// the diffuse and specular terms scale by it; the ambient term stands for light from everywhere and does not.
inline Lighting in_shadow(const Lighting& lighting, const ShadingTerms& terms, float light_transmittance) {
    return {terms.ambient + light_transmittance * (lighting.colour_scale - terms.ambient),
            light_transmittance * lighting.specular};
}

/// A shaded colour (RGB, or one grey channel as a float), clamped to [0,1].
template <class Colour>
[[gnu::always_inline]] inline Colour shade(const Colour& colour, const glm::vec3& gradient, const ShadingTerms& terms,
                                           float light_transmittance = 1.0f) {
    Lighting lighting = light(gradient, terms);
    if (light_transmittance != 1.0f) lighting = in_shadow(lighting, terms, light_transmittance);
    return glm::min(colour * lighting.colour_scale + Colour(lighting.specular), Colour(1.0f));
}

}  // namespace volren::cpu
