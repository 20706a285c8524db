// src/gp/dense_core_impl.inc — the body of dense_core.h, included by one translation unit per
// instruction set with PRIORTRACK_DENSE_NS naming its namespace. Include nothing from
// priortrack that pulls in Eigen before this file (see dense_core.h).
//
// The maths: gp_terms.h (full term) and sparse_gpdm.h (sparse term); derivations in the
// comments below.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "gp/dense_core.h"

#ifndef PRIORTRACK_DENSE_NS
#error "define PRIORTRACK_DENSE_NS before including dense_core_impl.inc"
#endif

namespace priortrack::gp::detail::dense::PRIORTRACK_DENSE_NS {

namespace {

using Mat = Eigen::MatrixXd;
using MapM = Eigen::Map<Eigen::MatrixXd>;
using CMapM = Eigen::Map<const Eigen::MatrixXd>;
using MapV = Eigen::Map<Eigen::VectorXd>;

/// Fixed column block of the O(m^2 n) loops (independent of the thread count: determinism).
constexpr long kColumnBlock = 256;
constexpr long kTriBlock = 32;

long num_blocks(long n) { return (n + kColumnBlock - 1) / kColumnBlock; }

// Eigen's vectorised reductions peel scalar iterations up to the first aligned address, so
// their rounding depends on where the data lies: every array the kernels read is placed at a
// 64-byte boundary of the workspace (and copied there when it comes from the caller), which
// makes the results independent of the allocator (and of the thread that allocated).
double* align64(double* p) {
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  return reinterpret_cast<double*>((a + 63) & ~static_cast<std::uintptr_t>(63));
}
long padded(long size) { return (size + 7) / 8 * 8; }

// L L^T = K + jitter I, trying jitter 0, then 1e-10 .. 1e-5 times the mean diagonal
// (linalg.h's cholesky_with_jitter). L's strict upper triangle is left unspecified.
bool cholesky_with_jitter(const MapM& K, MapM& L, double* jitter_out) {
  const long n = K.rows();
  if (n == 0) return true;
  // Only the lower triangle is read (and filled by the callers): the strict upper triangle is
  // uninitialised workspace, whose bits may spell NaN.
  for (long j = 0; j < n; ++j)
    if (!K.col(j).tail(n - j).allFinite()) return false;
  const double mean_diag = std::max(K.diagonal().mean(), 1e-300);
  double jitter = 0.0;
  for (int attempt = 0; attempt < 7; ++attempt) {
    L = K;
    if (jitter > 0.0) L.diagonal().array() += jitter;
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(L);
    if (llt.info() == Eigen::Success && L.diagonal().minCoeff() > 0.0) {
      if (jitter_out) *jitter_out = jitter;
      return true;
    }
    jitter = (jitter == 0.0) ? 1e-10 * mean_diag : jitter * 10.0;
  }
  return false;
}

// Lower triangle of K^-1 from its lower factor (linalg.h's inverse_from_factor without the
// mirroring): L^-1 by blocks of the trailing triangle, then K^-1 = L^-T L^-1 as
// triangular-times-general products.
void inverse_lower_from_factor(const MapM& L, MapM& Kinv, MapM& work) {
  const long n = L.rows();
  for (long j = 0; j < n; j += kTriBlock) {
    const long b = std::min(kTriBlock, n - j);
    auto block = work.block(j, j, n - j, b);
    block.setZero();
    block.topRows(b).setIdentity();
    L.block(j, j, n - j, n - j).triangularView<Eigen::Lower>().solveInPlace(block);
  }
  for (long j = 0; j < n; j += kTriBlock) {
    const long b = std::min(kTriBlock, n - j);
    Kinv.block(j, j, n - j, b).noalias() =
        work.block(j, j, n - j, n - j).triangularView<Eigen::Lower>().transpose() * work.block(j, j, n - j, b);
  }
}

// Unit RBF and squared distances of the columns of Xt (d x n) and Ut (d x m) into R2, E
// (m x n, column i = data point i).
void cross_terms(const double* Ut, long m, const double* Xt, long i0, long i1, long d, double gamma, double* R2,
                 double* E, long ld) {
  for (long i = i0; i < i1; ++i) {
    const double* xi = Xt + i * d;
    double* r = R2 + (i - i0) * ld;
    for (long u = 0; u < m; ++u) {
      const double* uu = Ut + u * d;
      double s = 0.0;
      for (long c = 0; c < d; ++c) {
        const double e = xi[c] - uu[c];
        s += e * e;
      }
      r[u] = s;
    }
    Eigen::Map<Eigen::ArrayXd>(E + (i - i0) * ld, m) = (-0.5 * gamma * Eigen::Map<Eigen::ArrayXd>(r, m)).exp();
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Full term

std::size_t full_term_workspace_impl(long n, long d, long c) {
  return static_cast<std::size_t>(6 * padded(n * n) + 2 * padded(n * c) + 4 * padded(n * d) + padded(n) + 16);
}

// Everything n x n is used in its lower triangle only (K, L, E, R2 and G are symmetric): the
// kernel is filled column by column from vectorised distance updates, and the gradient
// contraction visits each pair i > j once.
bool full_term(const FullTermArgs& a, double* ws, FullTermResult& r) {
  const long n = a.n, d = a.d, c = a.c;
  const KernelParams& k = a.kernel;
  const bool linear = k.kind == KernelKind::kLinearRbf;
  double* p = align64(ws);
  auto take = [&p](long size) {
    double* q = p;
    p += padded(size);
    return q;
  };
  MapM K(take(n * n), n, n);
  MapM L(take(n * n), n, n);
  MapM Kinv(take(n * n), n, n);
  MapM work(take(n * n), n, n);  // L^-1, then G o E
  MapM R2(take(n * n), n, n);
  MapM E(take(n * n), n, n);
  MapM Z(take(n * c), n, c);
  MapM PX(take(n * d), n, d);  // sum_{i != j} P_ij x_i
  MapM GX(take(n * d), n, d);  // (G X)
  MapM Xa(take(n * d), n, d);
  MapM Ta(take(n * c), n, c);
  MapM JXa(take(n * d), n, d);
  MapV rowP(take(n), n);
  Xa = CMapM(a.X, n, d);
  Ta = CMapM(a.T, n, c);
  const MapM& X = Xa;
  const MapM& T = Ta;

  for (long j = 0; j < n; ++j) {
    const long m = n - j - 1;
    R2(j, j) = 0.0;
    E(j, j) = 1.0;
    K(j, j) = k.amp + k.noise_var + (linear ? k.lin * X.row(j).squaredNorm() : 0.0);
    if (m == 0) continue;
    auto r2 = R2.col(j).tail(m);
    r2.setZero();
    for (long q = 0; q < d; ++q) r2.array() += (X.col(q).tail(m).array() - X(j, q)).square();
    E.col(j).tail(m) = (-0.5 * k.gamma * r2.array()).exp().matrix();
    auto kc = K.col(j).tail(m);
    kc = k.amp * E.col(j).tail(m);
    if (linear)
      for (long q = 0; q < d; ++q) kc += (k.lin * X(j, q)) * X.col(q).tail(m);
  }

  if (!cholesky_with_jitter(K, L, &r.jitter)) return false;
  Z = T;
  L.triangularView<Eigen::Lower>().solveInPlace(Z);
  const double log_det = 2.0 * L.diagonal().array().log().sum();
  double zsq = 0.0;
  for (long j = 0; j < c; ++j) {
    const double s = Z.col(j).squaredNorm();
    if (r.col_sq) r.col_sq[j] = s;
    zsq += s;
  }
  r.value = a.weight * (0.5 * static_cast<double>(c) * log_det + 0.5 * zsq);
  if (!std::isfinite(r.value)) return false;
  if (!a.gradient) return true;

  // dT/dK = weight/2 (c K^-1 - B B^T), B = K^-1 T (gp_terms.h); G (lower) in Kinv's storage.
  MapM& B = Z;
  L.triangularView<Eigen::Lower>().transpose().solveInPlace(B);
  if (r.B) MapM(r.B, n, c) = B;
  inverse_lower_from_factor(L, Kinv, work);
  MapM& G = Kinv;
  for (long j = 0; j < n; ++j) G.col(j).tail(n - j) *= 0.5 * a.weight * static_cast<double>(c);
  G.selfadjointView<Eigen::Lower>().rankUpdate(B, -0.5 * a.weight);

  // With P = G o E (symmetric, entries counted twice off the diagonal):
  // dL/dln amp = amp sum P; dL/dln gamma = -amp gamma/2 sum P o R2;
  // dL/dx_j = -2 amp gamma sum_{i != j} P_ij (x_j - x_i) [+ 2 lin (G X)_j];
  // dL/dln lin = lin sum X o G X; dL/dln(1/noise) = -noise tr G.
  double sum_p = 0.0, sum_pr = 0.0, trace_g = 0.0;
  rowP.setZero();
  PX.setZero();
  GX.setZero();
  for (long j = 0; j < n; ++j) {
    const long m = n - j - 1;
    const double gjj = G(j, j);
    trace_g += gjj;
    sum_p += gjj;  // E_jj = 1
    if (linear)
      for (long q = 0; q < d; ++q) GX(j, q) += gjj * X(j, q);
    if (m == 0) continue;
    auto P = work.col(j).tail(m);
    const auto g = G.col(j).tail(m);
    P = g.cwiseProduct(E.col(j).tail(m));
    const double ps = P.sum();
    sum_p += 2.0 * ps;
    sum_pr += 2.0 * P.dot(R2.col(j).tail(m));
    rowP[j] += ps;
    rowP.tail(m) += P;
    for (long q = 0; q < d; ++q) {
      const auto xq = X.col(q).tail(m);
      PX(j, q) += P.dot(xq);
      PX.col(q).tail(m) += X(j, q) * P;
      if (linear) {
        GX(j, q) += g.dot(xq);
        GX.col(q).tail(m) += X(j, q) * g;
      }
    }
  }
  MapM& J_X = JXa;
  J_X = (-2.0 * k.amp * k.gamma) * (rowP.asDiagonal() * X - PX);
  double sum_lin = 0.0;
  if (linear) {
    J_X += (2.0 * k.lin) * GX;
    sum_lin = X.cwiseProduct(GX).sum();
  }
  MapM(r.J_X, n, d) = J_X;
  r.J_log_params[0] = k.amp * sum_p;
  r.J_log_params[1] = -0.5 * k.amp * k.gamma * sum_pr;
  r.J_log_params[2] = linear ? k.lin * sum_lin : 0.0;
  r.J_log_params[3] = -trace_g * k.noise_var;
  return true;
}

// ---------------------------------------------------------------------------------------------
// Sparse term (variational bound of Titsias 2009 with the inducing inputs U).
//
// With K_uu = L_u L_u^T, V = L_u^-1 K_uf (m x n), s the noise variance and
// B = I + V V^T / s = L_B L_B^T (m x m, eigenvalues >= 1: well conditioned),
//   ln|Q + sI| = n ln s + ln|B|,   T^T (Q + sI)^-1 T = (|T|^2 - |Phi|^2 / s) / s, Phi = L_B^-1 V T,
//   tr(K_ff - Q) = tr K_ff - |V|_F^2,
//   F = w [c/2 (n ln s + ln|B|) + (|T|^2 - |Phi|^2/s) / (2s) + c/(2s) (tr K_ff - |V|_F^2)].
// Differentiating with A = s K_uu + K_uf K_fu = s L_u B L_u^T, E = A^-1 K_uf T = L_u^-T Psi / s
// (Psi = B^-1 V T) and the residual R = T - K_fu E = T - V^T Psi / s:
//   dF/dT    = w R / s
//   dF/dK_uf = w L_u^-T [ (c/s)(B^-1 - I) V - Psi R^T / s^2 ]
//   dF/dK_uu = w L_u^-T [ c/2 B^-1 - c I + c/2 B + Psi Psi^T / (2 s^2) ] L_u^-1
//   dF/dK_ff,ii = w c / (2s)
//   dF/ds    = w [ c(n - m)/(2s) + c tr(B^-1)/(2s) + |Psi|^2/(2s^3) - (|T|^2 - |Phi|^2/s)/(2s^2)
//                  - c (tr K_ff - |V|_F^2)/(2 s^2) ]
// and the kernel derivatives of K_uf (cross covariance), K_uu (symmetric, jitter amp * eps on
// the diagonal as part of its RBF term) and diag K_ff = amp [+ lin |x_i|^2]. Everything O(m^2 n)
// runs over fixed blocks of kColumnBlock data points.

std::size_t sparse_term_workspace_impl(long n, long d, long m, long c) {
  const long nb = num_blocks(n);
  return static_cast<std::size_t>(4 * padded(m * n) + nb * padded(m * m + m * c + m * d + 8) + 8 * padded(m * m) +
                                  4 * padded(m * c) + 3 * padded(d * n) + 2 * padded(d * m) + 2 * padded(n * c) + 64);
}

namespace {

struct SparseBuffers {
  double* p;
  explicit SparseBuffers(double* base) : p(align64(base)) {}
  double* take(long size) {
    double* q = p;
    p += padded(size);
    return q;
  }
};

struct SparseState {
  long n, d, m, c, nb;
  double s;
  // m x n
  double *V, *Euf, *R2uf, *Guf;
  double *Luu, *LB, *Binv, *Guu, *VT, *Phi, *Psi, *Kuu, *Euu, *R2uu;
  double *partials;  // nb x padded(m*m + m*c + m*d + 8)
  double *Xt, *Ut, *Xa, *Ua, *Ta;
  double trKff = 0, Vsq = 0, Tsq = 0, logdet_B = 0, Phisq = 0;
};

bool sparse_forward(const SparseTermArgs& a, double* ws, SparseState& st, double* value) {
  const long n = a.n, d = a.d, m = a.m, c = a.c;
  const KernelParams& k = a.kernel;
  const bool linear = k.kind == KernelKind::kLinearRbf;
  const int threads = std::max(1, a.threads);
  st.n = n;
  st.d = d;
  st.m = m;
  st.c = c;
  st.nb = num_blocks(n);
  st.s = k.noise_var;
  SparseBuffers b(ws);
  st.V = b.take(m * n);
  st.Euf = b.take(m * n);
  st.R2uf = b.take(m * n);
  st.Guf = b.take(m * n);
  const long part = padded(m * m + m * c + m * d + 8);
  st.partials = b.take(st.nb * part);
  st.Luu = b.take(m * m);
  st.LB = b.take(m * m);
  st.Binv = b.take(m * m);
  st.Guu = b.take(m * m);
  st.Kuu = b.take(m * m);
  st.Euu = b.take(m * m);
  st.R2uu = b.take(m * m);
  b.take(m * m);
  st.VT = b.take(m * c);
  st.Phi = b.take(m * c);
  st.Psi = b.take(m * c);
  b.take(m * c);
  st.Xt = b.take(d * n);
  st.Ut = b.take(d * m);
  st.Xa = b.take(d * n);
  st.Ua = b.take(d * m);
  st.Ta = b.take(n * c);
  MapM(st.Xa, n, d) = CMapM(a.X, n, d);
  MapM(st.Ua, m, d) = CMapM(a.U, m, d);
  MapM(st.Ta, n, c) = CMapM(a.T, n, c);
  const CMapM X(st.Xa, n, d), U(st.Ua, m, d), T(st.Ta, n, c);
  MapM(st.Xt, d, n) = X.transpose();
  MapM(st.Ut, d, m) = U.transpose();

  // K_uu (noise-free, jitter inside the RBF part) and its factor.
  MapM R2uu(st.R2uu, m, m), Euu(st.Euu, m, m), Kuu(st.Kuu, m, m), Luu(st.Luu, m, m);
  cross_terms(st.Ut, m, st.Ut, 0, m, d, k.gamma, st.R2uu, st.Euu, m);
  Euu.diagonal().array() += a.uu_jitter;
  Kuu = k.amp * Euu;
  if (linear) Kuu.noalias() += k.lin * U * U.transpose();
  {
    Luu = Kuu;
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(Luu);
    if (llt.info() != Eigen::Success || !(Luu.diagonal().minCoeff() > 0.0)) return false;
    Luu.triangularView<Eigen::StrictlyUpper>().setZero();
  }

  // Per block: K_uf, V = L_u^-1 K_uf, partial V V^T (lower), V T, |V|^2, tr K_ff, |T|^2.
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1) if (threads > 1 && st.nb > 1)
  for (long blk = 0; blk < st.nb; ++blk) {
    const long i0 = blk * kColumnBlock, i1 = std::min(n, i0 + kColumnBlock), w = i1 - i0;
    cross_terms(st.Ut, m, st.Xt, i0, i1, d, k.gamma, st.R2uf + i0 * m, st.Euf + i0 * m, m);
    MapM Vb(st.V + i0 * m, m, w);
    Vb = k.amp * CMapM(st.Euf + i0 * m, m, w);
    if (linear) Vb.noalias() += k.lin * U * X.middleRows(i0, w).transpose();
    Luu.triangularView<Eigen::Lower>().solveInPlace(Vb);
    double* q = st.partials + blk * part;
    MapM VVt(q, m, m);
    VVt.setZero();
    VVt.selfadjointView<Eigen::Lower>().rankUpdate(Vb);
    MapM(q + m * m, m, c).noalias() = Vb * T.middleRows(i0, w);
    double* sc = q + m * m + m * c + m * d;
    sc[0] = Vb.squaredNorm();
    double kff = k.amp * static_cast<double>(w);
    if (linear) kff += k.lin * X.middleRows(i0, w).squaredNorm();
    sc[1] = kff;
    sc[2] = T.middleRows(i0, w).squaredNorm();
  }
  MapM LB(st.LB, m, m), VT(st.VT, m, c);
  LB.setZero();
  VT.setZero();
  st.Vsq = st.trKff = st.Tsq = 0;
  for (long blk = 0; blk < st.nb; ++blk) {
    const double* q = st.partials + blk * part;
    LB.triangularView<Eigen::Lower>() += CMapM(q, m, m);
    VT += CMapM(q + m * m, m, c);
    const double* sc = q + m * m + m * c + m * d;
    st.Vsq += sc[0];
    st.trKff += sc[1];
    st.Tsq += sc[2];
  }
  const double s = st.s;
  LB.triangularView<Eigen::Lower>() = (1.0 / s) * LB;
  LB.diagonal().array() += 1.0;
  {
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(LB);
    if (llt.info() != Eigen::Success || !(LB.diagonal().minCoeff() > 0.0)) return false;
    LB.triangularView<Eigen::StrictlyUpper>().setZero();
  }
  MapM Phi(st.Phi, m, c);
  Phi = VT;
  LB.triangularView<Eigen::Lower>().solveInPlace(Phi);
  st.Phisq = Phi.squaredNorm();
  st.logdet_B = 2.0 * LB.diagonal().array().log().sum();
  const double cc = static_cast<double>(c);
  *value = a.weight * (0.5 * cc * (static_cast<double>(n) * std::log(s) + st.logdet_B) +
                       (st.Tsq - st.Phisq / s) / (2.0 * s) + cc / (2.0 * s) * (st.trKff - st.Vsq));
  return std::isfinite(*value);
}

}  // namespace

bool sparse_term(const SparseTermArgs& a, double* ws, SparseTermResult& r) {
  SparseState st{};
  if (!sparse_forward(a, ws, st, &r.value)) return false;
  if (!a.gradient) return true;
  const long n = st.n, d = st.d, m = st.m, c = st.c;
  const KernelParams& k = a.kernel;
  const bool linear = k.kind == KernelKind::kLinearRbf;
  const int threads = std::max(1, a.threads);
  const double s = st.s, w = a.weight, cc = static_cast<double>(c);
  const CMapM X(st.Xa, n, d), U(st.Ua, m, d), T(st.Ta, n, c);
  const MapM Luu(st.Luu, m, m), LB(st.LB, m, m), V(st.V, m, n);
  MapM Binv(st.Binv, m, m), Guu(st.Guu, m, m), Psi(st.Psi, m, c);
  Psi = MapM(st.Phi, m, c);
  LB.triangularView<Eigen::Lower>().transpose().solveInPlace(Psi);  // B^-1 V T
  // B^-1 from L_B.
  Binv.setIdentity();
  LB.triangularView<Eigen::Lower>().solveInPlace(Binv);
  LB.triangularView<Eigen::Lower>().transpose().solveInPlace(Binv);
  Binv = 0.5 * (Binv + Binv.transpose()).eval();

  // dF/dK_uu (inner bracket, then L_u^-T ... L_u^-1).
  Mat inner = (0.5 * cc) * Binv;
  {
    // B = I + V V^T / s, rebuilt from L_B.
    Mat Bm = LB.triangularView<Eigen::Lower>() * LB.transpose();
    inner += (0.5 * cc) * Bm;
  }
  inner.diagonal().array() -= cc;
  inner.noalias() += (0.5 / (s * s)) * Psi * Psi.transpose();
  Guu = inner;
  Luu.triangularView<Eigen::Lower>().transpose().solveInPlace(Guu);
  Guu.transposeInPlace();
  Luu.triangularView<Eigen::Lower>().transpose().solveInPlace(Guu);
  Guu = (0.5 * w) * (Guu + Guu.transpose()).eval();

  // Wm = (c/s)(B^-1 - I).
  Mat Wm = (cc / s) * Binv;
  Wm.diagonal().array() -= cc / s;

  const long part = padded(m * m + m * c + m * d + 8);
  MapM J_X(r.J_X, n, d);
  // Per block: R, dF/dT, G_uf, kernel contraction into J_X rows, partial J_U and parameters.
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1) if (threads > 1 && st.nb > 1)
  for (long blk = 0; blk < st.nb; ++blk) {
    const long i0 = blk * kColumnBlock, i1 = std::min(n, i0 + kColumnBlock), nw = i1 - i0;
    const auto Vb = V.middleCols(i0, nw);
    Mat Rb = T.middleRows(i0, nw);
    Rb.noalias() -= (1.0 / s) * Vb.transpose() * Psi;
    if (r.J_T) MapM(r.J_T, n, c).middleRows(i0, nw) = (w / s) * Rb;
    MapM Gb(st.Guf + i0 * m, m, nw);
    Gb.noalias() = Wm * Vb;
    Gb.noalias() -= (1.0 / (s * s)) * Psi * Rb.transpose();
    Luu.triangularView<Eigen::Lower>().transpose().solveInPlace(Gb);
    Gb *= w;
    // P = G o (amp E) for the RBF part.
    const CMapM Eb(st.Euf + i0 * m, m, nw), R2b(st.R2uf + i0 * m, m, nw);
    Mat P = k.amp * Gb.cwiseProduct(Eb);
    double* q = st.partials + blk * part;
    double* sc = q + m * m + m * c + m * d;
    sc[3] = P.sum();
    sc[4] = P.cwiseProduct(R2b).sum();
    const Eigen::VectorXd colP = P.colwise().sum().transpose();  // per data point
    const Eigen::VectorXd rowP = P.rowwise().sum();              // per inducing point
    const auto Xb = X.middleRows(i0, nw);
    // dK_ui/dx_i = -gamma K^rbf_ui (x_i - u) [+ lin u]; dK_ui/du = -gamma K^rbf_ui (u - x_i) [+ lin x_i].
    auto JXb = J_X.middleRows(i0, nw);
    JXb.noalias() = -k.gamma * (colP.asDiagonal() * Xb);
    JXb.noalias() += k.gamma * (P.transpose() * U);
    MapM JUb(q + m * m + m * c, m, d);
    JUb.noalias() = -k.gamma * (rowP.asDiagonal() * U);
    JUb.noalias() += k.gamma * (P * Xb);
    if (linear) {
      JXb.noalias() += k.lin * (Gb.transpose() * U);
      Mat GX = Gb * Xb;  // m x d
      JUb.noalias() += k.lin * GX;
      sc[5] = k.lin * U.cwiseProduct(GX).sum();
      // diag K_ff = amp + lin |x|^2: d/dx_i = 2 lin x_i times w c/(2s).
      JXb.noalias() += (w * cc / s * k.lin) * Xb;
    } else {
      sc[5] = 0;
    }
  }
  double sum_p = 0, sum_pr = 0, sum_lin = 0;
  MapM J_U(r.J_U, m, d);
  J_U.setZero();
  for (long blk = 0; blk < st.nb; ++blk) {
    const double* q = st.partials + blk * part;
    J_U += CMapM(q + m * m + m * c, m, d);
    const double* sc = q + m * m + m * c + m * d;
    sum_p += sc[3];
    sum_pr += sc[4];
    sum_lin += sc[5];
  }
  // K_uu: symmetric G, entries as independent (factor 2 in the position gradient).
  {
    const MapM Euu(st.Euu, m, m), R2uu(st.R2uu, m, m);
    Mat P = k.amp * Guu.cwiseProduct(Euu);
    sum_p += P.sum();
    Mat Pn = P;
    Pn.diagonal().setZero();  // the jitter diagonal has no distance
    sum_pr += Pn.cwiseProduct(R2uu).sum();
    const Eigen::VectorXd rowP = Pn.rowwise().sum();
    J_U.noalias() += (-2.0 * k.gamma) * (rowP.asDiagonal() * U);
    J_U.noalias() += (2.0 * k.gamma) * (Pn * U);
    if (linear) {
      Mat GU = Guu * U;
      J_U.noalias() += (2.0 * k.lin) * GU;
      sum_lin += k.lin * U.cwiseProduct(GU).sum();
    }
  }
  // diag K_ff.
  sum_p += w * cc / (2.0 * s) * k.amp * static_cast<double>(n);
  if (linear) sum_lin += w * cc / (2.0 * s) * k.lin * X.squaredNorm();
  const double dF_ds =
      w * (cc * static_cast<double>(n - m) / (2.0 * s) + cc * Binv.trace() / (2.0 * s) +
           Psi.squaredNorm() / (2.0 * s * s * s) - (st.Tsq - st.Phisq / s) / (2.0 * s * s) -
           cc * (st.trKff - st.Vsq) / (2.0 * s * s));
  r.J_log_params[0] = sum_p;
  r.J_log_params[1] = -0.5 * k.gamma * sum_pr;
  r.J_log_params[2] = linear ? sum_lin : 0.0;
  r.J_log_params[3] = -s * dF_ds;
  return true;
}

bool sparse_predictive(const SparseTermArgs& args, double* A, double* Q) {
  const long n = args.n, d = args.d, m = args.m, c = args.c;
  Eigen::VectorXd ws(static_cast<Eigen::Index>(sparse_term_workspace_impl(n, d, m, c)));
  SparseState st{};
  double value = 0;
  SparseTermArgs a = args;
  a.weight = 1.0;
  if (!sparse_forward(a, ws.data(), st, &value)) return false;
  const MapM Luu(st.Luu, m, m), LB(st.LB, m, m);
  // A = (s K_uu + K_uf K_fu)^-1 K_uf T = L_u^-T B^-1 (V T) / s.
  MapM Am(A, m, c);
  Am = MapM(st.VT, m, c);
  LB.triangularView<Eigen::Lower>().solveInPlace(Am);
  LB.triangularView<Eigen::Lower>().transpose().solveInPlace(Am);
  Luu.triangularView<Eigen::Lower>().transpose().solveInPlace(Am);
  Am /= st.s;
  // Q = K_uu^-1 - s A^-1 = L_u^-T (I - B^-1) L_u^-1.
  MapM Qm(Q, m, m);
  Mat Binv = Mat::Identity(m, m);
  LB.triangularView<Eigen::Lower>().solveInPlace(Binv);
  LB.triangularView<Eigen::Lower>().transpose().solveInPlace(Binv);
  Qm = -Binv;
  Qm.diagonal().array() += 1.0;
  Luu.triangularView<Eigen::Lower>().transpose().solveInPlace(Qm);
  Qm.transposeInPlace();
  Luu.triangularView<Eigen::Lower>().transpose().solveInPlace(Qm);
  Qm = 0.5 * (Qm + Qm.transpose()).eval();
  return Am.allFinite() && Qm.allFinite();
}

void matvec(const double* A, long rows, long cols, const double* x, double* y) {
  MapV(y, rows).noalias() = CMapM(A, rows, cols) * Eigen::Map<const Eigen::VectorXd>(x, cols);
}

void lower_solve(const double* L, long n, double* b, bool transpose) {
  const auto T = CMapM(L, n, n).triangularView<Eigen::Lower>();
  MapV v(b, n);
  if (transpose) T.transpose().solveInPlace(v);
  else T.solveInPlace(v);
}

}  // namespace priortrack::gp::detail::dense::PRIORTRACK_DENSE_NS
