#include "anamorph/scan/legendre.h"

#include <cmath>
#include <string>

#include "anamorph/mesh/error.h"

namespace anamorph::scan {
namespace {

constexpr int kMaxOrder = 40;

// P_0..P_n and their derivatives at x by the three-term recurrence
// (k + 1) P_{k+1} = (2k + 1) x P_k - k P_{k-1}, P'_{k+1} = P'_{k-1} + (2k + 1) P_k.
void Legendre(int n, double x, double* p, double* dp) {
  p[0] = 1, dp[0] = 0;
  if (n == 0) return;
  p[1] = x, dp[1] = 1;
  for (int k = 1; k < n; ++k) {
    p[k + 1] = ((2 * k + 1) * x * p[k] - k * p[k - 1]) / (k + 1);
    dp[k + 1] = dp[k - 1] + (2 * k + 1) * p[k];
  }
}

}  // namespace

int LegendreCount(int max_order) { return (max_order + 1) * (max_order + 2) / 2; }

void LegendreIJ(int k, int* i, int* j) {
  int n = 0;
  while (LegendreCount(n) <= k) ++n;
  *j = k - n * (n + 1) / 2;
  *i = n - *j;
}

LegendreBasis::LegendreBasis(int max_order) : max_order_(max_order), count_(LegendreCount(max_order)) {
  if (max_order < 0 || max_order > kMaxOrder)
    throw Error("legendre max_order = " + std::to_string(max_order) + ": must be in [0, " + std::to_string(kMaxOrder) + "]");
}

void LegendreBasis::Evaluate(double u, double v, double* z, double* dz_du, double* dz_dv) const {
  double pu[kMaxOrder + 1], dpu[kMaxOrder + 1], pv[kMaxOrder + 1], dpv[kMaxOrder + 1], norm[kMaxOrder + 1];
  Legendre(max_order_, u, pu, dpu);
  Legendre(max_order_, v, pv, dpv);
  for (int k = 0; k <= max_order_; ++k) norm[k] = std::sqrt(2.0 * k + 1);
  const bool grad = dz_du && dz_dv;
  int k = 0;
  for (int n = 0; n <= max_order_; ++n)
    for (int j = 0; j <= n; ++j, ++k) {
      const int i = n - j;
      const double c = norm[i] * norm[j];
      z[k] = c * pu[i] * pv[j];
      if (grad) {
        dz_du[k] = c * dpu[i] * pv[j];
        dz_dv[k] = c * pu[i] * dpv[j];
      }
    }
}

}  // namespace anamorph::scan
