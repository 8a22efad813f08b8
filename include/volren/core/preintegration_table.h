#pragma once
// Pre-integrated classification (Engel, Kraus & Ertl 2001): the emission-absorption integral over one ray
// segment, tabulated over the scalar at its front and back ends, for one segment length.

#include <cstddef>
#include <vector>

#include <glm/vec4.hpp>

#include <volren/core/table_index.h>
#include <volren/core/transfer_function.h>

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

    /// The entry nearest to (front, back), clamped at the borders. Inputs must be finite. (What the tables of
    /// Engel et al. 2001 give; segment() is the accurate evaluation the renderers use.)
    const glm::vec4& lookup(float front, float back) const;

    /// The segment from scalar `front` to `back` (finite; clamped to the table's range), `length_fraction` (in
    /// [0, 1]) of step_world long, without quantising its ends to the table's entries:
    ///  - opacity 1 - exp(-D / |s_b - s_f| * int tau ds) exactly from the antiderivative of the extinction
    ///    (Lum, Wilson & Ma 2004, "High-quality lighting and efficient pre-integration"), tabulated finely
    ///    (integral_intervals) and interpolated linearly; any length, so a partial segment needs no shortening
    ///    and one of length 0 is exactly transparent;
    ///  - associated colour = opacity times the segment's mean colour: the extinction-weighted mean colour from
    ///    the antiderivative of colour x extinction (exact without self-attenuation inside the segment), plus the
    ///    self-attenuation's correction, the exact table's mean colour minus that one, interpolated bilinearly
    ///    between the resolution x resolution entries per entry the segment spans (colour_correction) and
    ///    multiplied by the entries this one spans: zero for a constant scalar, exact at the entries.
    /// A segment through a fully opaque value range (alpha = 1 over an interval) is opaque.
    glm::vec4 segment(float front, float back, float length_fraction = 1.0f) const;
    /// Intervals of the fine 1D antiderivatives over the value range.
    static constexpr std::size_t integral_intervals = 16384;
    /// The parts a segment's colour is composited from (pieces(); glray's shader reads it as PREINTEGRATION_PIECES).
    /// Measured on a one-value spike at step 1 voxel, rays changing the scalar by ~1 value per step
    /// (tests/cpu/pipelines_test.cpp), the largest pixel error against the brute-force integral is 0.0056 with 2
    /// parts, 0.0022 with 4 and 1.6e-4 with 16 (this constant changed, `pipelines_test --gtest_filter='*Anywhere*'`
    /// rerun); each part costs one more antiderivative look-up.
    static constexpr int segment_pieces = 4;
    /// The exact entry (n_front, n_back).
    const glm::vec4& entry(std::size_t front_index, std::size_t back_index) const;
    /// The value entry n stands for.
    double entry_value(std::size_t n) const;

    /// True when the 1D function has zero opacity for every table entry a value in [value_lo, value_hi] can map
    /// to (one extra entry on every side), so that any segment with both ends in that range contributes nothing.
    bool transparent_over(float value_lo, float value_hi) const;

    std::size_t resolution() const { return resolution_; }
    double step_world() const { return step_world_; }
    /// step_world / opacity_unit_distance: a segment's optical depth per unit mean extinction.
    double depth_per_extinction() const { return depth_per_extinction_; }
    double value_min() const { return value_min_; }
    double value_max() const { return value_max_; }
    /// The mapping lookup() applies to the front and back values, for the shaders.
    TableIndex index_mapping() const {
        return {static_cast<float>(value_min_), index_scale_, static_cast<float>(resolution_ - 1)};
    }

    /// The fine antiderivatives at node n (n <= integral_intervals), from the range's low end, in units of the
    /// normalised value u = (s - value_min) / (value_max - value_min): extinction int tau du (tau = -ln(1 - alpha),
    /// per opacity_unit_distance), colour x extinction int c tau du, and for the opaque ranges (alpha = 1 over an
    /// interval, infinite tau) their width and int c du. Exposed for the GL renderers, which upload them.
    struct IntegralNode {
        double extinction = 0.0;
        glm::dvec3 colour_extinction{0.0};
        double opaque = 0.0;
        glm::dvec3 opaque_colour{0.0};
        /// The shape of (extinction, colour x extinction) inside the cell after this node: at fraction t of the
        /// cell the antiderivative has reached t + shape (t^2 - t) of the cell's integral (the integrand linear
        /// between its point values at the two nodes, tau capped at 64).
        glm::dvec4 shape{0.0};
    };
    const std::vector<IntegralNode>& integral_nodes() const { return nodes_; }
    /// The self-attenuation correction of the mean colour at entry (front, back) per entry spanned, i.e. divided
    /// by back_index - front_index (on the diagonal: the mean of its neighbours), see segment().
    const glm::vec3& colour_correction(std::size_t front_index, std::size_t back_index) const {
        return correction_[back_index * resolution_ + front_index];
    }

private:
    std::size_t index_of(float value) const;  ///< the nearest entry, clamped (what lookup() uses)
    /// The mean colour and the mean extinction per opacity_unit_distance (infinite: opaque) of the segment between
    /// two positions, from the antiderivatives.
    struct SegmentMeans {
        glm::dvec3 colour;
        double extinction;
        bool opaque;
    };
    /// The antiderivatives at a node position (in [0, integral_intervals]).
    struct Position {
        double node;
        std::size_t cell;
        glm::dvec4 integral;  ///< (extinction, colour x extinction)
        glm::dvec4 opaque;    ///< (width, colour x width) of the opaque ranges
    };
    Position position(double node) const;
    SegmentMeans between(const Position& a, const Position& b) const;
    /// The segment's associated colour and opacity from the antiderivatives alone: a few equal parts, each with its
    /// exact opacity and mean colour, composited front to back (depth_per_extinction: length / unit distance).
    glm::dvec4 pieces(double node_front, double node_back, double depth_per_extinction) const;
    void build_integrals(const std::vector<TransferFunctionPoint>& points);

    std::vector<IntegralNode> nodes_;
    std::vector<glm::vec3> correction_;  ///< front fastest, like entries_

    std::vector<glm::vec4> entries_;  ///< front fastest
    /// per value entry interval n, [entry_value(n), entry_value(n + 1)]: the 1D function's opacity is zero there
    std::vector<unsigned char> transparent_entry_;
    std::vector<std::size_t> transparent_prefix_;  ///< transparent_prefix_[n]: transparent intervals below n
    std::size_t resolution_;
    double value_min_, value_max_, step_world_;
    double depth_per_extinction_ = 0.0;  ///< step_world / opacity_unit_distance
    float index_scale_;
};

}  // namespace volren
