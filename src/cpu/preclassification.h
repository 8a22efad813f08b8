#pragma once
// Internal: Levoy's pre-classification with Wittenbrink's opacity-weighted colours.

#include "light_volume.h"
#include "raycaster_data.h"
#include "shading.h"

namespace volren::cpu {

/// Classifies (and, with terms, shades) every voxel: associated colour rgb * alpha and the voxel's opacity
/// (uncorrected; the renderer corrects per sample). terms == nullptr: unshaded. light: shadows (eq. 3.7), the
/// transmittance towards the light at each voxel attenuates its emission; nullptr: no shadows.
PreclassifiedVolume preclassify(const CpuRaycasterData& data, const ShadingTerms* terms, const LightVolume* light);

}  // namespace volren::cpu
