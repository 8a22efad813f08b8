#pragma once
// Internal: Levoy's pre-classification with Wittenbrink's opacity-weighted colours.

#include "raycaster_data.h"
#include "shading.h"

namespace volren::cpu {

/// Classifies (and, with terms, shades) every voxel: associated colour rgb * alpha and the voxel's opacity
/// (uncorrected; the renderer corrects per sample). terms == nullptr: unshaded.
PreclassifiedVolume preclassify(const CpuRaycasterData& data, const ShadingTerms* terms);

} // namespace volren::cpu
