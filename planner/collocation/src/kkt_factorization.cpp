// Simplicial LDLᵀ (Davis, "Algorithm 849: a concise sparse Cholesky factorization package",
// up-looking) with an AMD ordering, behind Ipopt's MA27 interface. See kkt_factorization.hpp.
#include "kkt_factorization.hpp"

#include <HSLLoader.h>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <mutex>
#include <vector>

static_assert(sizeof(ipfint) == sizeof(int), "Ipopt's Fortran integer must be int");

namespace omniplan::kkt {

namespace {

constexpr int kMagic = 0x4c444c54;  // "LDLT": IW holds our header

// IW(header): what MA27BD keeps for MA27CD and for the next MA27BD.
enum Header {
  kHeaderMagic,
  kHeaderN,
  kHeaderNz,
  kHeaderLnz,
  kHeaderFactorValid,   // the factor in IW/A is that of the last MA27BD
  kHeaderRejections,    // consecutive δ_w = 0 trials that were factorised and then rejected
  kHeaderSkips,         // new matrices answered without factorising since the last probe
  kHeaderPendingFirst,  // the last MA27BD factorised a new matrix; not yet known if accepted
  kHeaderHasHash,
  kHeaderHashLow,
  kHeaderHashHigh,
  kHeaderStructureReady,  // Ap, Ai, slot built (once per analysis)
  kHeaderSize
};

// Offsets of the regions of IW and A; n = N, nz = NZ, lnz = nonzeros of L below the diagonal.
struct Layout {
  std::int64_t n, nz, lnz;
  // IW: header | perm n | Lp n+1 | Li lnz | Ap n+1 | Ai nz | slot nz | pattern n | flag n |
  //     lnz_work n | pinv n
  std::int64_t perm() const { return kHeaderSize; }
  std::int64_t lp() const { return perm() + n; }
  std::int64_t li() const { return lp() + n + 1; }
  std::int64_t ap() const { return li() + lnz; }
  std::int64_t ai() const { return ap() + n + 1; }
  std::int64_t slot() const { return ai() + nz; }
  std::int64_t pattern() const { return slot() + nz; }
  std::int64_t flag() const { return pattern() + n; }
  std::int64_t lnzWork() const { return flag() + n; }
  std::int64_t pinv() const { return lnzWork() + n; }
  std::int64_t integers() const { return pinv() + n; }
  // A: values nz (Ipopt's) | Ax nz (P A Pᵀ, upper, by column) | Lx lnz | D n | Y n | rowmax n
  std::int64_t ax() const { return nz; }
  std::int64_t lx() const { return ax() + nz; }
  std::int64_t d() const { return lx() + lnz; }
  std::int64_t y() const { return d() + n; }
  std::int64_t rowmax() const { return y() + n; }
  std::int64_t reals() const { return rowmax() + n; }
};

// IKEEP(3N): perm (new → old, 0-based) | elimination tree parent | column counts of L.
struct Keep {
  int* perm;
  int* parent;
  int* counts;
  Keep(int* ikeep, int n) : perm(ikeep), parent(ikeep + n), counts(ikeep + 2 * n) {}
};

struct Breakdown {
  int kind = 0;             // 0 none, 1 non-finite entry, 2 non-finite pivot, 3 analysis failed
  int row = 0, column = 0;  // 1-based (entry: of the matrix; pivot: column of P A Pᵀ)
  double value = 0;
};

thread_local KktOptions thread_options;
thread_local KktStatistics statistics;
thread_local Breakdown last_breakdown;

bool inRange(int i, int n) {
  return i >= 1 && i <= n;
}

std::uint64_t bitsOf(double value) {
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

// Elimination tree and column counts of L for the upper pattern (Ap, Ai) of P A Pᵀ
// (Davis's ldl_symbolic; flag is workspace).
void symbolic(int n, const int* ap, const int* ai, int* parent, int* counts, int* flag) {
  for (int k = 0; k < n; ++k) {
    parent[k] = -1;
    flag[k] = k;
    counts[k] = 0;
    for (int p = ap[k]; p < ap[k + 1]; ++p)
      for (int i = ai[p]; i < k && flag[i] != k; i = parent[i]) {
        if (parent[i] == -1) parent[i] = k;
        ++counts[i];
        flag[i] = k;
      }
  }
}

}  // namespace

void ma27id(int* icntl, double* cntl) {
  std::fill(icntl, icntl + 30, 0);
  std::fill(cntl, cntl + 5, 0.0);
  icntl[0] = 6;  // MA27's defaults: streams, printing level (we print nothing)
  icntl[1] = 6;
  icntl[3] = 2139062143;
  icntl[4] = 1;
  cntl[0] = 0.1;  // pivot tolerance (we do not pivot; Ipopt sets ma27_pivtol here)
  icntl[kIcntlStaticRegularisation] = thread_options.static_regularisation ? 1 : 0;
  icntl[kIcntlSkipDoomedTrial] = thread_options.skip_doomed_trial ? 1 : 0;
}

void setKktOptionsForThisThread(const KktOptions& options) {
  thread_options = options;
}

void ma27ad(int* n_ptr, int* nz_ptr, const int* irn, const int* icn, int* /*iw*/, int* /*liw*/,
            int* ikeep, int* /*iw1*/, int* nsteps, int* /*iflag*/, int* /*icntl*/, double* /*cntl*/,
            int* info, double* ops) {
  std::fill(info, info + 20, 0);
  const int n = *n_ptr, nz = *nz_ptr;
  if (n < 1) {
    info[0] = -1;
    info[1] = n;
    return;
  }
  if (nz < 0) {
    info[0] = -2;
    info[1] = nz;
    return;
  }
  ++statistics.analyses;
  try {
    // Both triangles of the pattern, and the whole diagonal: Eigen's AMD returns the identity
    // for a pattern without diagonal entries (measured: no fill reduction on a grid).
    std::vector<Eigen::Triplet<double, int>> entries;
    entries.reserve(2 * static_cast<std::size_t>(nz) + n);
    for (int k = 0; k < n; ++k) entries.emplace_back(k, k, 1.0);
    int out_of_range = 0;
    for (int t = 0; t < nz; ++t) {
      if (!inRange(irn[t], n) || !inRange(icn[t], n)) {
        ++out_of_range;
        continue;
      }
      if (irn[t] == icn[t]) continue;
      entries.emplace_back(irn[t] - 1, icn[t] - 1, 1.0);
      entries.emplace_back(icn[t] - 1, irn[t] - 1, 1.0);
    }
    Eigen::SparseMatrix<double, Eigen::ColMajor, int> pattern(n, n);
    pattern.setFromTriplets(entries.begin(), entries.end());
    entries.clear();
    entries.shrink_to_fit();
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> ordering;
    Eigen::AMDOrdering<int>()(pattern, ordering);  // indices()(new) = old, as Davis's P
    Keep keep(ikeep, n);
    std::vector<int> pinv(n);
    for (int k = 0; k < n; ++k) {
      keep.perm[k] = ordering.indices()(k);
      pinv[keep.perm[k]] = k;
    }
    // Upper pattern of P A Pᵀ by column, from the strict lower triangle of `pattern`.
    std::vector<int> ap(n + 1, 0), ai;
    ai.reserve(pattern.nonZeros() / 2);
    std::vector<std::vector<int>> rows_of(n);  // small: the columns of P A Pᵀ
    for (int j = 0; j < n; ++j)
      for (Eigen::SparseMatrix<double, Eigen::ColMajor, int>::InnerIterator it(pattern, j); it;
           ++it) {
        const int pi = pinv[it.row()], pj = pinv[j];
        if (pi < pj) rows_of[pj].push_back(pi);
      }
    for (int k = 0; k < n; ++k) {
      ap[k + 1] = ap[k] + static_cast<int>(rows_of[k].size());
      ai.insert(ai.end(), rows_of[k].begin(), rows_of[k].end());
    }
    std::vector<int> flag(n);
    symbolic(n, ap.data(), ai.data(), keep.parent, keep.counts, flag.data());
    std::int64_t lnz = 0;
    double flops = 0;
    for (int k = 0; k < n; ++k) {
      lnz += keep.counts[k];
      flops += double(keep.counts[k]) * keep.counts[k];
    }
    const Layout layout{n, nz, lnz};
    constexpr std::int64_t kMax = std::numeric_limits<int>::max();
    if (layout.integers() > kMax / 8 || layout.reals() > kMax / 8) {
      info[0] = kInfoBreakdown;  // Ipopt multiplies both by its ma27_*_init_factor (5)
      last_breakdown = {3, 0, 0, double(lnz)};
      ++statistics.breakdowns;
      return;
    }
    info[0] = out_of_range > 0 ? 1 : 0;  // MA27: warning, those entries are ignored
    info[1] = out_of_range;
    info[2] = info[4] = static_cast<int>(layout.reals());     // NRLTOT, NRLNEC
    info[3] = info[5] = static_cast<int>(layout.integers());  // NIRTOT, NIRNEC
    info[6] = static_cast<int>(lnz + n);                      // NRLADU
    info[7] = static_cast<int>(lnz + 2 * n + 1);              // NIRADU
    *ops = flops;
    *nsteps = kNstepsFreshAnalysis;
  } catch (const std::exception&) {  // bad_alloc: nothing may leave a C callback
    info[0] = kInfoBreakdown;
    last_breakdown = {3, 0, 0, 0};
    ++statistics.breakdowns;
  }
}

namespace {

// The regions of IW and A that MA27BD and MA27CD share (see Layout).
struct Workspace {
  int *perm, *lp, *li, *ap, *ai, *slot, *pattern, *flag, *lnz_work, *pinv;
  double *ax, *lx, *d, *y, *rowmax;
  Workspace(const Layout& layout, int* iw, double* a)
      : perm(iw + layout.perm()),
        lp(iw + layout.lp()),
        li(iw + layout.li()),
        ap(iw + layout.ap()),
        ai(iw + layout.ai()),
        slot(iw + layout.slot()),
        pattern(iw + layout.pattern()),
        flag(iw + layout.flag()),
        lnz_work(iw + layout.lnzWork()),
        pinv(iw + layout.pinv()),
        ax(a + layout.ax()),
        lx(a + layout.lx()),
        d(a + layout.d()),
        y(a + layout.y()),
        rowmax(a + layout.rowmax()) {}
};

// A fresh header unless IW holds ours for this N, NZ and analysis.
void validateHeader(int* header, int* nsteps, int n, int nz, std::int64_t lnz) {
  if (*nsteps != kNstepsStateValid || header[kHeaderMagic] != kMagic || header[kHeaderN] != n ||
      header[kHeaderNz] != nz || header[kHeaderLnz] != lnz) {
    std::fill(header, header + kHeaderSize, 0);
    header[kHeaderMagic] = kMagic;
    header[kHeaderN] = n;
    header[kHeaderNz] = nz;
    header[kHeaderLnz] = static_cast<int>(lnz);
    *nsteps = kNstepsStateValid;
  }
}

// P, Lp from the analysis; the upper pattern of P A Pᵀ by column (counting sort), and where each
// triplet's value goes in it.
void buildStructure(int n, int nz, const int* irn, const int* icn, const Keep& keep,
                    const Workspace& w) {
  for (int k = 0; k < n; ++k) {
    w.perm[k] = keep.perm[k];
    w.pinv[w.perm[k]] = k;
  }
  w.lp[0] = 0;
  for (int k = 0; k < n; ++k) w.lp[k + 1] = w.lp[k] + keep.counts[k];
  std::fill(w.ap, w.ap + n + 1, 0);
  for (int t = 0; t < nz; ++t)
    if (inRange(irn[t], n) && inRange(icn[t], n))
      ++w.ap[std::max(w.pinv[irn[t] - 1], w.pinv[icn[t] - 1]) + 1];
  for (int k = 0; k < n; ++k) w.ap[k + 1] += w.ap[k];
  std::copy(w.ap, w.ap + n, w.flag);  // next free place per column
  for (int t = 0; t < nz; ++t) {
    w.slot[t] = -1;
    if (!inRange(irn[t], n) || !inRange(icn[t], n)) continue;
    const int pi = w.pinv[irn[t] - 1], pj = w.pinv[icn[t] - 1];
    const int column = std::max(pi, pj);
    w.slot[t] = w.flag[column]++;
    w.ai[w.slot[t]] = std::min(pi, pj);
  }
}

// Values: finite, and the hash of the off-diagonal ones (a retrial changes the diagonal only).
// False, with INFO set, for a non-finite value.
bool hashValues(int nz, const int* irn, const int* icn, const double* a, const int* slot, int* info,
                std::uint64_t& hash) {
  hash = 1469598103934665603ull;  // FNV-1a
  for (int t = 0; t < nz; ++t) {
    if (slot[t] < 0) continue;
    if (!std::isfinite(a[t])) {
      info[0] = kInfoBreakdown;
      info[1] = t + 1;
      last_breakdown = {1, irn[t], icn[t], a[t]};
      ++statistics.breakdowns;
      return false;
    }
    if (irn[t] != icn[t]) hash = (hash ^ bitsOf(a[t])) * 1099511628211ull;
  }
  return true;
}

// Keeps the hash in the header; whether the matrix is a retrial (same off-diagonal values) of
// the last one, and counts Ipopt's rejections of a new matrix's inertia.
bool recordRetrial(int* header, std::uint64_t hash) {
  const std::uint32_t hash_low = static_cast<std::uint32_t>(hash),
                      hash_high = static_cast<std::uint32_t>(hash >> 32);
  const bool retrial = header[kHeaderHasHash] &&
                       static_cast<std::uint32_t>(header[kHeaderHashLow]) == hash_low &&
                       static_cast<std::uint32_t>(header[kHeaderHashHigh]) == hash_high;
  header[kHeaderHasHash] = 1;
  header[kHeaderHashLow] = static_cast<int>(hash_low);
  header[kHeaderHashHigh] = static_cast<int>(hash_high);
  if (header[kHeaderPendingFirst]) {
    // The last new matrix was factorised: a retrial now means Ipopt rejected its inertia.
    header[kHeaderRejections] = retrial ? header[kHeaderRejections] + 1 : 0;
    header[kHeaderPendingFirst] = 0;
  }
  return retrial;
}

// The largest magnitude in each row of P A Pᵀ (both triangles), for the relative pivot test.
void rowMaxima(int n, const Workspace& w) {
  std::fill(w.rowmax, w.rowmax + n, 0.0);
  for (int k = 0; k < n; ++k)
    for (int p = w.ap[k]; p < w.ap[k + 1]; ++p) {
      const double magnitude = std::abs(w.ax[p]);
      w.rowmax[k] = std::max(w.rowmax[k], magnitude);
      w.rowmax[w.ai[p]] = std::max(w.rowmax[w.ai[p]], magnitude);
    }
}

// Row k of L and its pivot d_k (before the pivot tests): the pattern is the reach of column
// k's entries in the elimination tree.
double eliminateRow(int n, int k, const Keep& keep, const Workspace& w,
                    bool static_regularisation) {
  w.y[k] = 0;
  int top = n;
  w.flag[k] = k;
  w.lnz_work[k] = 0;
  for (int p = w.ap[k]; p < w.ap[k + 1]; ++p) {
    int i = w.ai[p];
    w.y[i] += w.ax[p];  // duplicates summed
    int length = 0;
    for (; w.flag[i] != k; i = keep.parent[i]) {
      w.pattern[length++] = i;
      w.flag[i] = k;
    }
    while (length > 0) w.pattern[--top] = w.pattern[--length];
  }
  double pivot = w.y[k];  // a_kk (P A Pᵀ)
  if (static_regularisation && pivot <= 0) pivot -= kStaticRegularisation;
  w.y[k] = 0;
  for (; top < n; ++top) {
    const int i = w.pattern[top];
    const double yi = w.y[i];
    w.y[i] = 0;
    const int end = w.lp[i] + w.lnz_work[i];
    for (int p = w.lp[i]; p < end; ++p) w.y[w.li[p]] -= w.lx[p] * yi;
    const double l_ki = yi / w.d[i];
    pivot -= l_ki * yi;
    w.li[end] = k;
    w.lx[end] = l_ki;
    ++w.lnz_work[i];
  }
  return pivot;
}

// Numeric factorisation (Davis's ldl_numeric), rows of P A Pᵀ one by one. True with the number
// of negative pivots in INFO(15), or false with INFO set for a breakdown or a singular matrix.
bool factorise(int n, int nz, const double* a, const Keep& keep, const Workspace& w,
               bool static_regularisation, int* info) {
  for (int t = 0; t < nz; ++t)
    if (w.slot[t] >= 0) w.ax[w.slot[t]] = a[t];
  rowMaxima(n, w);
  int negative = 0;
  for (int k = 0; k < n; ++k) {
    const double pivot = eliminateRow(n, k, keep, w, static_regularisation);
    if (!std::isfinite(pivot)) {
      info[0] = kInfoBreakdown;
      info[1] = k + 1;
      last_breakdown = {2, w.perm[k] + 1, w.perm[k] + 1, pivot};
      ++statistics.breakdowns;
      return false;
    }
    if (pivot == 0 || std::abs(pivot) < kRelativePivotTolerance * w.rowmax[k]) {
      std::fill(w.y, w.y + n, 0.0);
      info[0] = 3;  // singular: Ipopt perturbs (δ_c, and δ_w)
      info[1] = k;  // pivots taken before the zero one (MA27: the rank)
      ++statistics.singular;
      return false;
    }
    w.d[k] = pivot;
    if (pivot < 0) ++negative;
  }
  info[14] = negative;
  return true;
}

}  // namespace

void ma27bd(int* n_ptr, int* nz_ptr, const int* irn, const int* icn, double* a, int* la, int* iw,
            int* liw, int* ikeep, int* nsteps, int* maxfrt, int* /*iw1*/, int* icntl,
            double* /*cntl*/, int* info) {
  std::fill(info, info + 20, 0);
  const int n = *n_ptr, nz = *nz_ptr;
  if (n < 1 || nz < 0) {
    info[0] = n < 1 ? -1 : -2;
    return;
  }
  Keep keep(ikeep, n);
  std::int64_t lnz = 0;
  for (int k = 0; k < n; ++k) lnz += keep.counts[k];
  const Layout layout{n, nz, lnz};
  *maxfrt = n;  // MA27CD's W: our work vector
  if (*liw < layout.integers() || *la < layout.reals()) {
    // Ipopt reallocates IW and A (values lost) and calls again.
    info[0] = *liw < layout.integers() ? -3 : -4;
    info[1] = static_cast<int>(*liw < layout.integers() ? layout.integers() : layout.reals());
    *nsteps = kNstepsFreshAnalysis;
    return;
  }
  int* header = iw;
  validateHeader(header, nsteps, n, nz, lnz);
  header[kHeaderFactorValid] = 0;
  const Workspace work(layout, iw, a);
  if (!header[kHeaderStructureReady]) {
    buildStructure(n, nz, irn, icn, keep, work);
    header[kHeaderStructureReady] = 1;
  }
  std::uint64_t hash = 0;
  if (!hashValues(nz, irn, icn, a, work.slot, info, hash)) return;
  const bool retrial = recordRetrial(header, hash);
  const bool static_regularisation = icntl[kIcntlStaticRegularisation] != 0;
  if (!retrial && icntl[kIcntlSkipDoomedTrial] != 0 &&
      header[kHeaderRejections] >= kRejectionsBeforeSkip &&
      header[kHeaderSkips] < kProbeInterval - 1) {
    ++header[kHeaderSkips];
    ++statistics.skipped;
    info[14] = n;  // never the inertia (n_x + n_s, m) Ipopt asks for: "wrong inertia"
    return;
  }
  ++statistics.factorizations;
  if (!factorise(n, nz, a, keep, work, static_regularisation, info)) return;
  header[kHeaderFactorValid] = 1;
  if (!retrial) {
    header[kHeaderPendingFirst] = 1;
    header[kHeaderSkips] = 0;
  }
}

void ma27cd(int* n_ptr, double* a, int* /*la*/, int* iw, int* /*liw*/, double* w, int* maxfrt,
            double* rhs, int* /*iw1*/, int* /*nsteps*/, int* /*icntl*/, double* /*cntl*/) {
  const int n = *n_ptr;
  const int* header = iw;
  if (header[kHeaderMagic] != kMagic || header[kHeaderN] != n || !header[kHeaderFactorValid] ||
      *maxfrt < n) {
    // No factor of the last matrix (skipped or failed): never a stale solution.
    std::fill(rhs, rhs + n, std::numeric_limits<double>::quiet_NaN());
    return;
  }
  const Layout layout{n, header[kHeaderNz], header[kHeaderLnz]};
  const int* perm = iw + layout.perm();
  const int* lp = iw + layout.lp();
  const int* li = iw + layout.li();
  const double* lx = a + layout.lx();
  const double* d = a + layout.d();
  for (int k = 0; k < n; ++k) w[k] = rhs[perm[k]];  // P b
  for (int j = 0; j < n; ++j)                       // L z = P b
    for (int p = lp[j]; p < lp[j + 1]; ++p) w[li[p]] -= lx[p] * w[j];
  for (int j = 0; j < n; ++j) w[j] /= d[j];  // D
  for (int j = n - 1; j >= 0; --j)           // Lᵀ
    for (int p = lp[j]; p < lp[j + 1]; ++p) w[j] -= lx[p] * w[li[p]];
  for (int k = 0; k < n; ++k) rhs[perm[k]] = w[k];  // x = Pᵀ
}

}  // namespace omniplan::kkt

// The C entry points Ipopt calls (HSLLoader.h's ma27*_t), one name each, so that nothing here
// clashes with libipopt's own ma27ad_ … (its stubs that call through these pointers).
extern "C" {
static void omniplan_kkt_ma27id(ipfint* icntl, double* cntl) {
  omniplan::kkt::ma27id(icntl, cntl);
}
static void omniplan_kkt_ma27ad(ipfint* n, ipfint* nz, const ipfint* irn, const ipfint* icn,
                                ipfint* iw, ipfint* liw, ipfint* ikeep, ipfint* iw1, ipfint* nsteps,
                                ipfint* iflag, ipfint* icntl, double* cntl, ipfint* info,
                                double* ops) {
  omniplan::kkt::ma27ad(n, nz, irn, icn, iw, liw, ikeep, iw1, nsteps, iflag, icntl, cntl, info,
                        ops);
}
static void omniplan_kkt_ma27bd(ipfint* n, ipfint* nz, const ipfint* irn, const ipfint* icn,
                                double* a, ipfint* la, ipfint* iw, ipfint* liw, ipfint* ikeep,
                                ipfint* nsteps, ipfint* maxfrt, ipfint* iw1, ipfint* icntl,
                                double* cntl, ipfint* info) {
  omniplan::kkt::ma27bd(n, nz, irn, icn, a, la, iw, liw, ikeep, nsteps, maxfrt, iw1, icntl, cntl,
                        info);
}
static void omniplan_kkt_ma27cd(ipfint* n, double* a, ipfint* la, ipfint* iw, ipfint* liw,
                                double* w, ipfint* maxfrt, double* rhs, ipfint* iw1, ipfint* nsteps,
                                ipfint* icntl, double* cntl) {
  omniplan::kkt::ma27cd(n, a, la, iw, liw, w, maxfrt, rhs, iw1, nsteps, icntl, cntl);
}
}

namespace omniplan::kkt {

void registerKktFactorization() {
  static std::once_flag once;
  std::call_once(once, [] {
    LSL_setMA27(omniplan_kkt_ma27ad, omniplan_kkt_ma27bd, omniplan_kkt_ma27cd, omniplan_kkt_ma27id);
  });
}

KktStatistics kktStatistics() {
  return statistics;
}

void resetKktStatistics() {
  statistics = {};
  last_breakdown = {};
}

std::string lastKktBreakdown() {
  const Breakdown& b = last_breakdown;
  char text[160];
  switch (b.kind) {
    case 1:
      std::snprintf(text, sizeof text, "KKT matrix entry (%d, %d) is %g", b.row, b.column, b.value);
      return text;
    case 2:
      std::snprintf(text, sizeof text,
                    "LDLT breakdown: pivot of KKT row %d is %g (overflow in the factor)", b.row,
                    b.value);
      return text;
    case 3:
      return "LDLT analysis failed (out of memory or the factor is too large)";
    default:
      return "";
  }
}

}  // namespace omniplan::kkt
