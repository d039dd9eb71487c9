#pragma once
// The residual height-field basis of an aperture: Zernike terms on the unit
// disk (round apertures) or tensor-product Legendre terms on the unit square
// (rectangles). Both list all terms of order <= n first, (n + 1)(n + 2) / 2
// of them.
#include <optional>

#include "anamorph/scan/legendre.h"
#include "anamorph/scan/zernike.h"

namespace anamorph::scan {

class ResidualBasis {
 public:
  ResidualBasis(bool round, int max_order) {
    if (round) zernike_.emplace(max_order);
    else legendre_.emplace(max_order);
  }
  int count() const { return zernike_ ? zernike_->count() : legendre_->count(); }
  void Evaluate(double u, double v, double* z, double* dz_du = nullptr, double* dz_dv = nullptr) const {
    if (zernike_) zernike_->Evaluate(u, v, z, dz_du, dz_dv);
    else legendre_->Evaluate(u, v, z, dz_du, dz_dv);
  }

 private:
  std::optional<ZernikeBasis> zernike_;
  std::optional<LegendreBasis> legendre_;
};

// Terms of all orders 0..max_order.
inline int ResidualCount(int max_order) { return (max_order + 1) * (max_order + 2) / 2; }

}  // namespace anamorph::scan
