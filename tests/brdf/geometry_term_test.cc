#include "ctfit/brdf/geometry_term.h"

#include <gtest/gtest.h>

namespace ctfit {
namespace {

TEST(BlinnG, IsOneAtNormalIncidence) {
  // n = l = v = h: Gm = Gs = 2.
  EXPECT_DOUBLE_EQ(BlinnG(1.0, 1.0, 1.0, 1.0), 1.0);
}

TEST(BlinnG, IsOneWhenNeitherMaskingNorShadowingBites) {
  // n.h = 0.95, n.l = n.v = 0.8, h.l = 0.9: Gm = Gs = 2*0.95*0.8/0.9 = 1.689 > 1.
  EXPECT_DOUBLE_EQ(BlinnG(0.95, 0.8, 0.8, 0.9), 1.0);
}

TEST(BlinnG, IsTheMaskingTermWhenTheLightGrazes) {
  // n.l = 0.2 < n.v = 0.9: Gm = 2*0.9*0.2/0.8 = 0.45 is the smallest.
  EXPECT_NEAR(BlinnG(0.9, 0.2, 0.9, 0.8), 0.45, 1e-15);
}

TEST(BlinnG, IsTheShadowingTermWhenTheViewGrazes) {
  // n.v = 0.1 < n.l = 0.9: Gs = 2*0.9*0.1/0.8 = 0.225.
  EXPECT_NEAR(BlinnG(0.9, 0.9, 0.1, 0.8), 0.225, 1e-15);
}

TEST(BlinnG, StaysInUnitIntervalAndIsSymmetricInLightAndView) {
  for (double nh = 0.05; nh <= 1.0; nh += 0.1) {
    for (double nl = 0.05; nl <= 1.0; nl += 0.1) {
      for (double nv = 0.05; nv <= 1.0; nv += 0.1) {
        for (double hl = 0.05; hl <= 1.0; hl += 0.1) {
          const double g = BlinnG(nh, nl, nv, hl);
          EXPECT_GE(g, 0.0);
          EXPECT_LE(g, 1.0);
          EXPECT_DOUBLE_EQ(g, BlinnG(nh, nv, nl, hl));
        }
      }
    }
  }
}

TEST(BlinnG, IsZeroForDegenerateGeometry) {
  EXPECT_EQ(BlinnG(0.0, 0.5, 0.5, 0.5), 0.0);
  EXPECT_EQ(BlinnG(0.5, -0.1, 0.5, 0.5), 0.0);
  EXPECT_EQ(BlinnG(0.5, 0.5, 0.0, 0.5), 0.0);
  EXPECT_EQ(BlinnG(0.5, 0.5, 0.5, 0.0), 0.0);
}

}  // namespace
}  // namespace ctfit
