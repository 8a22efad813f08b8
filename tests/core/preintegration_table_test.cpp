#include <volren/core/preintegration_table.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

namespace volren {
namespace {

// Entries are stored as float: a double result is within half a float ulp (2^-24 relative) of its entry.
double float_tolerance(double expected, double absolute = 1e-12) {
    return absolute + std::abs(expected) * std::ldexp(1.0, -24);
}

TransferFunction1D make_tf(std::vector<TransferFunctionPoint> points, double unit_distance = 1.0) {
    TransferFunction1D tf;
    tf.points = std::move(points);
    tf.opacity_unit_distance = unit_distance;
    return tf;
}

// A function with ramps, a plateau, a zero gap and a colour change, over [0, 1].
TransferFunction1D varied_tf(double unit_distance = 1.0) {
    return make_tf({{0.0, {0.0, 0.0, 0.0}, 0.0},
                    {0.2, {1.0, 0.2, 0.1}, 0.3},
                    {0.35, {0.9, 0.9, 0.2}, 0.95},
                    {0.5, {0.1, 0.5, 1.0}, 0.4},
                    {0.6, {0.1, 0.5, 1.0}, 0.0},
                    {0.75, {0.3, 1.0, 0.3}, 0.0},
                    {0.9, {1.0, 1.0, 1.0}, 0.8}},
                   unit_distance);
}

// An independent integrator of the same segment: the midpoint rule over many steps, composited front to back.
glm::dvec4 brute_force(const TransferFunction1D& tf, double front, double back, double step, int steps) {
    const double dt = step / steps;
    double transmittance = 1.0;
    glm::dvec3 rgb(0.0);
    for (int i = 0; i < steps; ++i) {
        const glm::dvec4 sample = tf.evaluate(front + (back - front) * (i + 0.5) / steps);
        const double tau = -std::log1p(-std::min(sample.a, 1.0 - 1e-16)) / tf.opacity_unit_distance;
        const double e = std::exp(-tau * dt);
        rgb += transmittance * glm::dvec3(sample) * (1.0 - e);
        transmittance *= e;
    }
    return glm::dvec4(rgb, 1.0 - transmittance);
}

void expect_valid_entries(const PreintegrationTable& table) {
    const std::size_t n = table.resolution();
    for (std::size_t b = 0; b < n; ++b)
        for (std::size_t f = 0; f < n; ++f) {
            const glm::vec4& e = table.entry(f, b);
            ASSERT_TRUE(std::isfinite(e.r) && std::isfinite(e.g) && std::isfinite(e.b) && std::isfinite(e.a))
                << f << " " << b;
            ASSERT_GE(e.a, 0.0f);
            ASSERT_LE(e.a, 1.0f);
            for (int c = 0; c < 3; ++c) {
                ASSERT_GE(e[c], 0.0f) << f << " " << b;
                ASSERT_LE(e[c], e.a) << f << " " << b << " channel " << c;  // associated colour
            }
        }
}

TEST(PreintegrationTable, FrontEqualsBackIsTheClosedForm) {
    // A constant scalar along the segment: C = c (1 - e^(-tau D)), A = 1 - e^(-tau D), tau = -ln(1 - alpha) / L.
    const TransferFunction1D tf = varied_tf(0.7);
    const double step = 0.3;
    const PreintegrationTable table(tf, 0.0, 1.0, step);
    for (std::size_t n = 0; n < 64; ++n) {
        const glm::dvec4 rgba = tf.evaluate(table.entry_value(n));
        const double opacity = -std::expm1(std::log1p(-rgba.a) * step / 0.7);
        const glm::vec4& e = table.entry(n, n);
        EXPECT_NEAR(e.a, opacity, float_tolerance(opacity)) << n;
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(e[c], rgba[c] * opacity, float_tolerance(rgba[c] * opacity)) << n;
    }
    // A case whose answer a float holds exactly: alpha 0.75 over half a unit distance gives 1 - 0.25^0.5 = 0.5.
    const PreintegrationTable exact(make_tf({{0.0, {0.5, 0.25, 1.0}, 0.75}}), 0.0, 1.0, 0.5, 8);
    EXPECT_NEAR(exact.entry(3, 3).a, 0.5, 1e-12);
    EXPECT_NEAR(exact.entry(3, 3).r, 0.25, 1e-12);
    EXPECT_NEAR(exact.entry(3, 3).g, 0.125, 1e-12);
    EXPECT_NEAR(exact.entry(3, 3).b, 0.5, 1e-12);
}

TEST(PreintegrationTable, ConstantFunctionGivesTheConstantVolumeClosedForm) {
    // Whatever the ends, a constant function is a constant medium: A = 1 - (1 - alpha)^(D / L), C = c A.
    const TransferFunction1D tf = make_tf({{0.0, {0.2, 0.5, 0.9}, 0.3}, {1.0, {0.2, 0.5, 0.9}, 0.3}}, 2.0);
    const double step = 1.5;
    const PreintegrationTable table(tf, -3.0, 4.0, step, 32);
    const double opacity = 1.0 - std::pow(0.7, step / 2.0);
    for (std::size_t b = 0; b < 32; ++b)
        for (std::size_t f = 0; f < 32; ++f) {
            const glm::vec4& e = table.entry(f, b);
            ASSERT_NEAR(e.a, opacity, 1e-7) << f << " " << b;
            ASSERT_NEAR(e.r, 0.2 * opacity, 1e-7);
            ASSERT_NEAR(e.g, 0.5 * opacity, 1e-7);
            ASSERT_NEAR(e.b, 0.9 * opacity, 1e-7);
        }
}

TEST(PreintegrationTable, SpikeBetweenEntriesIsCaptured) {
    // Entries every 0.1; a spike of alpha 0.9 over (0.42, 0.48), narrower than one entry interval. Both ends of
    // the segment (0.4, 0.5) see alpha 0: a post-classified sample there would be empty, the integral is not.
    const glm::dvec3 colour(0.2, 0.8, 0.4);
    const TransferFunction1D tf = make_tf({{0.42, colour, 0.0}, {0.45, colour, 0.9}, {0.48, colour, 0.0}});
    const double step = 0.1;
    const PreintegrationTable table(tf, 0.0, 1.0, step, 11);
    EXPECT_EQ(table.entry(4, 4), glm::vec4(0.0f));
    EXPECT_EQ(table.entry(5, 5), glm::vec4(0.0f));
    // int over the spike of -ln(1 - alpha) ds = 0.06 * (1 - 0.1 ln(0.1) / 0.9), exactly (alpha linear).
    const double integral = 0.06 * (1.0 + 0.1 * std::log(0.1) / 0.9);
    for (auto [f, b] : {std::pair{4, 5}, std::pair{5, 4}, std::pair{3, 6}, std::pair{10, 0}}) {
        const double opacity = -std::expm1(-step / (0.1 * std::abs(b - f)) * integral);
        const glm::vec4& e = table.entry(f, b);
        EXPECT_GT(e.a, 0.0f);
        EXPECT_NEAR(e.a, opacity, 1e-7) << f << " " << b;
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(e[c], colour[c] * opacity, 1e-7) << f << " " << b;
    }
    EXPECT_EQ(table.entry(0, 4), glm::vec4(0.0f));
    EXPECT_EQ(table.entry(10, 5), glm::vec4(0.0f));
    EXPECT_TRUE(table.transparent_over(0.0f, 0.3f));   // entries 0..4 with the widening
    EXPECT_FALSE(table.transparent_over(0.0f, 0.4f));  // reaches entry 5, across the spike
    EXPECT_TRUE(table.transparent_over(0.6f, 1.0f));
    EXPECT_FALSE(table.transparent_over(0.52f, 0.52f));
}

TEST(PreintegrationTable, HalfStepsCompositeToTheFullStep) {
    // Splitting a segment in two halves of D/2 and compositing them (front over back) must give the segment of
    // length D: for front == back at every entry, and for front != back through the middle entry, since the
    // scalar is linear along the segment. Tolerance 1e-6 rather than the 1e-9 the double computation reaches for
    // front == back: the entries are floats (6e-8 relative), and three of them are composited; the largest
    // difference measured is 6e-8.
    const TransferFunction1D tf = varied_tf(0.05);
    const double step = 0.08;
    const PreintegrationTable full(tf, 0.0, 1.0, step, 41);
    const PreintegrationTable half(tf, 0.0, 1.0, step / 2, 41);
    auto over = [](const glm::vec4& front, const glm::vec4& back) {
        const glm::dvec4 f(front), b(back);
        return glm::dvec4(glm::dvec3(f) + (1.0 - f.a) * glm::dvec3(b), f.a + (1.0 - f.a) * b.a);
    };
    double worst = 0.0;
    for (std::size_t n = 0; n < 41; ++n) {
        const glm::dvec4 composed = over(half.entry(n, n), half.entry(n, n));
        for (int c = 0; c < 4; ++c) {
            EXPECT_NEAR(composed[c], full.entry(n, n)[c], 1e-6) << n << " channel " << c;
            worst = std::max(worst, std::abs(composed[c] - full.entry(n, n)[c]));
        }
    }
    for (std::size_t f = 0; f < 41; ++f)
        for (std::size_t b = f % 2; b < 41; b += 2) {
            const std::size_t m = (f + b) / 2;
            const glm::dvec4 composed = over(half.entry(f, m), half.entry(m, b));
            for (int c = 0; c < 4; ++c) {
                ASSERT_NEAR(composed[c], full.entry(f, b)[c], 1e-6) << f << " " << b << " channel " << c;
                worst = std::max(worst, std::abs(composed[c] - full.entry(f, b)[c]));
            }
        }
    std::cout << "largest difference between two halves composited and the full step: " << worst << "\n";
}

TEST(PreintegrationTable, MatchesABruteForceIntegral) {
    // Optically thick segments (alpha up to 0.95 per 0.01 world units over 0.05, optical depths up to ~15): the
    // table against the midpoint rule with 20000 steps (itself within 1e-8 here; 4000 steps would be off by 1e-6
    // near alpha 0.95). 1e-6 is about twenty times the largest difference measured, 5e-8, which is mostly the
    // float the entries are stored in.
    const TransferFunction1D tf = varied_tf(0.01);
    const double step = 0.05;
    const std::size_t n = 25;
    const PreintegrationTable table(tf, 0.0, 1.0, step, n);
    double worst = 0.0;
    for (std::size_t b = 0; b < n; ++b)
        for (std::size_t f = 0; f < n; ++f) {
            const glm::dvec4 expected = brute_force(tf, table.entry_value(f), table.entry_value(b), step, 20000);
            for (int c = 0; c < 4; ++c) {
                ASSERT_NEAR(table.entry(f, b)[c], expected[c], 1e-6) << f << " " << b << " channel " << c;
                worst = std::max(worst, std::abs(table.entry(f, b)[c] - expected[c]));
            }
        }
    std::cout << "largest difference from the brute-force integral: " << worst << "\n";
}

TEST(PreintegrationTable, ConvergesWhenTheCellCountDoubles) {
    // A table with 2n - 1 entries has twice the cells between the entries it shares with an n-entry table
    // (entry k there is entry 2k here): the shared entries must agree to 1e-4.
    for (double step : {0.01, 0.05, 0.5}) {
        const TransferFunction1D tf = varied_tf(0.01);
        const PreintegrationTable coarse(tf, 0.0, 1.0, step, 33);
        const PreintegrationTable fine(tf, 0.0, 1.0, step, 65);
        for (std::size_t b = 0; b < 33; ++b)
            for (std::size_t f = 0; f < 33; ++f)
                for (int c = 0; c < 4; ++c)
                    ASSERT_NEAR(coarse.entry(f, b)[c], fine.entry(2 * f, 2 * b)[c], 1e-4)
                        << "step " << step << " " << f << " " << b << " channel " << c;
    }
}

TEST(PreintegrationTable, ExtremeStepsStayFiniteAndOrdered) {
    const TransferFunction1D tf = varied_tf(1.0);
    for (double step : {1e-9, 1e-5, 1.0, 1e5, 1e9}) {
        SCOPED_TRACE(testing::Message() << "step " << step);
        const PreintegrationTable table(tf, 0.0, 1.0, step);
        expect_valid_entries(table);
    }
    // Tiny steps keep tiny opacities: alpha 1e-6 over 1e-9 unit distances is about 1e-15, not 0.
    const PreintegrationTable faint(make_tf({{0.0, {1, 1, 1}, 1e-6}}), 0.0, 1.0, 1e-9, 8);
    const double expected = -std::expm1(std::log1p(-1e-6) * 1e-9);
    EXPECT_NEAR(faint.entry(2, 2).a, expected, expected * 1e-6);
    EXPECT_NEAR(faint.entry(2, 6).a, expected, expected * 1e-6);
    // Huge steps through any opacity at all are opaque, and the colour is the first colour met.
    const PreintegrationTable thick(tf, 0.0, 1.0, 1e9, 64);
    EXPECT_EQ(thick.entry(20, 20).a, 1.0f);
    EXPECT_EQ(thick.entry(20, 40).a, 1.0f);
    const glm::dvec4 first = tf.evaluate(thick.entry_value(20));
    EXPECT_NEAR(thick.entry(20, 40).r, first.r, 1e-4);
    EXPECT_NEAR(thick.entry(20, 40).g, first.g, 1e-4);
}

TEST(PreintegrationTable, AlphaExactlyZeroAndOne) {
    for (double step : {1e-9, 1.0, 1e9}) {
        SCOPED_TRACE(testing::Message() << "step " << step);
        const PreintegrationTable clear(make_tf({{0.0, {1, 1, 1}, 0.0}, {1.0, {1, 0, 0}, 0.0}}), 0.0, 1.0, step, 16);
        for (std::size_t b = 0; b < 16; ++b)
            for (std::size_t f = 0; f < 16; ++f)
                ASSERT_EQ(clear.entry(f, b), glm::vec4(0.0f));
        EXPECT_TRUE(clear.transparent_over(-1e30f, 1e30f));

        // alpha == 1: opaque for any step (the finite extinction cap), colour the colour met first.
        const PreintegrationTable opaque(make_tf({{0.0, {0, 0, 0}, 1.0}, {1.0, {1, 1, 1}, 1.0}}), 0.0, 1.0, step, 16);
        expect_valid_entries(opaque);
        for (std::size_t b = 0; b < 16; ++b)
            for (std::size_t f = 0; f < 16; ++f) {
                ASSERT_EQ(opaque.entry(f, b).a, 1.0f) << f << " " << b;
                ASSERT_NEAR(opaque.entry(f, b).r, opaque.entry_value(f), 1e-6) << f << " " << b;
            }
        EXPECT_FALSE(opaque.transparent_over(0.5f, 0.5f));

        // A ramp reaching alpha == 1 at one point (an integrable singularity of the extinction) stays finite.
        const PreintegrationTable ramp(make_tf({{0.0, {1, 1, 1}, 0.0}, {0.5, {1, 0, 0}, 1.0}, {1.0, {0, 0, 1}, 0.0}}),
                                       0.0, 1.0, step, 16);
        expect_valid_entries(ramp);
    }
}

TEST(PreintegrationTable, ColourNeverExceedsOpacity) {
    std::mt19937 random(12345);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int trial = 0; trial < 20; ++trial) {
        std::vector<TransferFunctionPoint> points;
        double value = -0.2;
        for (int p = 0; p < 8; ++p) {
            value += 0.2 * unit(random);
            const double alpha = trial % 3 == 0 && p % 2 == 0 ? 1.0 : unit(random) * unit(random);
            points.push_back({value, {unit(random), unit(random), unit(random)}, alpha});
        }
        SCOPED_TRACE(testing::Message() << "trial " << trial);
        const double step = std::pow(10.0, -9.0 + 18.0 * unit(random));
        const PreintegrationTable table(make_tf(points, 0.01 + unit(random)), 0.0, 1.0, step, 48);
        expect_valid_entries(table);
    }
}

TEST(PreintegrationTable, EntriesInATransparentRangeAreExactlyZero) {
    // Alpha zero over [0.3, 0.6] only (zero-alpha points at both ends, a zero-alpha point inside), and a hard
    // step at 0.8 back to zero.
    const TransferFunction1D tf = make_tf({{0.0, {1, 0, 0}, 0.5},
                                           {0.3, {0, 1, 0}, 0.0},
                                           {0.45, {1, 1, 1}, 0.0},
                                           {0.6, {0, 0, 1}, 0.0},
                                           {0.8, {0, 0, 1}, 0.6},
                                           {0.8, {0, 0, 1}, 0.0}},
                                          0.1);
    const std::size_t n = 41;
    const PreintegrationTable table(tf, 0.0, 1.0, 0.05, n);
    int transparent_ranges = 0, opaque_ranges = 0;
    for (std::size_t lo = 0; lo < n; ++lo)
        for (std::size_t hi = lo; hi < n; ++hi) {
            const float value_lo = static_cast<float>(table.entry_value(lo));
            const float value_hi = static_cast<float>(table.entry_value(hi));
            const bool claimed = table.transparent_over(value_lo, value_hi);
            const std::size_t first = lo > 0 ? lo - 1 : 0, last = std::min(hi + 1, n - 1);
            bool all_zero = true;
            for (std::size_t b = first; b <= last; ++b)
                for (std::size_t f = first; f <= last; ++f) {
                    const glm::vec4& e = table.entry(f, b);
                    if (claimed) {
                        ASSERT_EQ(e, glm::vec4(0.0f)) << lo << " " << hi << ": " << f << " " << b;
                    }
                    if (e != glm::vec4(0.0f)) all_zero = false;
                }
            // Determined analytically, so not merely conservative: at this step it is exact, apart from the
            // hard step at 0.8, whose left-hand opacity makes [0.8, ...] count as not transparent.
            if (lo != 33) {
                EXPECT_EQ(claimed, all_zero) << lo << " " << hi;
            }
            (claimed ? transparent_ranges : opaque_ranges)++;
        }
    EXPECT_GT(transparent_ranges, 0);
    EXPECT_GT(opaque_ranges, 0);
    EXPECT_TRUE(table.transparent_over(0.33f, 0.57f));
    EXPECT_FALSE(table.transparent_over(0.31f, 0.57f));  // entry 12 (0.3) widened to 11 (0.275): alpha > 0
    EXPECT_TRUE(table.transparent_over(0.85f, 1.0f));
}

TEST(PreintegrationTable, LookupIsNearestAndClamped) {
    const PreintegrationTable table(varied_tf(), 0.0, 1.0, 0.5, 11);
    EXPECT_EQ(&table.lookup(0.34f, 0.66f), &table.entry(3, 7));
    EXPECT_EQ(&table.lookup(0.36f, 0.64f), &table.entry(4, 6));
    EXPECT_EQ(&table.lookup(-5.0f, 7.0f), &table.entry(0, 10));
    EXPECT_EQ(&table.lookup(7.0f, -5.0f), &table.entry(10, 0));
    EXPECT_DOUBLE_EQ(table.entry_value(3), 0.3);
    const PreintegrationTable widened(varied_tf(), 2.0, 2.0, 0.5, 4);
    EXPECT_EQ(widened.value_max(), 3.0);
    EXPECT_EQ(widened.step_world(), 0.5);
}

TEST(PreintegrationTable, Resolution256BuildTime) {
    // Not a benchmark, a guard against a pathologically slow build: the renderer rebuilds the table whenever the
    // function or the step changes. Measured and printed; the bound leaves room for a loaded machine.
    const TransferFunction1D tf = varied_tf(0.5);
    const PreintegrationTable warm_up(tf, 0.0, 1.0, 0.5, 64);
    const auto start = std::chrono::steady_clock::now();
    const PreintegrationTable table(tf, 0.0, 1.0, 0.5, 256);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cout << "256 x 256 pre-integration table built in " << seconds << " s\n";
    RecordProperty("build_seconds", std::to_string(seconds));
    EXPECT_LT(seconds, 1.0);
    // The table it built is the right one, not just a fast one.
    const glm::dvec4 expected = brute_force(tf, table.entry_value(40), table.entry_value(200), 0.5, 20000);
    EXPECT_NEAR(table.entry(40, 200).a, expected.a, 1e-5);
    EXPECT_NEAR(table.entry(40, 200).r, expected.r, 1e-5);
}

}  // namespace
}  // namespace volren

namespace volren {
namespace {

// A one-value-wide opacity spike (alpha 0.8 at its centre, white to orange to white) over a [0, 255] range with the
// default 256 entries, one value apart: the spike fits between two entries wherever it is placed.
TransferFunction1D spike_tf(double centre) {
    return make_tf({{0, {1, 1, 1}, 0.0},
                    {centre - 0.5, {1, 1, 1}, 0.0},
                    {centre, {1.0, 0.3, 0.1}, 0.8},
                    {centre + 0.5, {1, 1, 1}, 0.0},
                    {255, {1, 1, 1}, 0.0}});
}

// Issue 14: the nearest entry quantises a segment's ends to 1/255 of the range, which at step 1 errs up to 0.21 on
// such a spike. segment() against the brute-force integral for segments of every length ending anywhere (inside the
// spike too), for spikes anywhere between entries, and for partial segments.
TEST(PreintegrationTableSegment, MeetsTheBruteForceIntegralOnSpikesBetweenEntries) {
    std::mt19937 random(14);
    double worst = 0.0, worst_opacity = 0.0, worst_nearest = 0.0;
    for (double offset : {0.0, 0.13, 0.37, 0.5, 0.81}) {
        const double centre = 100.5 + offset;
        const TransferFunction1D tf = spike_tf(centre);
        const PreintegrationTable table(tf, 0.0, 255.0, 1.0);
        std::uniform_real_distribution<double> end(centre - 6.0, centre + 6.0), fraction(0.05, 1.0);
        for (int n = 0; n < 3000; ++n) {
            const float front = static_cast<float>(end(random));
            const float back = n % 7 == 0 ? front : static_cast<float>(end(random));
            const float length = n % 3 == 0 ? static_cast<float>(fraction(random)) : 1.0f;
            const glm::dvec4 expected = brute_force(tf, front, back, length, 20000);
            const glm::vec4 got = table.segment(front, back, length);
            const glm::vec4 nearest = table.lookup(front, back);
            for (int c = 0; c < 4; ++c) {
                double& worst_here = c == 3 ? worst_opacity : worst;
                worst_here = std::max(worst_here, std::abs(got[c] - expected[c]));
                // The nearest entry is only the full step's.
                if (length == 1.0f) worst_nearest = std::max(worst_nearest, std::abs(nearest[c] - expected[c]));
                // The target, 0.005. Opacity: the antiderivative's shape inside the fine cell that holds a
                // control point rounds its kink (measured up to 0.0044 at the spike's foot and peak). Colour: the
                // order of colours inside each of the segment's four parts (self-attenuation) is kept only to first
                // order, and the entries' correction cannot resolve a spike narrower than one entry: measured up to
                // 0.0044. The nearest entry errs 0.79 here.
                ASSERT_LE(std::abs(got[c] - expected[c]), 0.005)
                    << "spike at " << centre << " segment " << front << " -> " << back << " length " << length
                    << " channel " << c << ": " << got[c] << " for " << expected[c];
            }
        }
    }
    std::cout << "segment(): largest colour error " << worst << ", opacity error " << worst_opacity
              << "; the nearest entry's " << worst_nearest << "\n";
    RecordProperty("max_abs_error_colour", std::to_string(worst));
    RecordProperty("max_abs_error_opacity", std::to_string(worst_opacity));
    RecordProperty("nearest_entry_max_abs_error", std::to_string(worst_nearest));
    EXPECT_GT(worst_nearest, 0.05) << "the case must be one the nearest entry gets wrong";
}

// Thick segments (optical depths up to ~15) between arbitrary values of a function with ramps, a plateau, a gap
// and colour changes, at the default 256 entries, against the brute-force integral.
TEST(PreintegrationTableSegment, MeetsTheBruteForceIntegralBetweenEntries) {
    const TransferFunction1D tf = varied_tf(0.01);
    const double step = 0.05;
    const PreintegrationTable table(tf, 0.0, 1.0, step);
    std::mt19937 random(15);
    std::uniform_real_distribution<double> end(0.0, 1.0);
    double worst_opacity = 0.0, worst_colour = 0.0;
    for (int n = 0; n < 4000; ++n) {
        const float front = static_cast<float>(end(random));
        const float back = n % 5 == 0 ? static_cast<float>(std::clamp(front + 0.01 * (end(random) - 0.5), 0.0, 1.0))
                                      : static_cast<float>(end(random));
        const glm::dvec4 expected = brute_force(tf, front, back, step, 20000);
        const glm::vec4 got = table.segment(front, back);
        worst_opacity = std::max(worst_opacity, std::abs(got.a - expected.a));
        for (int c = 0; c < 3; ++c)
            worst_colour = std::max(worst_colour, std::abs(got[c] - expected[c]));
        // Opacity: the antiderivative's interpolation (measured below 1e-7); colour: the interpolated
        // self-attenuation correction over optical depths up to 15 (measured up to 1.7e-3).
        ASSERT_NEAR(got.a, expected.a, 1e-4) << front << " -> " << back;
        for (int c = 0; c < 3; ++c)
            ASSERT_NEAR(got[c], expected[c], 3e-3) << front << " -> " << back << " " << c;
    }
    std::cout << "segment(): largest opacity error " << worst_opacity << ", colour " << worst_colour << "\n";
}

TEST(PreintegrationTableSegment, ZeroLengthIsTransparentAndOpaqueRangesAreOpaque) {
    const TransferFunction1D opaque = make_tf({{0, {1, 1, 1}, 1.0}, {255, {1, 1, 1}, 1.0}});
    const PreintegrationTable table(opaque, 0.0, 255.0, 0.3);
    EXPECT_EQ(table.segment(100.0f, 100.0f, 0.0f), glm::vec4(0.0f)) << "length 0 contributes nothing";
    EXPECT_EQ(table.segment(100.0f, 100.0f), glm::vec4(1.0f));
    EXPECT_EQ(table.segment(10.0f, 200.0f, 1e-6f), glm::vec4(1.0f)) << "alpha 1 is opaque over any length";
    const PreintegrationTable faint(make_tf({{0, {1, 1, 1}, 1e-9}, {255, {1, 1, 1}, 1e-9}}), 0.0, 255.0, 0.3);
    const glm::vec4 e = faint.segment(3.0f, 250.0f);
    EXPECT_NEAR(e.a, 0.3e-9, 1e-15);
    EXPECT_NEAR(e.r, 0.3e-9, 1e-15);
}

}  // namespace
}  // namespace volren
