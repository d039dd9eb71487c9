#include "anamorph/scan/zernike.h"

#include <cmath>

#include "anamorph/mesh/error.h"

namespace anamorph::scan {

int ZernikeCount(int max_order) { return (max_order + 1) * (max_order + 2) / 2; }

void ZernikeNm(int j, int* n, int* m) {
  int order = 0;
  while (ZernikeCount(order) <= j) ++order;
  *n = order;
  *m = 2 * j - order * (order + 2);
}

ZernikeBasis::ZernikeBasis(int max_order) : max_order_(max_order), count_(ZernikeCount(max_order)) {
  if (max_order < 0 || max_order > 40)
    throw Error("zernike max_order = " + std::to_string(max_order) + ": must be in [0, 40]");
  auto factorial = [](int k) {
    double f = 1;
    for (int i = 2; i <= k; ++i) f *= i;
    return f;
  };
  for (int j = 0; j < count_; ++j) {
    Term t;
    ZernikeNm(j, &t.n, &t.m);
    const int am = std::abs(t.m);
    t.norm = std::sqrt((t.m == 0 ? 1.0 : 2.0) * (t.n + 1));
    for (int s = (t.n - am) / 2; s >= 0; --s) {
      // R_n^m = sum_s (-1)^s (n - s)! / (s! ((n + m)/2 - s)! ((n - m)/2 - s)!) rho^(n - 2s)
      const double c = (s % 2 ? -1.0 : 1.0) * factorial(t.n - s) /
                       (factorial(s) * factorial((t.n + am) / 2 - s) * factorial((t.n - am) / 2 - s));
      t.coeff.push_back(c);  // power n - 2s, increasing as s decreases: am + 2k
    }
    terms_.push_back(std::move(t));
  }
}

void ZernikeBasis::Evaluate(double u, double v, double* z, double* dz_du, double* dz_dv) const {
  const double rho = std::hypot(u, v);
  const double c1 = rho > 0 ? u / rho : 1.0;
  const double s1 = rho > 0 ? v / rho : 0.0;
  // Powers of rho and harmonics cos(m theta), sin(m theta).
  double pw[48], cm[48], sm[48];
  pw[0] = 1;
  for (int k = 1; k <= max_order_ + 1; ++k) pw[k] = pw[k - 1] * rho;
  cm[0] = 1, sm[0] = 0;
  for (int k = 1; k <= max_order_; ++k) {
    cm[k] = cm[k - 1] * c1 - sm[k - 1] * s1;
    sm[k] = sm[k - 1] * c1 + cm[k - 1] * s1;
  }
  const bool grad = dz_du && dz_dv;
  for (int j = 0; j < count_; ++j) {
    const Term& t = terms_[j];
    const int am = std::abs(t.m);
    double r = 0, dr = 0, r_over_rho = 0;
    for (std::size_t k = 0; k < t.coeff.size(); ++k) {
      const int p = am + 2 * static_cast<int>(k);
      r += t.coeff[k] * pw[p];
      if (grad && p > 0) {
        dr += t.coeff[k] * p * pw[p - 1];
        r_over_rho += t.coeff[k] * pw[p - 1];
      }
    }
    const double T = t.m >= 0 ? cm[am] : sm[am];
    z[j] = t.norm * r * T;
    if (grad) {
      // d/dtheta of T; d/du = cos dr/drho - sin/rho d/dtheta, d/dv = sin dr/drho + cos/rho d/dtheta.
      const double dT = t.m >= 0 ? -am * sm[am] : am * cm[am];
      dz_du[j] = t.norm * (dr * T * c1 - r_over_rho * dT * s1);
      dz_dv[j] = t.norm * (dr * T * s1 + r_over_rho * dT * c1);
    }
  }
}

}  // namespace anamorph::scan
