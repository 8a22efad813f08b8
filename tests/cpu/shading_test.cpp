// The specular table that replaces powf in the CPU raycaster's Blinn-Phong: how far it is from the exact term.
#include <cmath>

#include <gtest/gtest.h>

#include "shading.h"

namespace volren::cpu {
namespace {

double largest_table_error(double shininess) {
    PhongShading phong;
    phong.specular = 1.0;
    phong.shininess = shininess;
    const ShadingTerms terms = make_shading_terms(phong, glm::dvec3(0, 0, -1));
    double largest = 0.0;
    for (int n = 1; n <= 100000; ++n) {
        const float x = static_cast<float>(n / 100000.0);
        largest = std::max(largest, std::abs(specular_term(x, terms) - std::pow(static_cast<double>(x), shininess)));
    }
    return largest;
}

TEST(SpecularTable, CloseToTheExactPowerForTypicalShininess) {
    EXPECT_LT(largest_table_error(1.0), 1e-6);
    EXPECT_LT(largest_table_error(5.0), 1e-5);
    EXPECT_LT(largest_table_error(20.0), 1e-5);
    EXPECT_LT(largest_table_error(30.0), 2e-5);
}

TEST(SpecularTable, BoundedForSharpHighlights) {
    EXPECT_LT(largest_table_error(128.0), 3e-4);
    EXPECT_LT(largest_table_error(256.0), 1e-3);   // the table's last shininess: still below 1/255
    EXPECT_LT(largest_table_error(1000.0), 1e-5);  // beyond it, powf itself
}

TEST(SpecularTable, EndsAreExact) {
    PhongShading phong;
    phong.specular = 0.3;
    phong.shininess = 20.0;
    const ShadingTerms terms = make_shading_terms(phong, glm::dvec3(0, 0, -1));
    EXPECT_FLOAT_EQ(specular_term(1.0f, terms), 0.3f);
    EXPECT_FLOAT_EQ(specular_term(1.5f, terms), 0.3f);  // rounding past 1 stays at the end
    EXPECT_LT(specular_term(1e-7f, terms), 1e-30f);
}

TEST(SpecularTable, LightingUsesIt) {
    PhongShading phong;
    phong.shininess = 20.0;
    const ShadingTerms terms = make_shading_terms(phong, glm::dvec3(0, 0, -1));  // headlight along -z
    // A normal tilted by 20 degrees from the half vector (+z): the exact Blinn-Phong term.
    const double angle = 20.0 * 3.14159265358979 / 180.0;
    const glm::vec3 gradient(-std::sin(angle), 0.0, -std::cos(angle));  // normal = -gradient
    const Lighting lighting = light(gradient, terms);
    EXPECT_NEAR(lighting.specular, 0.3 * std::pow(std::cos(angle), 20.0), 1e-5);
    EXPECT_NEAR(lighting.colour_scale, 0.2 + 0.7 * std::cos(angle), 1e-5);
}

}  // namespace
}  // namespace volren::cpu
