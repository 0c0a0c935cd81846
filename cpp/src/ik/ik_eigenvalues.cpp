// Eigenvalues only of the general 6R's 24×24 companion matrix: Householder reduction to
// Hessenberg form (Eigen), then the Francis double-shift QR iteration of EISPACK's hqr (as in
// Press et al., Numerical Recipes, §11.6) restricted to the active window. Eigen's RealSchur
// keeps the whole Schur form up to date (rows and columns outside the window too), which the
// eigenvalues do not need: that work was ~30 % of a fixed-attitude map.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "ik/ik_internal.hpp"

namespace freeswing::ik {

namespace {
inline double sign_of(double a, double b) { return b >= 0 ? std::abs(a) : -std::abs(a); }
}  // namespace

bool companion_eigenvalues(const Eigen::Matrix<double, 24, 24>& C, std::complex<double>* ev) {
  constexpr int n = 24;
  const Eigen::HessenbergDecomposition<Eigen::Matrix<double, 24, 24>> hd(C);
  // 1-based indices below, as in the published algorithm (fewer chances to mistranslate it)
  double a[n + 1][n + 1];
  const Eigen::Matrix<double, 24, 24> H = hd.matrixH();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) a[i + 1][j + 1] = H(i, j);
  double wr[n + 1], wi[n + 1];
  double anorm = 0;
  for (int i = 1; i <= n; ++i)
    for (int j = std::max(i - 1, 1); j <= n; ++j) anorm += std::abs(a[i][j]);
  if (!std::isfinite(anorm)) return false;
  int nn = n, l = 1;
  double t = 0;
  double p = 0, q = 0, r = 0, s = 0, w = 0, x = 0, y = 0, z = 0;
  while (nn >= 1) {
    int its = 0;
    do {
      for (l = nn; l >= 2; --l) {  // a small subdiagonal element splits the matrix
        s = std::abs(a[l - 1][l - 1]) + std::abs(a[l][l]);
        if (s == 0) s = anorm;
        if (std::abs(a[l][l - 1]) + s == s) {
          a[l][l - 1] = 0;
          break;
        }
      }
      x = a[nn][nn];
      if (l == nn) {  // one root
        wr[nn] = x + t;
        wi[nn--] = 0;
      } else {
        y = a[nn - 1][nn - 1];
        w = a[nn][nn - 1] * a[nn - 1][nn];
        if (l == nn - 1) {  // two roots
          p = 0.5 * (y - x);
          q = p * p + w;
          z = std::sqrt(std::abs(q));
          x += t;
          if (q >= 0) {  // a real pair
            z = p + sign_of(z, p);
            wr[nn - 1] = wr[nn] = x + z;
            if (z != 0) wr[nn] = x - w / z;
            wi[nn - 1] = wi[nn] = 0;
          } else {  // a complex pair
            wr[nn - 1] = wr[nn] = x + p;
            wi[nn - 1] = -(wi[nn] = z);
          }
          nn -= 2;
        } else {  // no roots yet: a double-shift QR step
          if (its == 60) return false;
          if (its == 10 || its == 20) {  // exceptional shift
            t += x;
            for (int i = 1; i <= nn; ++i) a[i][i] -= x;
            s = std::abs(a[nn][nn - 1]) + std::abs(a[nn - 1][nn - 2]);
            y = x = 0.75 * s;
            w = -0.4375 * s * s;
          }
          ++its;
          int m = nn - 2;
          for (; m >= l; --m) {  // two consecutive small subdiagonal elements
            z = a[m][m];
            r = x - z;
            s = y - z;
            p = (r * s - w) / a[m + 1][m] + a[m][m + 1];
            q = a[m + 1][m + 1] - z - r - s;
            r = a[m + 2][m + 1];
            s = std::abs(p) + std::abs(q) + std::abs(r);
            p /= s;
            q /= s;
            r /= s;
            if (m == l) break;
            const double u = std::abs(a[m][m - 1]) * (std::abs(q) + std::abs(r));
            const double v = std::abs(p) * (std::abs(a[m - 1][m - 1]) + std::abs(z) + std::abs(a[m + 1][m + 1]));
            if (u + v == v) break;
          }
          for (int i = m + 2; i <= nn; ++i) {
            a[i][i - 2] = 0;
            if (i != m + 2) a[i][i - 3] = 0;
          }
          for (int k = m; k <= nn - 1; ++k) {
            if (k != m) {
              p = a[k][k - 1];
              q = a[k + 1][k - 1];
              r = 0;
              if (k != nn - 1) r = a[k + 2][k - 1];
              if ((x = std::abs(p) + std::abs(q) + std::abs(r)) != 0) {
                p /= x;
                q /= x;
                r /= x;
              }
            }
            if ((s = sign_of(std::sqrt(p * p + q * q + r * r), p)) != 0) {
              if (k == m) {
                if (l != m) a[k][k - 1] = -a[k][k - 1];
              } else {
                a[k][k - 1] = -s * x;
              }
              p += s;
              x = p / s;
              y = q / s;
              z = r / s;
              q /= p;
              r /= p;
              for (int j = k; j <= nn; ++j) {  // rows k..k+2, columns of the window
                p = a[k][j] + q * a[k + 1][j];
                if (k != nn - 1) {
                  p += r * a[k + 2][j];
                  a[k + 2][j] -= p * z;
                }
                a[k + 1][j] -= p * y;
                a[k][j] -= p * x;
              }
              const int mmin = nn < k + 3 ? nn : k + 3;
              for (int i = l; i <= mmin; ++i) {  // columns k..k+2, rows of the window
                p = x * a[i][k] + y * a[i][k + 1];
                if (k != nn - 1) {
                  p += z * a[i][k + 2];
                  a[i][k + 2] -= p * r;
                }
                a[i][k + 1] -= p * q;
                a[i][k] -= p;
              }
            }
          }
        }
      }
    } while (l < nn - 1);
  }
  for (int i = 0; i < n; ++i) ev[i] = {wr[i + 1], wi[i + 1]};
  return true;
}

}  // namespace freeswing::ik
