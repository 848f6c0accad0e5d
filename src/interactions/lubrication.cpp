// Bare leading-order resistance coefficients (docs/method.md section 2.2, from Jeffrey & Onishi 1984 and
// Jeffrey 1992). The JO/Jeffrey dimensional prefactors 3 pi eta (a_a+a_b), pi eta (a_a+a_b)^2,
// pi eta (a_a+a_b)^3 and (5/6) pi eta (a_a+a_b)^3 are divided by 6 pi eta.
#include <string>

#include "jamflow/interactions/lubrication.hpp"

namespace jamflow::interactions {

namespace {

// The lambda functions of the table in docs/method.md section 2.2 (JO's g1, g2, g4, g5), p = 1 + lambda.
double g1_XA(double l) { return 2.0 * l * l / std::pow(1.0 + l, 3); }
double g2_YA(double l) { return (4.0 / 15.0) * l * (2.0 + l + 2.0 * l * l) / std::pow(1.0 + l, 3); }
double g2_YB(double l) { return -0.2 * l * (4.0 + l) / std::pow(1.0 + l, 2); }
double g2_YC(double l) { return 0.4 * l / (1.0 + l); }
double g4_YC(double l) { return 0.8 * l * l / std::pow(1.0 + l, 4); }
double g1_XG(double l) { return 3.0 * l * l / std::pow(1.0 + l, 3); }
double g2_YG(double l) { return 0.1 * l * (4.0 - l + 7.0 * l * l) / std::pow(1.0 + l, 3); }
double g2_YH(double l) { return 0.1 * l * (2.0 - l) / std::pow(1.0 + l, 2); }
double g5_YH(double l) { return 0.05 * l * l * (1.0 + 7.0 * l) / std::pow(1.0 + l, 2); }
double g1_XM(double l) { return 1.2 * l * l / std::pow(1.0 + l, 3); }
double g4_XM(double l) { return 1.2 * l * l * l / std::pow(1.0 + l, 3); }
double g2_YM(double l) { return 0.24 * l * (1.0 - l + 4.0 * l * l) / std::pow(1.0 + l, 3); }
double g5_YM(double l) { return 0.06 * l * l * (7.0 - 10.0 * l + 7.0 * l * l) / std::pow(1.0 + l, 3); }

struct PairSizes {
  double ai, aj, lam, p, as;
};

// A-type pattern: [a_i g(l), -(a_s/2)(2/p) g(l), same as 12, a_j g(1/l)]  (XA, YA).
std::array<double, 4> translation_pattern(const PairSizes& z, double (*g)(double)) {
  const double off = -(z.as / 2.0) * (2.0 / z.p) * g(z.lam);
  return {z.ai * g(z.lam), off, off, z.aj * g(1.0 / z.lam)};
}

// B/G pattern: [(2/3)a_i^2 g(l), (a_s^2/6)(-4/p^2) g(l), (a_s^2/6)(4 l^2/p^2) g(1/l), -(2/3)a_j^2 g(1/l)].
std::array<double, 4> coupling_pattern(const PairSizes& z, double (*g)(double)) {
  const double as2 = z.as * z.as / 6.0, p2 = z.p * z.p;
  return {(2.0 / 3.0) * z.ai * z.ai * g(z.lam), as2 * (-4.0 / p2) * g(z.lam),
          as2 * (4.0 * z.lam * z.lam / p2) * g(1.0 / z.lam), -(2.0 / 3.0) * z.aj * z.aj * g(1.0 / z.lam)};
}

}  // namespace

ResistanceCoefficients bare_coefficients(double ai, double aj) {
  if (!(ai > 0.0) || !(aj > 0.0)) {
    throw std::invalid_argument("bare_coefficients: radii a_i, a_j must be > 0 (got " + std::to_string(ai) + ", " +
                                std::to_string(aj) + ")");
  }
  const PairSizes z{ai, aj, aj / ai, 1.0 + aj / ai, ai + aj};
  const double il = 1.0 / z.lam, as3 = z.as * z.as * z.as, p3 = z.p * z.p * z.p;
  const double ai3 = ai * ai * ai, aj3 = aj * aj * aj;
  ResistanceCoefficients c;
  c.XA = translation_pattern(z, g1_XA);
  c.YA = translation_pattern(z, g2_YA);
  c.YB = coupling_pattern(z, g2_YB);
  c.XG = coupling_pattern(z, g1_XG);
  c.YG = coupling_pattern(z, g2_YG);
  const double yc12 = (as3 / 6.0) * g4_YC(z.lam);
  c.YC = {(4.0 / 3.0) * ai3 * g2_YC(z.lam), yc12, yc12, (4.0 / 3.0) * aj3 * g2_YC(il)};
  c.YH = {(4.0 / 3.0) * ai3 * g2_YH(z.lam), (as3 / 6.0) * (8.0 / p3) * g5_YH(z.lam),
          (as3 / 6.0) * (8.0 * z.lam * z.lam * z.lam / p3) * g5_YH(il), (4.0 / 3.0) * aj3 * g2_YH(il)};
  const double xm12 = (5.0 * as3 / 36.0) * (8.0 / p3) * g4_XM(z.lam);
  c.XM = {(10.0 / 9.0) * ai3 * g1_XM(z.lam), xm12, xm12, (10.0 / 9.0) * aj3 * g1_XM(il)};
  const double ym12 = (5.0 * as3 / 36.0) * (8.0 / p3) * g5_YM(z.lam);
  c.YM = {(10.0 / 9.0) * ai3 * g2_YM(z.lam), ym12, ym12, (10.0 / 9.0) * aj3 * g2_YM(il)};
  return c;
}

}  // namespace jamflow::interactions
