// One edge of a 2D pose graph as both whole-graph back ends of Ceres
// (graph_optimizer_ceres.cpp, graph_optimizer_incremental.cpp) see it: MRPT's
// error e = pseudo-log(z⁻¹ ⊕ (x_a⁻¹ ⊕ x_b)) = [R(z_φ)ᵀ (R(φ_a)ᵀ (p_b − p_a) − z_xy),
// wrap(φ_b − φ_a − z_φ)], whitened by the upper Cholesky factor U of the
// edge's information Λ (r = U e, rᵀr = eᵀ Λ e), with its analytic Jacobians
// with respect to (x_a, y_a, φ_a) and (x_b, y_b, φ_b). Internal to src/slam.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <cmath>

#include <mrpt/math/wrap2pi.h>
#include <mrpt/poses/CPosePDFGaussianInf.h>

namespace radar_slam {
namespace slam {

class EdgeResidual {
 public:
  EdgeResidual() = default;
  // checkGraph() has verified that the information is positive definite.
  explicit EdgeResidual(const mrpt::poses::CPosePDFGaussianInf& e)
      : zx_(e.mean.x()), zy_(e.mean.y()), zphi_(e.mean.phi()), c_(std::cos(zphi_)), s_(std::sin(zphi_)) {
    Eigen::Matrix3d info;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) info(r, c) = e.cov_inv(r, c);
    U_ = Eigen::LLT<Eigen::Matrix3d>(info).matrixU();
  }

  // a, b: (x, y, φ). r: whitened residual; Ja, Jb (row-major 3x3, may be null).
  void evaluate(const double* a, const double* b, double* r, double* Ja, double* Jb) const {
    const double ca = std::cos(a[2]), sa = std::sin(a[2]);
    const double dx = b[0] - a[0], dy = b[1] - a[1];
    const double lx = ca * dx + sa * dy, ly = -sa * dx + ca * dy;  // R(φ_a)ᵀ Δp
    const double ex = lx - zx_, ey = ly - zy_;
    const Eigen::Vector3d e(c_ * ex + s_ * ey, -s_ * ex + c_ * ey, mrpt::math::wrapToPi(b[2] - a[2] - zphi_));
    Eigen::Map<Eigen::Vector3d> rv(r);
    rv = U_ * e;
    if (!Ja && !Jb) return;
    // de/db: R(z_φ)ᵀ R(φ_a)ᵀ on xy, 1 on φ. de/da: the negative on xy, then
    // the derivative of R(φ_a)ᵀ Δp in φ_a, (ly, −lx), and −1 on φ.
    Eigen::Matrix2d RzT;
    RzT << c_, s_, -s_, c_;
    Eigen::Matrix2d RaT;
    RaT << ca, sa, -sa, ca;
    const Eigen::Matrix2d B = RzT * RaT;
    Eigen::Matrix3d eb = Eigen::Matrix3d::Zero(), ea = Eigen::Matrix3d::Zero();
    eb.topLeftCorner<2, 2>() = B;
    eb(2, 2) = 1.0;
    ea.topLeftCorner<2, 2>() = -B;
    ea.block<2, 1>(0, 2) = RzT * Eigen::Vector2d(ly, -lx);
    ea(2, 2) = -1.0;
    using RowMajor3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
    if (Ja) {
      Eigen::Map<RowMajor3> m(Ja);
      m = U_ * ea;
    }
    if (Jb) {
      Eigen::Map<RowMajor3> m(Jb);
      m = U_ * eb;
    }
  }

 private:
  double zx_ = 0, zy_ = 0, zphi_ = 0, c_ = 1, s_ = 0;
  Eigen::Matrix3d U_ = Eigen::Matrix3d::Identity();
};

}  // namespace slam
}  // namespace radar_slam
