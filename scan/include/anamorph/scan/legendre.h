#pragma once
// Tensor-product Legendre polynomials on the unit square [-1, 1]^2, the
// residual basis of rectangular apertures.
//
// Ordering: by total degree n = i + j, then by the v degree j: index
// k = n (n + 1) / 2 + j for L_ij(u, v) with i = n - j; k = 0 piston, 1 tilt u
// (i = 1), 2 tilt v (j = 1), 3 u^2, 4 uv, 5 v^2, ... All terms of degree
// <= n come first, so a fit of order n uses the first LegendreCount(n) terms
// (the same count as Zernike terms of radial order <= n).
// Normalisation: RMS 1 over the square: L_ij = sqrt((2i + 1)(2j + 1)) P_i(u) P_j(v)
// with P_i the Legendre polynomial (P_i(1) = 1).
namespace anamorph::scan {

// Number of terms of total degree 0..max_order: (n + 1) (n + 2) / 2.
int LegendreCount(int max_order);

// Degrees (i in u, j in v) of index k.
void LegendreIJ(int k, int* i, int* j);

// Values (and optionally d/du, d/dv) of every term up to max_order at (u, v).
class LegendreBasis {
 public:
  explicit LegendreBasis(int max_order);
  int max_order() const { return max_order_; }
  int count() const { return count_; }
  void Evaluate(double u, double v, double* z, double* dz_du = nullptr, double* dz_dv = nullptr) const;

 private:
  int max_order_;
  int count_;
};

}  // namespace anamorph::scan
