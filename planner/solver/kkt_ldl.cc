// KktLdl (kkt_ldl.h): the sparse 1x1 elimination, the dense Bunch-Kaufman tail, and the layout of
// the factors in MA27's arrays.
#include "planner/solver/kkt_ldl.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <numeric>
#include <vector>

#include <HSLLoader.h>

extern "C" {
// LAPACK (linked with Ipopt): Bunch-Kaufman factorisation of a symmetric matrix and its solve.
void dsytrf_(const char* uplo, const int* n, double* a, const int* lda, int* ipiv, double* work, const int* lwork,
             int* info);
void dsytrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda, const int* ipiv,
             double* b, const int* ldb, int* info);
}

namespace spingrasp::kkt_ldl {
namespace {

// A row is eliminated as a 1x1 pivot only while it touches at most this many rows not yet
// eliminated: its elimination costs the square of that, and a denser row is cheaper in the tail.
constexpr int kMaxSparseDegree = 48;
// The least pivot threshold u of the sparse part (MA57's default; Ipopt asks MA27 for 1e-8).
constexpr double kMinThreshold = 1e-2;

// IW's header: what Solve needs to find the factors.
constexpr int kMagic = 0x4b4b544c;  // "KKTL"
enum Header { kHMagic, kHN, kHBlocks, kHTail, kHEntries, kHValues, kHSize };

// The sparse part is a sequence of pivot blocks (1x1 or 2x2), each with the rows below it that it
// touches (its entries) and, per entry, one L value per pivot row; then the tail. Where the pieces
// start, given the counts (the same arithmetic in Factorise and Solve).
struct Layout {
  int blocks = 0, tail = 0, entries = 0, values = 0;
  // IW: header | block sizes | block rows (2 per block, -1 for a 1x1's second) | entry starts |
  //     value starts | entry rows | tail rows | the tail's Bunch-Kaufman pivots
  std::int64_t iw_sizes() const { return kHSize; }
  std::int64_t iw_rows() const { return iw_sizes() + blocks; }
  std::int64_t iw_entry_starts() const { return iw_rows() + 2 * static_cast<std::int64_t>(blocks); }
  std::int64_t iw_value_starts() const { return iw_entry_starts() + blocks + 1; }
  std::int64_t iw_entry_rows() const { return iw_value_starts() + blocks + 1; }
  std::int64_t iw_tail_rows() const { return iw_entry_rows() + entries; }
  std::int64_t iw_tail_pivots() const { return iw_tail_rows() + tail; }
  std::int64_t iw_size() const { return iw_tail_pivots() + tail; }
  // A: the blocks' D (3 per block: d11, d21, d22) | L's values | the tail's dense factor (tail^2)
  std::int64_t a_values() const { return 3 * static_cast<std::int64_t>(blocks); }
  std::int64_t a_tail() const { return a_values() + values; }
  std::int64_t a_size() const { return a_tail() + static_cast<std::int64_t>(tail) * tail; }
};

// Scratch of one factorisation: the matrix as a dense lower triangle (only the touched entries are
// ever nonzero, and they are cleared at the end, so the buffer is all zero between calls), its
// pattern as adjacency lists. Kept per thread to avoid reallocating an n^2 buffer every call.
struct Scratch {
  std::vector<double> value;             // n x n, entry (max(i,j), min(i,j)) at min * n + max
  std::vector<std::uint8_t> linked;      // the same indexing: off-diagonal pattern
  std::vector<std::int64_t> touched;     // entries to clear afterwards
  std::vector<std::vector<int>> adjacent;
  void Reset(int n) {
    const std::size_t nn = static_cast<std::size_t>(n) * n;
    if (value.size() < nn) {
      value.assign(nn, 0.0);
      linked.assign(nn, 0);
    }
    touched.clear();
    if (adjacent.size() < static_cast<std::size_t>(n)) adjacent.resize(n);
    for (int i = 0; i < n; ++i) adjacent[i].clear();
  }
  void Clear() {
    for (std::int64_t k : touched) {
      value[k] = 0.0;
      linked[k] = 0;
    }
    touched.clear();
  }
};

inline std::int64_t Index(int n, int i, int j) {
  return i >= j ? static_cast<std::int64_t>(j) * n + i : static_cast<std::int64_t>(i) * n + j;
}

// Negative eigenvalues of the block diagonal D that dsytrf leaves (1x1 and 2x2 blocks), and whether a
// block is singular (|d| <= zero for a 1x1, det == 0 for a 2x2).
void TailInertia(int t, const double* f, const int* ipiv, double zero, int* negative, bool* singular) {
  for (int k = 0; k < t;) {
    if (ipiv[k] > 0) {
      const double d = f[static_cast<std::int64_t>(k) * t + k];
      if (!(std::abs(d) > zero)) *singular = true;
      else if (d < 0) ++*negative;
      k += 1;
    } else {
      const double a = f[static_cast<std::int64_t>(k) * t + k];
      const double b = f[static_cast<std::int64_t>(k) * t + k + 1];
      const double c = f[static_cast<std::int64_t>(k + 1) * t + k + 1];
      const double det = a * c - b * b;
      if (!(det != 0)) *singular = true;
      else if (det < 0) ++*negative;
      else if (a + c < 0) *negative += 2;
      k += 2;
    }
  }
}

// Entry (i, j) will be written: marked for clearing, and put into the pattern if new.
void Link(Scratch& s, int n, int i, int j) {
  const std::int64_t e = Index(n, i, j);
  s.touched.push_back(e);
  if (i != j && !s.linked[e]) {
    s.linked[e] = 1;
    s.adjacent[i].push_back(j);
    s.adjacent[j].push_back(i);
  }
}

// A pivot block of the sparse part: row p alone (q < 0), or rows p and q with
// P = [d d21; d21 d22] and det its determinant.
struct Pivot {
  int p = -1, q = -1;
  double d = 0.0, d21 = 0.0, d22 = 0.0, det = 0.0;
};

// The sparse part's factors, in elimination order (their layout in IW and A: Layout).
struct SparseFactors {
  std::vector<int> block_sizes, block_rows, entry_starts{0}, value_starts{0}, entry_rows, tail_rows;
  std::vector<double> block_d, values;
  int negative = 0;  // negative eigenvalues of the blocks
};

// Row p (IKEEP's c-th candidate) as a pivot: a 1x1 if it passes the threshold test; failing that,
// with its largest neighbour as a 2x2 (a slack with a tiny barrier term and its multiplier, say) if
// that pair passes the 2x2 test (Duff and Reid's, as in MA27 and MA57). On success `neighbours`
// holds the rows below the block it touches. false: p is left for the tail, where it keeps receiving
// the updates.
bool ChoosePivot(int n, int c, int p, const Scratch& s, const std::vector<std::uint8_t>& eliminated, double threshold,
                 double zero, std::vector<int>& neighbours, std::vector<int>& mark, Pivot* pivot) {
  auto value = [&](int i, int j) { return s.value[Index(n, i, j)]; };
  neighbours.clear();
  for (int q : s.adjacent[p])
    if (!eliminated[q]) neighbours.push_back(q);
  if (static_cast<int>(neighbours.size()) > kMaxSparseDegree) return false;
  const double d = value(p, p);
  int largest = -1;
  double column_max = 0.0;
  for (int q : neighbours)
    if (std::abs(value(q, p)) > column_max || largest < 0) {
      column_max = std::abs(value(q, p));
      largest = q;
    }
  int q = -1;  // the 2x2's second row
  double d21 = 0.0, d22 = 0.0, det = 0.0;
  if (!(std::abs(d) > zero && std::abs(d) >= threshold * column_max)) {
    if (largest < 0) return false;
    q = largest;
    // The pair's rows below it: both rows' neighbours but the pair.
    for (int r : neighbours) mark[r] = c;
    for (int r : s.adjacent[q])
      if (!eliminated[r] && r != p && mark[r] != c) {
        mark[r] = c;
        neighbours.push_back(r);
      }
    neighbours.erase(std::remove(neighbours.begin(), neighbours.end(), q), neighbours.end());
    if (static_cast<int>(neighbours.size()) > kMaxSparseDegree) return false;
    d21 = value(q, p);
    d22 = value(q, q);
    det = d * d22 - d21 * d21;
    double max_p = 0.0, max_q = 0.0;
    for (int r : neighbours) {
      max_p = std::max(max_p, std::abs(value(r, p)));
      max_q = std::max(max_q, std::abs(value(r, q)));
    }
    // |P^-1| (max_p, max_q)' <= 1 / threshold, row by row.
    if (!(std::abs(det) > zero * zero && std::abs(det) > 0.0) ||
        !((std::abs(d22) * max_p + std::abs(d21) * max_q) * threshold <= std::abs(det)) ||
        !((std::abs(d21) * max_p + std::abs(d) * max_q) * threshold <= std::abs(det)))
      return false;
  }
  *pivot = Pivot{p, q, d, d21, d22, det};
  return true;
}

// Eliminates the pivot block: its D and its column of L, (l_rp, l_rq) = (a_rp, a_rq) P^-1 for the
// rows r below it, then the Schur complement on those rows, a_rt -= l_r . (a_tp, a_tq) for every
// pair r >= t.
void EliminateBlock(int n, const Pivot& pv, const std::vector<int>& neighbours, Scratch& s,
                    std::vector<std::uint8_t>& eliminated, SparseFactors& f) {
  auto value = [&](int i, int j) -> double& { return s.value[Index(n, i, j)]; };
  const int p = pv.p, q = pv.q;
  const double d = pv.d, d21 = pv.d21, d22 = pv.d22, det = pv.det;
  eliminated[p] = 1;
  f.block_rows.push_back(p);
  f.block_rows.push_back(q);
  f.block_d.push_back(d);
  f.block_d.push_back(d21);
  f.block_d.push_back(d22);
  const std::size_t first = f.values.size();
  if (q < 0) {
    f.block_sizes.push_back(1);
    if (d < 0) ++f.negative;
    for (int r : neighbours) {
      f.entry_rows.push_back(r);
      f.values.push_back(value(r, p) / d);
    }
  } else {
    eliminated[q] = 1;
    f.block_sizes.push_back(2);
    if (det < 0) f.negative += 1;
    else if (d + d22 < 0) f.negative += 2;
    for (int r : neighbours) {
      const double ap = value(r, p), aq = value(r, q);
      f.entry_rows.push_back(r);
      f.values.push_back((ap * d22 - aq * d21) / det);
      f.values.push_back((aq * d - ap * d21) / det);
    }
  }
  f.entry_starts.push_back(static_cast<int>(f.entry_rows.size()));
  f.value_starts.push_back(static_cast<int>(f.values.size()));
  const int size = q < 0 ? 1 : 2;
  for (std::size_t x = 0; x < neighbours.size(); ++x) {
    const int r = neighbours[x];
    const double* l = &f.values[first + size * x];
    for (std::size_t y = 0; y <= x; ++y) {
      const int t = neighbours[y];
      double update = l[0] * value(t, p);
      if (size == 2) update += l[1] * value(t, q);
      Link(s, n, r, t);
      value(r, t) -= update;
    }
  }
}

// The sparse part, in IKEEP's order, each row taken as a pivot if ChoosePivot finds one; the rows
// left over are the tail's, in the same order. The threshold is at least kMinThreshold, whatever
// Ipopt asks: a tail a little larger is cheap, a tiny pivot's growth is not.
SparseFactors EliminateSparse(int n, const int* ikeep, double u, double zero, Scratch& s) {
  const double threshold = std::max(u, kMinThreshold);
  std::vector<std::uint8_t> eliminated(n, 0);
  SparseFactors f;
  std::vector<int> neighbours, mark(n, -1);
  for (int c = 0; c < n; ++c) {
    const int p = ikeep[c];
    if (eliminated[p]) continue;  // the second row of an earlier 2x2
    Pivot pivot;
    if (!ChoosePivot(n, c, p, s, eliminated, threshold, zero, neighbours, mark, &pivot)) continue;
    EliminateBlock(n, pivot, neighbours, s, eliminated, f);
  }
  for (int c = 0; c < n; ++c)
    if (!eliminated[ikeep[c]]) f.tail_rows.push_back(ikeep[c]);
  return f;
}

// The tail, dense (lower triangle, column-major), factorised in place by dsytrf; its inertia added
// to *negative. false: LAPACK refused an argument (its status in *status).
bool FactoriseTail(int n, const std::vector<int>& tail_rows, Scratch& s, double zero, double* tail, int* tail_pivots,
                   int* negative, bool* singular, int* status) {
  const int t = static_cast<int>(tail_rows.size());
  for (int y = 0; y < t; ++y)
    for (int x = y; x < t; ++x) {
      const std::int64_t e = Index(n, tail_rows[x], tail_rows[y]);
      tail[static_cast<std::int64_t>(y) * t + x] = (x == y || s.linked[e]) ? s.value[e] : 0.0;
    }
  s.Clear();
  *status = 0;
  if (t > 0) {
    int lwork = -1;
    double query = 0.0;
    dsytrf_("L", &t, tail, &t, tail_pivots, &query, &lwork, status);
    lwork = std::max(1, static_cast<int>(query));
    std::vector<double> work(lwork);
    dsytrf_("L", &t, tail, &t, tail_pivots, work.data(), &lwork, status);
    if (*status < 0) return false;
    TailInertia(t, tail, tail_pivots, zero, negative, singular);
  }
  return true;
}

// The header and the sparse part's factors into IW and A, where Solve finds them (Layout).
void StoreFactors(int n, const Layout& l, const SparseFactors& f, int* iw, double* a) {
  iw[kHMagic] = kMagic;
  iw[kHN] = n;
  iw[kHBlocks] = l.blocks;
  iw[kHTail] = l.tail;
  iw[kHEntries] = l.entries;
  iw[kHValues] = l.values;
  std::copy(f.block_sizes.begin(), f.block_sizes.end(), iw + l.iw_sizes());
  std::copy(f.block_rows.begin(), f.block_rows.end(), iw + l.iw_rows());
  std::copy(f.entry_starts.begin(), f.entry_starts.end(), iw + l.iw_entry_starts());
  std::copy(f.value_starts.begin(), f.value_starts.end(), iw + l.iw_value_starts());
  std::copy(f.entry_rows.begin(), f.entry_rows.end(), iw + l.iw_entry_rows());
  std::copy(f.tail_rows.begin(), f.tail_rows.end(), iw + l.iw_tail_rows());
  std::copy(f.block_d.begin(), f.block_d.end(), a);
  std::copy(f.values.begin(), f.values.end(), a + l.a_values());
}

}  // namespace

void Initialise(int* icntl, double* cntl) {
  std::fill(icntl, icntl + 30, 0);
  std::fill(cntl, cntl + 5, 0.0);
  cntl[0] = 0.1;  // u, as MA27
}

void Analyse(int* n_in, int* nz_in, const int* irn, const int* icn, int* /*iw*/, int* /*liw*/, int* ikeep,
             int* /*iw1*/, int* nsteps, int* iflag, int* /*icntl*/, double* /*cntl*/, int* info, double* ops) {
  std::fill(info, info + 20, 0);
  const int n = *n_in, nz = *nz_in;
  if (n < 1 || nz < 0) {
    info[0] = n < 1 ? -1 : -2;
    *iflag = info[0];
    return;
  }
  // Off-diagonal pattern, each pair once.
  std::vector<std::int64_t> pairs;
  pairs.reserve(nz);
  for (int k = 0; k < nz; ++k) {
    const int i = irn[k] - 1, j = icn[k] - 1;
    if (i < 0 || i >= n || j < 0 || j >= n) {
      info[0] = 1;  // as MA27 (a warning there; Ipopt treats any flag as fatal)
      info[1] = k + 1;
      *iflag = 1;
      return;
    }
    if (i != j) pairs.push_back(Index(n, i, j));
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  std::vector<int> degree(n, 0);
  for (std::int64_t p : pairs) {
    ++degree[p / n];
    ++degree[p % n];
  }
  // Candidates for 1x1 elimination in order of their degree (slacks, then the rows that touch few
  // variables; the variables, which every row touches, last): IKEEP(1..n).
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return degree[a] < degree[b]; });
  std::copy(order.begin(), order.end(), ikeep);
  // Advised sizes if nothing is deferred and fill is ignored (Ipopt allocates a multiple of them;
  // Factorise asks for more through -3 / -4 if that was short).
  Layout l;
  for (int i = 0; i < n; ++i) {
    if (degree[i] <= kMaxSparseDegree) {
      ++l.blocks;
      l.entries += degree[i];
    }
  }
  l.tail = n - l.blocks;
  l.entries /= 2;
  l.values = l.entries;
  info[4] = static_cast<int>(std::min<std::int64_t>(l.a_size() + n, INT32_MAX));
  info[5] = static_cast<int>(std::min<std::int64_t>(l.iw_size() + n, INT32_MAX));
  *nsteps = 1;
  *iflag = 0;
  *ops = static_cast<double>(l.tail) * l.tail * l.tail / 3.0;
}

void Factorise(int* n_in, int* nz_in, const int* irn, const int* icn, double* a, int* la, int* iw, int* liw,
               int* ikeep, int* /*nsteps*/, int* maxfrt, int* /*iw1*/, int* /*icntl*/, double* cntl, int* info) {
  std::fill(info, info + 20, 0);
  const int n = *n_in, nz = *nz_in;
  const double u = cntl[0], zero = cntl[2];
  thread_local Scratch s;
  s.Reset(n);
  for (int k = 0; k < nz; ++k) {
    const int i = irn[k] - 1, j = icn[k] - 1;
    Link(s, n, i, j);
    s.value[Index(n, i, j)] += a[k];
  }
  SparseFactors f = EliminateSparse(n, ikeep, u, zero, s);

  Layout l;
  l.blocks = static_cast<int>(f.block_sizes.size());
  l.tail = static_cast<int>(f.tail_rows.size());
  l.entries = static_cast<int>(f.entry_rows.size());
  l.values = static_cast<int>(f.values.size());
  if (l.iw_size() > *liw || l.a_size() > *la) {
    const bool iw_short = l.iw_size() > *liw;
    info[0] = iw_short ? -3 : -4;
    info[1] = static_cast<int>(std::min<std::int64_t>(iw_short ? l.iw_size() : l.a_size(), INT32_MAX));
    s.Clear();
    return;
  }
  bool singular = false;
  int status = 0;
  if (!FactoriseTail(n, f.tail_rows, s, zero, a + l.a_tail(), iw + l.iw_tail_pivots(), &f.negative, &singular,
                     &status)) {
    // An argument LAPACK refused: an internal error. A negative flag Ipopt does not read as memory
    // (-3, -4) or singularity (-5) makes it a fatal error of the linear solver.
    info[0] = -6;
    info[1] = status;
    return;
  }
  StoreFactors(n, l, f, iw, a);
  *maxfrt = std::max(1, l.tail);
  info[14] = f.negative;
  if (singular) {
    info[0] = 3;
    info[1] = n - 1;  // a rank below n (MA27 gives the rank; Ipopt only needs the flag)
  }
}

void Solve(int* n, double* a, int* /*la*/, int* iw, int* /*liw*/, double* w, int* /*maxfrt*/, double* rhs,
           int* /*iw1*/, int* /*nsteps*/, int* /*icntl*/, double* /*cntl*/) {
  assert(iw[kHMagic] == kMagic && iw[kHN] == *n && "Solve needs the arrays of a successful Factorise");
  (void)n;
  Layout l;
  l.blocks = iw[kHBlocks];
  l.tail = iw[kHTail];
  l.entries = iw[kHEntries];
  l.values = iw[kHValues];
  const int* sizes = iw + l.iw_sizes();
  const int* rows = iw + l.iw_rows();
  const int* entry_starts = iw + l.iw_entry_starts();
  const int* value_starts = iw + l.iw_value_starts();
  const int* entry_rows = iw + l.iw_entry_rows();
  const int* tail_rows = iw + l.iw_tail_rows();
  const int* tail_pivots = iw + l.iw_tail_pivots();
  const double* block_d = a;
  const double* values = a + l.a_values();
  // L y = b, block by block in elimination order.
  for (int k = 0; k < l.blocks; ++k) {
    const double y0 = rhs[rows[2 * k]], y1 = sizes[k] == 2 ? rhs[rows[2 * k + 1]] : 0.0;
    const double* v = values + value_starts[k];
    for (int e = entry_starts[k]; e < entry_starts[k + 1]; ++e, v += sizes[k])
      rhs[entry_rows[e]] -= sizes[k] == 2 ? v[0] * y0 + v[1] * y1 : v[0] * y0;
  }
  // The tail's block, solved with its Bunch-Kaufman factors.
  const int t = l.tail;
  if (t > 0) {
    for (int x = 0; x < t; ++x) w[x] = rhs[tail_rows[x]];
    const int one = 1;
    int status = 0;
    dsytrs_("L", &t, &one, a + l.a_tail(), &t, tail_pivots, w, &t, &status);
    for (int x = 0; x < t; ++x) rhs[tail_rows[x]] = w[x];
  }
  // D z = y for each block, then L^T x = z in reverse order.
  for (int k = 0; k < l.blocks; ++k) {
    const double* d = block_d + 3 * k;
    double& y0 = rhs[rows[2 * k]];
    if (sizes[k] == 1) {
      y0 /= d[0];
    } else {
      double& y1 = rhs[rows[2 * k + 1]];
      const double det = d[0] * d[2] - d[1] * d[1];
      const double z0 = (d[2] * y0 - d[1] * y1) / det, z1 = (d[0] * y1 - d[1] * y0) / det;
      y0 = z0;
      y1 = z1;
    }
  }
  for (int k = l.blocks - 1; k >= 0; --k) {
    double s0 = 0.0, s1 = 0.0;
    const double* v = values + value_starts[k];
    for (int e = entry_starts[k]; e < entry_starts[k + 1]; ++e, v += sizes[k]) {
      const double x = rhs[entry_rows[e]];
      s0 += v[0] * x;
      if (sizes[k] == 2) s1 += v[1] * x;
    }
    rhs[rows[2 * k]] -= s0;
    if (sizes[k] == 2) rhs[rows[2 * k + 1]] -= s1;
  }
}

void RegisterWithIpopt() {
  static std::once_flag once;
  std::call_once(once, [] {
    LSL_setMA27(&Analyse, &Factorise, &Solve, &Initialise);
  });
}

}  // namespace spingrasp::kkt_ldl
