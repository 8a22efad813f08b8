#include "preclassification.h"

#include "parallel.h"

namespace volren::cpu {

PreclassifiedVolume preclassify(const CpuRaycasterData& data, const ShadingTerms* terms, const LightVolume* light) {
    const std::size_t voxel_count = data.volume->voxel_count();
    const bool grey = data.classification == Classification::pre_grey;
    PreclassifiedVolume volume;
    if (grey) volume.grey.assign(voxel_count, glm::vec2(0.0f));
    else volume.rgba.assign(voxel_count, glm::vec4(0.0f));
    detail::parallel_for(std::size_t(0), voxel_count, std::size_t(1) << 14, [&](std::size_t first, std::size_t end) {
        for (std::size_t n = first; n != end; ++n) {
            const glm::vec4 base = data.base_classification(n);
            if (!(base.a > 0.0f)) continue;
            glm::vec3 colour(base);
            float light_transmittance = 1.0f;
            if (light) {
                const std::size_t i = n % data.grid.row, j = (n / data.grid.row) % data.grid.dims.y,
                                  k = n / data.grid.slice;
                light_transmittance = light->transmittance(glm::vec3(i, j, k));
            }
            if (terms) colour = shade(colour, data.gradients()[n], *terms, light_transmittance);
            else colour *= light_transmittance;
            // Wittenbrink, Malzbender & Goss 1998: store opacity-weighted colours so that
            // interpolation does not bleed colour from transparent neighbours.
            if (grey) {
                // Rec. 709 luminance of the (shaded) colour.
                const float luminance = 0.2126f * colour.r + 0.7152f * colour.g + 0.0722f * colour.b;
                volume.grey[n] = glm::vec2(luminance * base.a, base.a);
            } else {
                volume.rgba[n] = glm::vec4(colour * base.a, base.a);
            }
        }
    });
    return volume;
}

}  // namespace volren::cpu
