// Pre-classification's per-sample opacity correction 1 - (1 - a)^k (src/cpu/raycaster_data.h, OpacityRatio)
// against the closed form computed in long double here, for step ratios below and above 1 and opacities up to
// 1 - 1e-6, where the table it replaced was off by up to 0.32 (k = 1/16, a = 0.9999: 0.756 for 0.438).
#include <cmath>

#include <gtest/gtest.h>

#include "raycaster_data.h"

namespace volren::cpu {
namespace {

// 1 - (1 - a)^k in long double, as -expm1(k log1p(-a)): the literal form would cancel for tiny a.
long double closed_form(float alpha, double k) {
    return -std::expm1(static_cast<long double>(static_cast<float>(k)) * std::log1p(-static_cast<long double>(alpha)));
}

TEST(OpacityRatio, MeetsTheClosedFormUpToOpaque) {
    for (double k : {1.0 / 16.0, 0.25, 0.5, 2.0}) {
        const OpacityRatio ratio(k);
        double worst = 0.0;
        // Opacities spread over the whole range, denser towards both ends, and right below 1.
        for (int n = 1; n <= 20000; ++n) {
            const double t = n / 20001.0;
            for (float alpha :
                 {static_cast<float>(t), static_cast<float>(t * t * t), static_cast<float>(1.0 - t * t * t)}) {
                if (!(alpha > 0.0f) || alpha > 1.0f - 1e-6f) continue;
                const long double exact = closed_form(alpha, k);
                const double error =
                    std::abs(static_cast<double>(ratio.corrected(alpha) - exact)) / static_cast<double>(exact);
                worst = std::max(worst, error);
                // log1pf, a float product and expm1f, each within an ulp or two: 1e-6 relative leaves a factor 4.
                ASSERT_LE(error, 1e-6) << "k " << k << " alpha " << alpha;
            }
        }
        for (float alpha : {0.9999f, 1.0f - 1e-6f, 1e-9f, 1e-30f}) {
            const long double exact = closed_form(alpha, k);
            EXPECT_NEAR(ratio.corrected(alpha) / exact, 1.0L, 1e-6L) << "k " << k << " alpha " << alpha;
        }
        EXPECT_EQ(ratio.corrected(1.0f), 1.0f) << "opaque stays opaque";
        RecordProperty("max_relative_error_k_" + std::to_string(k), std::to_string(worst));
    }
}

}  // namespace
}  // namespace volren::cpu
