#pragma once
// Internal: which kernel marches a CPU frame's rays (packet_march.h decides).

#include <string>

namespace volren::cpu {

/// The packet kernel or the scalar one, and why.
struct KernelChoice {
    bool packets = false;
    int lanes = 1;            ///< rays per packet (1: the scalar kernel)
    std::string description;  ///< e.g. "packets of 8 rays (AVX2)" or "scalar (shadows are not in the packet kernel)"
};

}  // namespace volren::cpu
