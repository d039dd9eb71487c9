#pragma once
// Zernike polynomials on the unit disk.
//
// Ordering: OSA/ANSI single index j = (n (n + 2) + m) / 2 for radial order n
// and azimuthal frequency m in {-n, -n + 2, ..., n}; j = 0 piston, 1 tilt y
// (m = -1), 2 tilt x (m = +1), 3 astigmatism 45, 4 defocus, 5 astigmatism 0, ...
// All terms of order <= n come first, so a fit of order n uses the first
// ZernikeCount(n) terms.
// Normalisation: RMS 1 over the unit disk (Noll): Z_j = N R_n^|m|(rho) T(theta)
// with N = sqrt((2 - delta_m0) (n + 1)), T = cos(m theta) for m >= 0 and
// sin(|m| theta) for m < 0.
#include <vector>

namespace anamorph::scan {

// Number of terms of all orders 0..max_order: (n + 1) (n + 2) / 2.
int ZernikeCount(int max_order);

// Radial order n and azimuthal frequency m of OSA/ANSI index j.
void ZernikeNm(int j, int* n, int* m);

// Values (and optionally d/du, d/dv) of every term up to max_order at the disk
// point (u, v) (any point; the disk is |(u, v)| <= 1). Outputs have
// ZernikeCount(max_order) entries; dz_du and dz_dv may be null.
class ZernikeBasis {
 public:
  explicit ZernikeBasis(int max_order);
  int max_order() const { return max_order_; }
  int count() const { return count_; }
  void Evaluate(double u, double v, double* z, double* dz_du = nullptr, double* dz_dv = nullptr) const;

 private:
  struct Term {
    int n, m;
    double norm;
    std::vector<double> coeff;  // R_n^|m|(rho) = sum_k coeff[k] rho^(|m| + 2k)
  };
  int max_order_;
  int count_;
  std::vector<Term> terms_;
};

}  // namespace anamorph::scan
