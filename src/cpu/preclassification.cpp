#include "preclassification.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace volren::cpu {

PreclassifiedVolume preclassify(const CpuRaycasterData& data, const ShadingTerms* terms) {
    const std::size_t voxel_count = data.volume->voxel_count();
    const bool grey = data.classification == Classification::pre_grey;
    PreclassifiedVolume volume;
    if (grey) volume.grey.assign(voxel_count, glm::vec2(0.0f));
    else volume.rgba.assign(voxel_count, glm::vec4(0.0f));
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, voxel_count, 1 << 14),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                          for (std::size_t n = range.begin(); n != range.end(); ++n) {
                              const glm::vec4 base = data.base_classification(n);
                              if (!(base.a > 0.0f)) continue;
                              glm::vec3 colour(base);
                              if (terms) colour = shade(colour, data.gradients[n], *terms);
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

} // namespace volren::cpu
