#pragma once
// Pre-integrated classification (Engel, Kraus & Ertl 2001): the emission-absorption integral over one ray
// segment, tabulated over the scalar at its front and back ends, for one segment length.

#include <cstddef>
#include <vector>

#include <glm/vec4.hpp>

#include <volren/transfer_function.h>

namespace volren {

class PreintegrationTable {
public:
    /// Builds a resolution x resolution table over [value_min, value_max]^2 (a degenerate range is widened to
    /// [value_min, value_min + 1]) for segments step_world long, assuming the scalar varies linearly along the
    /// segment. Entry (front, back) holds the segment's associated (opacity-weighted) colour in rgb and its opacity
    /// in a, from the exact emission-absorption slab integral (thesis eq. 3.6 over one segment), computed in double:
    /// extinction tau(s) = -ln(1 - alpha(s)) / opacity_unit_distance, colour C = int_0^D c(s(t)) tau(s(t))
    /// exp(-int_0^t tau) dt, opacity 1 - exp(-int_0^D tau dt). Not the approximation of the thesis's eq. 4.4/4.5.
    /// Stable for front == back (the integral of a constant extinction, no 0/0 quotient), alpha == 1 (finite
    /// extinction cap), and any step_world > 0 from 1e-9 to 1e9: every entry finite, rgb and a in [0,1], rgb <= a.
    /// resolution >= 2.
    PreintegrationTable(const TransferFunction1D& function, double value_min, double value_max, double step_world,
                        std::size_t resolution = 256);

    /// The entry nearest to (front, back), clamped at the borders. Inputs must be finite.
    const glm::vec4& lookup(float front, float back) const;
    /// The exact entry (n_front, n_back).
    const glm::vec4& entry(std::size_t front_index, std::size_t back_index) const;
    /// The value entry n stands for.
    double entry_value(std::size_t n) const;

    /// True when the 1D function has zero opacity for every table entry a value in [value_lo, value_hi] can map
    /// to (one extra entry on every side), so that any segment with both ends in that range contributes nothing.
    bool transparent_over(float value_lo, float value_hi) const;

    std::size_t resolution() const { return resolution_; }
    double step_world() const { return step_world_; }
    double value_min() const { return value_min_; }
    double value_max() const { return value_max_; }

private:
    std::size_t index_of(float value) const;  ///< the nearest entry, clamped (what lookup() uses)

    std::vector<glm::vec4> entries_;  ///< front fastest
    /// per value entry interval n, [entry_value(n), entry_value(n + 1)]: the 1D function's opacity is zero there
    std::vector<unsigned char> transparent_entry_;
    std::vector<std::size_t> transparent_prefix_;  ///< transparent_prefix_[n]: transparent intervals below n
    std::size_t resolution_;
    double value_min_, value_max_, step_world_;
    float index_scale_;
};

} // namespace volren
