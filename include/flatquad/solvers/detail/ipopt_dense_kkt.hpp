// A structured dense linear solver for Ipopt's KKT systems, plugged into Ipopt 3.11 through its
// public linear-solver loader (HSLLoader.h: LSL_setMA27). SolverOptions::ipopt_linear_solver
// "dense" (or "auto" on small problems) selects it.
//
// Why: the planner's NLPs are small and their Jacobians dense (a one-interval B-spline touches
// every control point): the paper's Simulation 1 has 16 free variables and 89 rows, a KKT matrix
// of order about 190 of which 16 + (equality rows) carry the coupling. MUMPS spends about 1 ms per
// Ipopt iteration on such systems, mostly in its own bookkeeping (docs/performance.md).
//
// The matrix. Ipopt factors the symmetric indefinite
//       [ W + Sx + dx I        0       Jc^T    Jd^T ]      x: variables
//   K = [      0           Ss + dx I     0      -I  ]      s: one slack per inequality row
//       [     Jc               0       -dc I     0  ]      c: equality multipliers
//       [     Jd              -I         0     -dd I]      d: inequality multipliers
// and needs its inertia (Ipopt regularizes until K has dim(x) + dim(s) positive eigenvalues).
//
// The method (exact block Gaussian elimination, then LAPACK's Bunch-Kaufman):
//  1. Analysis (ma27ad), on the structure only: every node with exactly one off-diagonal
//     neighbour ("s") is paired with that neighbour ("d"), greedily, so that no two pairs are
//     adjacent. In K every slack pairs with its inequality row. The other nodes form the "dense"
//     set R (for K: x and c).
//  2. Factorization (ma27bd), for each pair with block B = [a_ss a_sd; a_sd a_dd], the pivot is
//     chosen for stability, as threshold pivoting would:
//       |a_ss| >= |a_sd|: s alone is eliminated (1x1 pivot a_ss; d joins S with a_dd -= a_sd^2 /
//                         a_ss). For K: slacks with Ss + dx >= 1 (bounds near activity), so that
//                         their rows stay in S as near-equalities instead of adding a penalty
//                         Ss Jd^T Jd of up to 1e10 to the x block.
//       otherwise:        the 2x2 block is eliminated when |det B| >= kPairTolerance (|a_ss| +
//                         |a_sd|)(|a_sd| + |a_dd|). For K: slacks with Ss + dx < 1 (inactive
//                         bounds), det B = -(Ss+dx) dd - 1 <= -1, and x gains Ss/(1 + Ss dd)
//                         Jd^T Jd < Jd^T Jd.
//       else:             s and d both join S.
//     S = K_RR - sum U_p B_p^{-1} U_p^T over the eliminated blocks (U_p: their entries towards
//     S) is factored by dsytrf. By Sylvester's law of inertia, inertia(K) = sum of the eliminated
//     blocks' inertias (sign of a 1x1 pivot; det and trace of a 2x2 one) + inertia(D of S), which
//     INFO(15) reports. An exactly zero pivot gives IFLAG = 3 (rank deficient: Ipopt regularizes
//     and factors again).
//  3. Solve (ma27cd): y = B^{-1} b_E per block, S x_R = b_R - U y, x_E = y - B^{-1} U^T x_R.
// The cost is about |S|^3 / 3 + (entries of Jd) * (row length) flops per factorization, against
// (order of K)^3 / 3 for a plain dense factorization.
//
// The MA27 contract (as Ipopt 3.11's Ma27TSolverInterface uses it): all state lives in arrays
// Ipopt owns and passes back: A (LA reals: the NZ values first), IW (LIW integers), IKEEP (3N
// integers, kept from the analysis), W (MAXFRT reals, scratch of the solve). The analysis asks
// for LA and LIW through INFO(5), INFO(6); a factorization that needs more returns IFLAG = -4/-3
// with the size in INFO(2) and Ipopt calls again with larger arrays. No function allocates and
// none keeps state of its own, so any number of Ipopt solves may run in parallel (unlike MUMPS,
// which flatquad serializes).
//
// The solver occupies Ipopt's MA27 slot for the whole process: after install_dense_kkt_solver(),
// `linear_solver = ma27` means this solver (a real HSL library is never loaded over it).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <mutex>
#include <utility>

// Ipopt 3.11-3.13 install HSLLoader.h with their linear-solver loader; without it (other builds
// of Ipopt) the dense solver is compiled but cannot be installed, and "auto" means MUMPS.
#if defined(__has_include)
#if __has_include(<HSLLoader.h>)
#define FLATQUAD_HAVE_IPOPT_LOADER 1
#endif
#endif
#ifndef FLATQUAD_HAVE_IPOPT_LOADER
#define FLATQUAD_HAVE_IPOPT_LOADER 0
#endif
#if FLATQUAD_HAVE_IPOPT_LOADER
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#include <HSLLoader.h>
#pragma GCC diagnostic pop
#endif

extern "C" {
// LAPACK (Fortran; the trailing size_t is the hidden length of the CHARACTER argument).
void dsytrf_(const char* uplo, const int* n, double* a, const int* lda, int* ipiv, double* work,
             const int* lwork, int* info, std::size_t uplo_len);
void dsytrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
             const int* ipiv, double* b, const int* ldb, int* info, std::size_t uplo_len);
}

namespace flatquad {

/// Largest order of the dense part S the solver accepts (S takes order^2 doubles: 128 MB at 4000).
inline constexpr int kMaxDenseKktOrder = 4000;
/// SolverOptions::ipopt_linear_solver = "auto" uses the dense solver when the predicted order of
/// S (free variables + equality rows) is at most this, MUMPS otherwise. Measured crossover
/// (bench_planner intervals_dense/N against intervals_mumps/N, banded multi-interval problems):
/// dense 1.3x faster at 139 free variables, MUMPS 1.1-1.2x faster at 283.
inline constexpr int kAutoDenseKktOrder = 200;

namespace dense_kkt {

/// A pair is eliminated when |det B| >= kPairTolerance (|a_ss| + |a_sd|)(|a_sd| + |a_dd|).
inline constexpr double kPairTolerance = 1e-8;

/// Error flags beyond MA27's own (Ipopt stops with an error in the step computation).
inline constexpr int kTooLarge = -97;   ///< S larger than kMaxDenseKktOrder
inline constexpr int kNotFinite = -98;  ///< a matrix value is NaN or infinite

/// IW: a header, then arrays at fixed offsets (n = order of K, P = number of pairs <= n/2).
enum Slot : int {
  kMagicSlot = 0,  ///< kMagic once a factorization succeeded
  kOrderSlot,      ///< n
  kValuesSlot,     ///< NZ (the values' length, start of the pair data in A)
  kDenseSlot,      ///< order r of S
  kPairsSlot,      ///< P
  kUCountSlot,     ///< entries of U
  kHeader
};
inline constexpr int kMagic = 0x464b4b54;                  // "FKKT"
inline int iw_ipiv(int /*n*/) { return kHeader; }          // r pivot indices of S
inline int iw_pos(int n) { return kHeader + n; }           // n: position in S, or -1
inline int iw_pairs(int n) { return kHeader + 2 * n; }     // 2P nodes: s0 d0 s1 d1 ...
inline int iw_uptr(int n) { return kHeader + 3 * n; }      // 2P + 1 offsets into U
inline int iw_uidx(int n) { return kHeader + 4 * n + 1; }  // U entries: position in S
inline std::int64_t iw_size(int n, int nz) {
  return std::int64_t{kHeader} + 4 * std::int64_t{n} + 1 + nz;
}
// A: [NZ values][6 per pair: B^{-1} (3), B (3)][U values: NZ][S: r^2][dsytrf work]
inline std::int64_t a_pairs(int nz) { return nz; }
inline std::int64_t a_u(int n, int nz) { return std::int64_t{nz} + 3 * std::int64_t{n}; }
inline std::int64_t a_dense(int n, int nz) { return 2 * std::int64_t{nz} + 3 * std::int64_t{n}; }

inline int workspace_query(int r) {
  if (r < 1) return 1;
  int lwork = -1, info = 0;
  double best = 0.0;
  dsytrf_("L", &r, nullptr, &r, nullptr, &best, &lwork, &info, 1);
  const int w = info == 0 ? static_cast<int>(best) : 0;
  return w < r ? r : w;  // dsytrf needs at least r (unblocked); the query gives r * block size
}

inline std::int64_t a_size(int n, int nz, int r) {
  return a_dense(n, nz) + std::int64_t{r} * r + workspace_query(r);
}

/// IKEEP (kept by Ipopt from the analysis to every factorization), for node i < n:
///   ikeep[i]      = -1 for a dense node, else the index of the pair's other node
///   ikeep[n + i]  = position in S of a dense node, pair number of a paired node
///   ikeep[2n + i] = 0 for the pair's "s" (one neighbour), 1 for its "d"

/// MA27ID: default controls. MA27 has 30 integer and 5 real controls; this solver reads none.
inline void ma27id(int* icntl, double* cntl) {
  for (int i = 0; i < 30; ++i) icntl[i] = 0;
  icntl[0] = 6;  // MA27's error and diagnostic units (unused)
  icntl[1] = 6;
  cntl[0] = 0.1;  // pivot tolerance (unused: Bunch-Kaufman has its own, alpha = 0.64)
  cntl[1] = 1.0;
  for (int i = 2; i < 5; ++i) cntl[i] = 0.0;
}

/// MA27AD: pairs nodes on the structure (IKEEP) and returns the workspace sizes in INFO(5), (6).
/// IW (Ipopt gives 2 (2 NZ + 3 N + 1) integers) and IW1 (2 N) serve as scratch.
inline void ma27ad(int* N, int* NZ, const int* irn, const int* icn, int* iw, int* liw, int* ikeep,
                   int* iw1, int* nsteps, int* /*iflag*/, int* /*icntl*/, double* /*cntl*/,
                   int* info, double* ops) {
  for (int i = 0; i < 20; ++i) info[i] = 0;
  const int n = *N, nz = *NZ;
  *nsteps = 1;  // Ipopt sizes a scratch array with it; must be positive
  if (n < 1) {
    info[0] = -1;
    return;
  }
  if (nz < 0) {
    info[0] = -2;
    return;
  }
  int out_of_range = 0;
  for (int k = 0; k < nz; ++k) {
    if (irn[k] < 1 || irn[k] > n || icn[k] < 1 || icn[k] > n) ++out_of_range;
  }
  if (out_of_range > 0) {  // MA27's warning 1; Ipopt stops on it ("index out of range")
    info[0] = 1;
    info[1] = out_of_range;
    return;
  }
  if (*liw < 2 * nz + n + 1) {  // scratch for the adjacency (Ipopt always gives more)
    info[0] = -3;
    info[1] = 2 * nz + n + 1;
    return;
  }
  // The single off-diagonal neighbour of each node: -1 none yet, -2 several.
  int* only = iw1;
  int* paired = iw1 + n;
  for (int i = 0; i < n; ++i) only[i] = -1, paired[i] = 0;
  const auto note = [only](int i, int j) {
    if (only[i] == -1) {
      only[i] = j;
    } else if (only[i] != j) {
      only[i] = -2;
    }
  };
  // Adjacency in compressed form (duplicates kept): start[i] .. start[i + 1) in adj.
  int* start = iw;
  int* adj = iw + n + 1;
  for (int i = 0; i <= n; ++i) start[i] = 0;
  for (int k = 0; k < nz; ++k) {
    const int i = irn[k] - 1, j = icn[k] - 1;
    if (i == j) continue;
    note(i, j), note(j, i);
    ++start[i + 1], ++start[j + 1];
  }
  for (int i = 0; i < n; ++i) start[i + 1] += start[i];
  for (int k = 0; k < nz; ++k) {  // fill with start[] as cursors, then shift back
    const int i = irn[k] - 1, j = icn[k] - 1;
    if (i == j) continue;
    adj[start[i]++] = j;
    adj[start[j]++] = i;
  }
  for (int i = n; i > 0; --i) start[i] = start[i - 1];
  start[0] = 0;

  for (int i = 0; i < 3 * n; ++i) ikeep[i] = 0;
  for (int i = 0; i < n; ++i) ikeep[i] = -1;
  int pairs = 0;
  for (int s = 0; s < n; ++s) {
    const int d = only[s];
    if (d < 0 || paired[s] || paired[d]) continue;
    bool free_neighbourhood = true;
    for (int k = start[d]; k < start[d + 1] && free_neighbourhood; ++k) {
      if (adj[k] != s && paired[adj[k]]) free_neighbourhood = false;
    }
    if (!free_neighbourhood) continue;
    paired[s] = paired[d] = 1;
    ikeep[s] = d, ikeep[d] = s;
    ikeep[n + s] = ikeep[n + d] = pairs++;
    ikeep[2 * n + s] = 0, ikeep[2 * n + d] = 1;
  }
  int r = 0;
  for (int i = 0; i < n; ++i) {
    if (ikeep[i] < 0) ikeep[n + i] = r++;
  }
  if (r > kMaxDenseKktOrder) {
    info[0] = kTooLarge;
    info[1] = r;
    return;
  }
  // room for S with every dense node and, as the pivots choose at each factorization, up to
  // r + 64 rows of nearly active bounds; more is asked for by the factorization (IFLAG -4)
  const int r_room = r + (pairs < r + 64 ? pairs : r + 64);
  const std::int64_t la = a_size(n, nz, r_room), liw_need = iw_size(n, nz);
  if (la > std::numeric_limits<int>::max() || liw_need > std::numeric_limits<int>::max()) {
    info[0] = kTooLarge;
    info[1] = r;
    return;
  }
  info[2] = info[4] = static_cast<int>(la);        // NRLTOT, NRLNEC: reals needed
  info[3] = info[5] = static_cast<int>(liw_need);  // NIRTOT, NIRNEC: integers needed
  *ops = static_cast<double>(r) * r * r / 3.0;
}

/// Negative and zero eigenvalues of a symmetric 2x2 [a b; b c].
inline void inertia_2x2(double a, double b, double c, int& negative, int& zero) {
  const double det = a * c - b * b;
  if (det < 0.0) {
    negative += 1;
  } else if (det == 0.0) {
    if (a + c < 0.0) negative += 1;
    if (a + c != 0.0) {
      zero += 1;
    } else {
      zero += 2;
    }
  } else if (a + c < 0.0) {
    negative += 2;
  }
}

/// Inertia of the block-diagonal D of a dsytrf factorization (lower) of order r.
inline void block_inertia(int r, const double* a, const int* ipiv, int& negative, int& zero) {
  const std::size_t ld = static_cast<std::size_t>(r);
  for (int k = 0; k < r;) {
    const std::size_t kk = static_cast<std::size_t>(k);
    if (ipiv[k] > 0) {  // 1x1 block
      const double d = a[kk + kk * ld];
      if (d < 0.0) ++negative;
      if (d == 0.0) ++zero;
      k += 1;
    } else {  // 2x2 block in rows/columns k, k+1
      inertia_2x2(a[kk + kk * ld], a[(kk + 1) + kk * ld], a[(kk + 1) + (kk + 1) * ld], negative,
                  zero);
      k += 2;
    }
  }
}

/// MA27BD: eliminates the pairs, factors S; INFO(15) = number of negative eigenvalues of K.
inline void ma27bd(int* N, int* NZ, const int* irn, const int* icn, double* A, int* LA, int* IW,
                   int* LIW, int* ikeep, int* /*nsteps*/, int* maxfrt, int* /*iw1*/, int* /*icntl*/,
                   double* /*cntl*/, int* info) {
  for (int i = 0; i < 20; ++i) info[i] = 0;
  const int n = *N, nz = *NZ;
  if (n < 1 || nz < 0) {
    info[0] = n < 1 ? -1 : -2;
    return;
  }
  if (*LIW < iw_size(n, nz)) {
    info[0] = -3;  // Ipopt enlarges IW to INFO(2) and calls again
    info[1] = static_cast<int>(iw_size(n, nz));
    return;
  }
  IW[kMagicSlot] = 0;
  const int* partner = ikeep;
  const int* index = ikeep + n;
  const int* role = ikeep + 2 * n;
  int* pos = IW + iw_pos(n);
  int* pair_nodes = IW + iw_pairs(n);
  double* pair = A + a_pairs(nz);  // per pair: Binv11, Binv12, Binv22, B11, B12, B22

  // 1. The pairs' 2x2 blocks; values checked on the way.
  int P = 0, r0 = 0;
  for (int i = 0; i < n; ++i) {
    if (partner[i] < 0) {
      ++r0;
    } else if (role[i] == 0) {
      const int p = index[i];
      if (p + 1 > P) P = p + 1;
      pair_nodes[2 * p] = i;
      pair_nodes[2 * p + 1] = partner[i];
    }
  }
  for (int p = 0; p < P; ++p) pair[6 * p + 3] = pair[6 * p + 4] = pair[6 * p + 5] = 0.0;
  for (int k = 0; k < nz; ++k) {
    const double v = A[k];
    if (!std::isfinite(v)) {
      info[0] = kNotFinite;
      info[1] = k + 1;
      return;
    }
    const int i = irn[k] - 1, j = icn[k] - 1;
    if (partner[i] < 0 || (i != j && partner[i] != j)) continue;  // not inside a pair
    double* b = pair + 6 * index[i];
    if (i != j) {
      b[4] += v;
    } else {
      b[role[i] == 0 ? 3 : 5] += v;
    }
  }
  // 2. The pivot of each pair (see the top of this file); positions in S.
  int r = r0;
  for (int i = 0; i < n; ++i) pos[i] = partner[i] < 0 ? index[i] : -1;
  for (int p = 0; p < P; ++p) {
    double* b = pair + 6 * p;
    const double a = b[3], c = b[4], d = b[5];
    const double det = a * d - c * c;
    if (a != 0.0 && std::abs(a) >= std::abs(c)) {  // s alone; d joins S
      b[0] = 1.0 / a, b[1] = 0.0, b[2] = 0.0;
      pos[pair_nodes[2 * p + 1]] = r++;
    } else if (det != 0.0 && std::abs(det) >= kPairTolerance * (std::abs(a) + std::abs(c)) *
                                                  (std::abs(c) + std::abs(d))) {
      b[0] = d / det, b[1] = -c / det, b[2] = a / det;
    } else {  // nearly singular block: its two nodes join S
      pos[pair_nodes[2 * p]] = r++;
      pos[pair_nodes[2 * p + 1]] = r++;
    }
  }
  if (r > kMaxDenseKktOrder) {
    info[0] = kTooLarge;
    info[1] = r;
    return;
  }
  const std::int64_t need = a_size(n, nz, r);
  if (*LA < need) {
    info[0] = -4;  // Ipopt enlarges A to INFO(2) and calls again (values are given again)
    info[1] = need > std::numeric_limits<int>::max() ? std::numeric_limits<int>::max()
                                                     : static_cast<int>(need);
    return;
  }
  // 3. U (entries from eliminated nodes to S) in compressed form by eliminated node slot
  //    (2p: s, 2p + 1: d), and S's own entries.
  int* uptr = IW + iw_uptr(n);
  int* uidx = IW + iw_uidx(n);
  double* uval = A + a_u(n, nz);
  const std::size_t ld = static_cast<std::size_t>(r);
  double* S = A + a_dense(n, nz);
  double* work = S + ld * ld;
  const int lwork = static_cast<int>(*LA - a_dense(n, nz) - static_cast<std::int64_t>(ld * ld));
  for (std::size_t k = 0; k < ld * ld; ++k) S[k] = 0.0;
  for (int q = 0; q <= 2 * P; ++q) uptr[q] = 0;
  const auto slot = [&](int i) { return 2 * index[i] + role[i]; };
  for (int k = 0; k < nz; ++k) {
    const int i = irn[k] - 1, j = icn[k] - 1;
    const bool ei = pos[i] < 0, ej = pos[j] < 0;
    if (ei != ej) ++uptr[(ei ? slot(i) : slot(j)) + 1];
  }
  for (int q = 0; q < 2 * P; ++q) uptr[q + 1] += uptr[q];
  for (int k = 0; k < nz; ++k) {
    const int i = irn[k] - 1, j = icn[k] - 1;
    const int pi = pos[i], pj = pos[j];
    if (pi >= 0 && pj >= 0) {
      const int hi = pi > pj ? pi : pj, lo = pi > pj ? pj : pi;
      S[static_cast<std::size_t>(hi) + static_cast<std::size_t>(lo) * ld] += A[k];
    } else if ((pi < 0) != (pj < 0)) {
      const int e = pi < 0 ? i : j, kept = pi < 0 ? pj : pi;
      const int at = uptr[slot(e)]++;
      uidx[at] = kept;
      uval[at] = A[k];
    }
  }
  for (int q = 2 * P; q > 0; --q) uptr[q] = uptr[q - 1];
  uptr[0] = 0;
  // 4. S -= U_p B_p^{-1} U_p^T for every eliminated pair; the pairs' inertia.
  int negative = 0, zero = 0;
  for (int p = 0; p < P; ++p) {
    const double* b = pair + 6 * p;
    if (pos[pair_nodes[2 * p]] >= 0) continue;  // joined S
    if (pos[pair_nodes[2 * p + 1]] >= 0) {      // s alone (its entry towards d is in U)
      negative += b[3] < 0.0 ? 1 : 0;
    } else {
      inertia_2x2(b[3], b[4], b[5], negative, zero);
    }
    for (int qa = 0; qa < 2; ++qa) {
      for (int ka = uptr[2 * p + qa]; ka < uptr[2 * p + qa + 1]; ++ka) {
        const int ra = uidx[ka];
        const double ua = uval[ka];
        for (int qb = 0; qb < 2; ++qb) {
          const double c = b[qa + qb] * ua;  // Binv(qa, qb): 0 -> b[0], 1 -> b[1], 2 -> b[2]
          for (int kb = uptr[2 * p + qb]; kb < uptr[2 * p + qb + 1]; ++kb) {
            const int rb = uidx[kb];
            if (ra >= rb)
              S[static_cast<std::size_t>(ra) + static_cast<std::size_t>(rb) * ld] -= c * uval[kb];
          }
        }
      }
    }
  }
  // 5. Bunch-Kaufman on S.
  int lapack_info = 0;
  int* ipiv = IW + iw_ipiv(n);
  if (r > 0) {
    dsytrf_("L", &r, S, &r, ipiv, work, &lwork, &lapack_info, 1);
    if (lapack_info < 0) {
      info[0] = -1;
      info[1] = lapack_info;
      return;
    }
    block_inertia(r, S, ipiv, negative, zero);
  }
  IW[kMagicSlot] = kMagic;
  IW[kOrderSlot] = n;
  IW[kValuesSlot] = nz;
  IW[kDenseSlot] = r;
  IW[kPairsSlot] = P;
  IW[kUCountSlot] = uptr[2 * P];
  *maxfrt = n;  // Ipopt sizes the solve's scratch W with it
  info[14] = negative;
  if (zero > 0 || lapack_info > 0) {
    info[0] = 3;  // rank deficient: Ipopt regularizes and factors again
    info[1] = n - (zero > 0 ? zero : 1);
  }
}

/// MA27CD: solves K x = rhs in place with the factors of the last ma27bd. W: n reals of scratch.
/// (A block whose s alone was eliminated has B^{-1} = [1/a_ss 0; 0 0] and its d in S: the
/// formulas below then need no case of their own.)
inline void ma27cd(int* N, double* A, int* /*LA*/, int* IW, int* /*LIW*/, double* W,
                   int* /*maxfrt*/, double* rhs, int* /*iw1*/, int* /*nsteps*/, int* /*icntl*/,
                   double* /*cntl*/) {
  const int n = *N;
  if (IW[kMagicSlot] != kMagic || IW[kOrderSlot] != n) {
    // No valid factorization: poison the solution so that nobody mistakes it for one.
    for (int i = 0; i < n; ++i) rhs[i] = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  const int nz = IW[kValuesSlot], r = IW[kDenseSlot], P = IW[kPairsSlot];
  const int* pos = IW + iw_pos(n);
  const int* pair_nodes = IW + iw_pairs(n);
  const int* uptr = IW + iw_uptr(n);
  const int* uidx = IW + iw_uidx(n);
  const double* pair = A + a_pairs(nz);
  const double* uval = A + a_u(n, nz);
  const double* S = A + a_dense(n, nz);
  double* xr = W;  // right-hand side, then solution, of S
  for (int i = 0; i < n; ++i) {
    if (pos[i] >= 0) xr[pos[i]] = rhs[i];
  }
  // y = B^{-1} b_E (in place in rhs); b_R -= U y
  for (int p = 0; p < P; ++p) {
    const int s = pair_nodes[2 * p], d = pair_nodes[2 * p + 1];
    if (pos[s] >= 0) continue;
    const double* b = pair + 6 * p;
    const double bs = rhs[s], bd = rhs[d];
    const double y[2] = {b[0] * bs + b[1] * bd, b[1] * bs + b[2] * bd};
    rhs[s] = y[0], rhs[d] = y[1];
    for (int q = 0; q < 2; ++q) {
      for (int k = uptr[2 * p + q]; k < uptr[2 * p + q + 1]; ++k) xr[uidx[k]] -= uval[k] * y[q];
    }
  }
  if (r > 0) {
    const int one = 1;
    int info = 0;
    dsytrs_("L", &r, &one, S, &r, IW + iw_ipiv(n), xr, &r, &info, 1);
  }
  // x_E = y - B^{-1} U^T x_R
  for (int p = 0; p < P; ++p) {
    const int s = pair_nodes[2 * p], d = pair_nodes[2 * p + 1];
    if (pos[s] >= 0) continue;
    const double* b = pair + 6 * p;
    double t[2] = {0.0, 0.0};
    for (int q = 0; q < 2; ++q) {
      for (int k = uptr[2 * p + q]; k < uptr[2 * p + q + 1]; ++k) t[q] += uval[k] * xr[uidx[k]];
    }
    rhs[s] -= b[0] * t[0] + b[1] * t[1];
    rhs[d] -= b[1] * t[0] + b[2] * t[1];
  }
  for (int i = 0; i < n; ++i) {
    if (pos[i] >= 0) rhs[i] = xr[pos[i]];
  }
}

}  // namespace dense_kkt

/// True when this Ipopt lets the dense solver in (it has the linear-solver loader).
inline constexpr bool kDenseKktAvailable = FLATQUAD_HAVE_IPOPT_LOADER != 0;

/// Makes Ipopt's `linear_solver = ma27` use the solver above, for the whole process. Returns
/// kDenseKktAvailable. Idempotent and thread-safe; solve_with_ipopt calls it when the dense
/// solver is chosen.
inline bool install_dense_kkt_solver() {
#if FLATQUAD_HAVE_IPOPT_LOADER
  static std::once_flag once;
  std::call_once(once, [] {
    LSL_setMA27(&dense_kkt::ma27ad, &dense_kkt::ma27bd, &dense_kkt::ma27cd, &dense_kkt::ma27id);
  });
  return true;
#else
  return false;
#endif
}

}  // namespace flatquad
