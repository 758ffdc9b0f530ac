// installFastSerialOps(): every replaced kernel against Debian's original serial kernel on the
// same inputs, called through the generic N_V* API (the pristine vector dispatches to Debian's
// kernel, the fast one to ours), aliased outputs included.
//
// Tolerances: the element-wise kernels do the same arithmetic as Debian's (one product and one
// sum per element, no FMA in this build), so they must agree bitwise; the one exception is
// N_VLinearSum with a == b or a == -b (|a| != 1), where Debian factors the coefficient out,
// a (x + y), while ours computes a x + a y: both are within eps |a| (|x| + |y|) of the exact
// value, so they may differ by 2 eps |a| (|x| + |y|). Reductions sum in index order in both, but
// the order is not part of the contract: a sum of n terms is within n eps sum|terms| of the exact
// value whatever the order (Higham, recursive summation), so two orders differ by at most
// 2 n eps sum|terms|. Selections (max norm, min) do no arithmetic and must agree exactly.
#include <gtest/gtest.h>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "morpheus/integrate/nvector_ops.hpp"
namespace test_nvector_ops {  // the file's own names (the tests compile in unity batches)

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr sunindextype kLengths[] = {1, 13, 37, 100};

enum class Fill {
  kSigned,    // uniform in [-10, 10], about one entry in five exactly zero (and one -0.0)
  kNonzero,   // random sign, magnitude in [0.1, 10] (denominators)
  kWeights,   // uniform in [0.01, 2] (error weights)
  kMask,      // entries from {-1, 0, 0.5, 1} (id vectors: > 0 selects)
};

std::uint64_t bits(double v) {
  std::uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  return u;
}

// Worst-case measured differences, printed at the end of each test.
struct Worst {
  double rel = 0.0;  // |fast - ref| / bound-scale for reductions
  long mismatched_bits = 0;
  void print(const char* what) const {
    std::printf("[nvector] %-34s worst |diff|/(n eps sum|terms|) = %.3g, bitwise mismatches = %ld\n", what, rel,
                mismatched_bits);
  }
};

// Pristine (Debian kernels, fused and vector-array ops enabled) and fast templates of one
// length in one context, and pairs of clones holding identical data.
class Bank {
 public:
  Bank(SUNContext ctx, sunindextype n) : n_(n) {
    ref_tmpl_ = N_VNew_Serial(n, ctx);
    fast_tmpl_ = N_VNew_Serial(n, ctx);
    EXPECT_NE(ref_tmpl_, nullptr);
    EXPECT_NE(fast_tmpl_, nullptr);
    // Debian ships the fused / vector-array kernels disabled; enable them so that the generic
    // API dispatches to Debian's versions (not to the generic fallback loops) for comparison.
    EXPECT_EQ(N_VEnableFusedOps_Serial(ref_tmpl_, SUNTRUE), 0);
    morpheus::installFastSerialOps(fast_tmpl_);
  }
  ~Bank() {
    for (N_Vector v : owned_) N_VDestroy(v);
    N_VDestroy(ref_tmpl_);
    N_VDestroy(fast_tmpl_);
  }
  Bank(const Bank&) = delete;
  Bank& operator=(const Bank&) = delete;

  sunindextype n() const { return n_; }
  N_Vector refTemplate() const { return ref_tmpl_; }
  N_Vector fastTemplate() const { return fast_tmpl_; }

  struct Pair {
    N_Vector ref, fast;
  };
  Pair pair(std::mt19937& rng, Fill fill) {
    Pair p{N_VClone(ref_tmpl_), N_VClone(fast_tmpl_)};
    owned_.push_back(p.ref);
    owned_.push_back(p.fast);
    double* r = N_VGetArrayPointer(p.ref);
    double* f = N_VGetArrayPointer(p.fast);
    std::uniform_real_distribution<double> u(-10.0, 10.0), mag(0.1, 10.0), w(0.01, 2.0);
    std::uniform_int_distribution<int> pick(0, 9);
    for (sunindextype i = 0; i < n_; ++i) {
      double v = 0.0;
      switch (fill) {
        case Fill::kSigned: {
          const int k = pick(rng);
          v = k == 0 ? 0.0 : k == 1 ? -0.0 : u(rng);
          break;
        }
        case Fill::kNonzero:
          v = (pick(rng) < 5 ? -1.0 : 1.0) * mag(rng);
          break;
        case Fill::kWeights:
          v = w(rng);
          break;
        case Fill::kMask: {
          static constexpr double kValues[] = {-1.0, 0.0, 0.5, 1.0};
          v = kValues[pick(rng) % 4];
          break;
        }
      }
      r[i] = f[i] = v;
    }
    return p;
  }
  // Copy the data of `from` into `to` (both sides), to reset an aliased operand.
  static void copy(const Pair& from, const Pair& to) {
    N_VScale_Serial(1.0, from.ref, to.ref);  // Debian's kernel: a plain copy for c == 1
    N_VScale_Serial(1.0, from.fast, to.fast);
  }

 private:
  sunindextype n_;
  N_Vector ref_tmpl_ = nullptr, fast_tmpl_ = nullptr;
  std::vector<N_Vector> owned_;
};

// Entries of ref and fast must be bitwise identical.
void expectSameBits(N_Vector ref, N_Vector fast, const std::string& what, Worst& worst) {
  const sunindextype n = NV_LENGTH_S(ref);
  ASSERT_EQ(NV_LENGTH_S(fast), n);
  const double *r = NV_DATA_S(ref), *f = NV_DATA_S(fast);
  long bad = 0;
  for (sunindextype i = 0; i < n; ++i) {
    if (bits(r[i]) != bits(f[i])) {
      if (bad == 0) ADD_FAILURE() << what << " (n = " << n << "): entry " << i << " Debian " << r[i] << ", fast " << f[i];
      ++bad;
    }
  }
  worst.mismatched_bits += bad;
}

// |fast - ref| <= 2 n eps * scale (two summation orders of n terms with sum|terms| = scale).
void expectReduction(double ref, double fast, sunindextype n, double scale, const std::string& what, Worst& worst) {
  const double bound = 2.0 * static_cast<double>(n) * kEps * scale;
  const double d = std::abs(fast - ref);
  EXPECT_LE(d, bound) << what << " (n = " << n << "): Debian " << ref << ", fast " << fast;
  if (scale > 0.0) worst.rel = std::max(worst.rel, d / (static_cast<double>(n) * kEps * scale));
  if (bits(ref) != bits(fast)) ++worst.mismatched_bits;
}

class FastNVectorOps : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_EQ(SUNContext_Create(nullptr, &ctx_), 0); }
  void TearDown() override { SUNContext_Free(&ctx_); }
  SUNContext ctx_ = nullptr;
  std::mt19937 rng_{20240611u};
};

// The list of kernels installFastSerialOps() promises to replace (nvector_ops.cpp).
#define MORPHEUS_FAST_OPS(X)                                                                             \
  X(nvlinearsum) X(nvconst) X(nvprod) X(nvdiv) X(nvscale) X(nvabs) X(nvinv) X(nvaddconst) X(nvdotprod)   \
  X(nvmaxnorm) X(nvwrmsnorm) X(nvwrmsnormmask) X(nvmin) X(nvwl2norm) X(nvl1norm) X(nvlinearcombination)  \
  X(nvscaleaddmulti) X(nvdotprodmulti) X(nvlinearsumvectorarray) X(nvscalevectorarray)                   \
  X(nvconstvectorarray) X(nvwrmsnormvectorarray) X(nvwrmsnormmaskvectorarray) X(nvdotprodlocal)          \
  X(nvmaxnormlocal) X(nvminlocal) X(nvl1normlocal) X(nvwsqrsumlocal) X(nvwsqrsummasklocal)

}  // namespace

// Without this the comparisons below would pass trivially: every listed op must point to a
// kernel other than Debian's, and the ops it does not list must keep Debian's.
TEST_F(FastNVectorOps, InstallReplacesEveryListedOpAndKeepsTheRest) {
  Bank b(ctx_, 13);
  const N_Vector_Ops r = b.refTemplate()->ops, f = b.fastTemplate()->ops;
#define CHECK_REPLACED(op)                                                                      \
  EXPECT_NE(f->op, nullptr) << #op;                                                             \
  EXPECT_NE(reinterpret_cast<void*>(f->op), reinterpret_cast<void*>(r->op)) << #op " is still Debian's";
  MORPHEUS_FAST_OPS(CHECK_REPLACED)
#undef CHECK_REPLACED
  EXPECT_EQ(f->nvclone, r->nvclone);
  EXPECT_EQ(f->nvdestroy, r->nvdestroy);
  EXPECT_EQ(f->nvgetarraypointer, r->nvgetarraypointer);
  EXPECT_EQ(f->nvcompare, r->nvcompare);
  EXPECT_EQ(f->nvinvtest, r->nvinvtest);
  EXPECT_EQ(f->nvconstrmask, r->nvconstrmask);
  EXPECT_EQ(f->nvminquotient, r->nvminquotient);
  EXPECT_EQ(N_VGetVectorID(b.fastTemplate()), SUNDIALS_NVEC_SERIAL);
  EXPECT_EQ(N_VGetLength(b.fastTemplate()), 13);
}

// Solvers clone the template (CVodeInit, the nonlinear solver): the clones must carry the fast
// kernels, and so must clones of clones.
TEST_F(FastNVectorOps, ClonesInheritTheFastOps) {
  Bank b(ctx_, 37);
  N_Vector c1 = N_VClone(b.fastTemplate());
  N_Vector c2 = N_VClone(c1);
  N_Vector ce = N_VCloneEmpty(b.fastTemplate());
  ASSERT_TRUE(c1 && c2 && ce);
  EXPECT_EQ(c1->ops->nvlinearsum, b.fastTemplate()->ops->nvlinearsum);
  EXPECT_NE(c1->ops, b.fastTemplate()->ops);  // its own copy of the table, not a shared pointer
  const N_Vector_Ops t = b.fastTemplate()->ops;
#define CHECK_INHERITED(op)                      \
  EXPECT_EQ(c1->ops->op, t->op) << "clone: " #op; \
  EXPECT_EQ(c2->ops->op, t->op) << "clone of clone: " #op; \
  EXPECT_EQ(ce->ops->op, t->op) << "empty clone: " #op;
  MORPHEUS_FAST_OPS(CHECK_INHERITED)
#undef CHECK_INHERITED
  EXPECT_EQ(N_VGetLength(c2), 37);
  N_VDestroy(ce);
  N_VDestroy(c2);
  N_VDestroy(c1);
}

TEST_F(FastNVectorOps, ElementwiseOpsMatchDebianBitwise) {
  Worst w;
  for (sunindextype n : kLengths) {
    Bank b(ctx_, n);
    const auto x = b.pair(rng_, Fill::kSigned), y = b.pair(rng_, Fill::kSigned), d = b.pair(rng_, Fill::kNonzero);
    const auto z = b.pair(rng_, Fill::kSigned);
    // General coefficients and every special case Debian branches on (a or b = +-1, a = 0).
    const double coeffs[][2] = {{0.7, -1.3}, {1.0, 1.0}, {1.0, -1.0}, {-1.0, 1.0}, {1.0, 2.5}, {-3.25, 1.0},
                                {-1.0, 0.37}, {0.41, -1.0}, {-1.0, -1.0}, {0.0, 1.9}, {0.5, 0.5}, {2.0, -2.0}};
    for (const auto& ab : coeffs) {
      N_VLinearSum(ab[0], x.ref, ab[1], y.ref, z.ref);
      N_VLinearSum(ab[0], x.fast, ab[1], y.fast, z.fast);
      expectSameBits(z.ref, z.fast, "linearsum a=" + std::to_string(ab[0]) + " b=" + std::to_string(ab[1]), w);
    }
    for (double c : {-2.5, 0.0, 1e-300, 7.0}) {
      N_VConst(c, z.ref);
      N_VConst(c, z.fast);
      expectSameBits(z.ref, z.fast, "const", w);
    }
    N_VProd(x.ref, y.ref, z.ref);
    N_VProd(x.fast, y.fast, z.fast);
    expectSameBits(z.ref, z.fast, "prod", w);
    N_VDiv(x.ref, d.ref, z.ref);
    N_VDiv(x.fast, d.fast, z.fast);
    expectSameBits(z.ref, z.fast, "div", w);
    for (double c : {1.0, -1.0, 0.3, -7.5, 0.0}) {  // Debian: copy for 1, negation for -1
      N_VScale(c, x.ref, z.ref);
      N_VScale(c, x.fast, z.fast);
      expectSameBits(z.ref, z.fast, "scale c=" + std::to_string(c), w);
    }
    N_VAbs(x.ref, z.ref);
    N_VAbs(x.fast, z.fast);
    expectSameBits(z.ref, z.fast, "abs", w);
    N_VInv(d.ref, z.ref);
    N_VInv(d.fast, z.fast);
    expectSameBits(z.ref, z.fast, "inv", w);
    for (double c : {0.0, -3.3, 1.7}) {
      N_VAddConst(x.ref, c, z.ref);
      N_VAddConst(x.fast, c, z.fast);
      expectSameBits(z.ref, z.fast, "addconst", w);
    }
  }
  w.print("element-wise ops");
}

// a == b and a == -b with |a| != 1 (not a power of two): Debian computes a (x + y) or a (x - y),
// ours a x + a y: equal to within 2 eps |a| (|x| + |y|) (see the header comment), not bitwise.
TEST_F(FastNVectorOps, LinearSumWithEqualOrOppositeCoefficientsMatchesToRounding) {
  long differing = 0, total = 0;
  double worst = 0.0;
  for (sunindextype n : kLengths) {
    Bank b(ctx_, n);
    const auto x = b.pair(rng_, Fill::kSigned), y = b.pair(rng_, Fill::kSigned), z = b.pair(rng_, Fill::kSigned);
    for (const double a : {0.3, -0.7, 3.1}) {
      for (const double sb : {1.0, -1.0}) {
        N_VLinearSum(a, x.ref, sb * a, y.ref, z.ref);
        N_VLinearSum(a, x.fast, sb * a, y.fast, z.fast);
        const double *xd = NV_DATA_S(x.ref), *yd = NV_DATA_S(y.ref), *r = NV_DATA_S(z.ref), *f = NV_DATA_S(z.fast);
        for (sunindextype i = 0; i < n; ++i) {
          const double scale = std::abs(a) * (std::abs(xd[i]) + std::abs(yd[i]));
          EXPECT_LE(std::abs(r[i] - f[i]), 2.0 * kEps * scale) << "a = " << a << ", b = " << sb * a << ", i = " << i;
          if (scale > 0) worst = std::max(worst, std::abs(r[i] - f[i]) / (kEps * scale));
          differing += r[i] != f[i];
          ++total;
        }
      }
    }
  }
  std::printf("[nvector] linearsum a = +-b: %ld of %ld entries differ from Debian's a(x +- y), worst %.3g eps |a|(|x|+|y|)\n",
              differing, total, worst);
}

TEST_F(FastNVectorOps, ReductionsMatchDebian) {
  Worst w;
  for (sunindextype n : kLengths) {
    Bank b(ctx_, n);
    const auto x = b.pair(rng_, Fill::kSigned), y = b.pair(rng_, Fill::kSigned);
    const auto wt = b.pair(rng_, Fill::kWeights), id = b.pair(rng_, Fill::kMask);
    const double *xd = NV_DATA_S(x.ref), *yd = NV_DATA_S(y.ref), *wd = NV_DATA_S(wt.ref), *idd = NV_DATA_S(id.ref);
    double s_xy = 0, s_abs = 0, s_w2 = 0, s_w2m = 0;
    for (sunindextype i = 0; i < n; ++i) {
      s_xy += std::abs(xd[i] * yd[i]);
      s_abs += std::abs(xd[i]);
      s_w2 += (xd[i] * wd[i]) * (xd[i] * wd[i]);
      if (idd[i] > 0) s_w2m += (xd[i] * wd[i]) * (xd[i] * wd[i]);
    }
    const double dn = static_cast<double>(n);
    expectReduction(N_VDotProd(x.ref, y.ref), N_VDotProd(x.fast, y.fast), n, s_xy, "dotprod", w);
    expectReduction(N_VDotProdLocal(x.ref, y.ref), N_VDotProdLocal(x.fast, y.fast), n, s_xy, "dotprodlocal", w);
    expectReduction(N_VL1Norm(x.ref), N_VL1Norm(x.fast), n, s_abs, "l1norm", w);
    expectReduction(N_VL1NormLocal(x.ref), N_VL1NormLocal(x.fast), n, s_abs, "l1normlocal", w);
    expectReduction(N_VWSqrSumLocal(x.ref, wt.ref), N_VWSqrSumLocal(x.fast, wt.fast), n, s_w2, "wsqrsumlocal", w);
    expectReduction(N_VWSqrSumMaskLocal(x.ref, wt.ref, id.ref), N_VWSqrSumMaskLocal(x.fast, wt.fast, id.fast), n,
                    s_w2m, "wsqrsummasklocal", w);
    // Norms: sqrt halves the relative error of the (non-negative) sum; the division by n and the
    // sqrt add one rounding each, covered by the factor 2 n >= 2.
    expectReduction(N_VWrmsNorm(x.ref, wt.ref), N_VWrmsNorm(x.fast, wt.fast), n, std::sqrt(s_w2 / dn), "wrmsnorm", w);
    expectReduction(N_VWrmsNormMask(x.ref, wt.ref, id.ref), N_VWrmsNormMask(x.fast, wt.fast, id.fast), n,
                    std::sqrt(s_w2m / dn), "wrmsnormmask", w);
    expectReduction(N_VWL2Norm(x.ref, wt.ref), N_VWL2Norm(x.fast, wt.fast), n, std::sqrt(s_w2), "wl2norm", w);
    // The mask selects something and not everything (else wrmsnormmask would test nothing new).
    if (n >= 37) {
      EXPECT_GT(s_w2m, 0.0);
      EXPECT_LT(s_w2m, s_w2);
    }
    // Selections: exact. Max norm and min over data with zeros, -0.0 and negative entries.
    EXPECT_EQ(bits(N_VMaxNorm(x.ref)), bits(N_VMaxNorm(x.fast))) << n;
    EXPECT_EQ(bits(N_VMaxNormLocal(x.ref)), bits(N_VMaxNormLocal(x.fast))) << n;
    EXPECT_EQ(bits(N_VMin(x.ref)), bits(N_VMin(x.fast))) << n;
    EXPECT_EQ(bits(N_VMinLocal(x.ref)), bits(N_VMinLocal(x.fast))) << n;
    // And they are right (independent of both kernels).
    EXPECT_EQ(N_VMin(x.fast), *std::min_element(xd, xd + n));
    double mx = 0;
    for (sunindextype i = 0; i < n; ++i) mx = std::max(mx, std::abs(xd[i]));
    EXPECT_EQ(N_VMaxNorm(x.fast), mx);
  }
  // Min of an all-positive vector, of one with the minimum last, and of a single -0.0.
  for (sunindextype n : kLengths) {
    Bank b(ctx_, n);
    const auto p = b.pair(rng_, Fill::kWeights);
    EXPECT_EQ(bits(N_VMin(p.ref)), bits(N_VMin(p.fast)));
    NV_Ith_S(p.ref, n - 1) = NV_Ith_S(p.fast, n - 1) = -5.0;
    EXPECT_EQ(N_VMin(p.fast), -5.0);
    EXPECT_EQ(bits(N_VMin(p.ref)), bits(N_VMin(p.fast)));
  }
  w.print("reductions");
}

TEST_F(FastNVectorOps, FusedOpsMatchDebian) {
  Worst w;
  for (sunindextype n : kLengths) {
    Bank b(ctx_, n);
    std::vector<Bank::Pair> X;
    for (int k = 0; k < 5; ++k) X.push_back(b.pair(rng_, Fill::kSigned));
    const auto z = b.pair(rng_, Fill::kSigned), x = b.pair(rng_, Fill::kSigned);
    std::vector<N_Vector> Xr, Xf;
    for (const auto& p : X) {
      Xr.push_back(p.ref);
      Xf.push_back(p.fast);
    }
    double c[5] = {0.7, -1.9, 3.3, -0.05, 1.25};
    for (int nvec : {1, 2, 5}) {
      ASSERT_EQ(N_VLinearCombination(nvec, c, Xr.data(), z.ref), 0);
      ASSERT_EQ(N_VLinearCombination(nvec, c, Xf.data(), z.fast), 0);
      expectSameBits(z.ref, z.fast, "linearcombination nvec=" + std::to_string(nvec), w);
    }
    double c1[5] = {1.0, -1.0, 2.0, 0.5, -3.0};  // c[0] == 1 (Debian's accumulate branch when aliased)
    ASSERT_EQ(N_VLinearCombination(5, c1, Xr.data(), z.ref), 0);
    ASSERT_EQ(N_VLinearCombination(5, c1, Xf.data(), z.fast), 0);
    expectSameBits(z.ref, z.fast, "linearcombination c0=1", w);

    // scaleaddmulti: Z_k = a_k x + Y_k, into three fresh outputs.
    std::vector<Bank::Pair> Z;
    for (int k = 0; k < 3; ++k) Z.push_back(b.pair(rng_, Fill::kSigned));
    std::vector<N_Vector> Zr, Zf;
    for (const auto& p : Z) {
      Zr.push_back(p.ref);
      Zf.push_back(p.fast);
    }
    double a[3] = {-0.8, 1.0, 2.7};
    for (int nvec : {1, 3}) {
      ASSERT_EQ(N_VScaleAddMulti(nvec, a, x.ref, Xr.data(), Zr.data()), 0);
      ASSERT_EQ(N_VScaleAddMulti(nvec, a, x.fast, Xf.data(), Zf.data()), 0);
      for (int k = 0; k < nvec; ++k) expectSameBits(Zr[k], Zf[k], "scaleaddmulti nvec=" + std::to_string(nvec), w);
    }
    // dotprodmulti
    for (int nvec : {1, 3, 5}) {
      double dr[5] = {}, df[5] = {};
      ASSERT_EQ(N_VDotProdMulti(nvec, x.ref, Xr.data(), dr), 0);
      ASSERT_EQ(N_VDotProdMulti(nvec, x.fast, Xf.data(), df), 0);
      for (int k = 0; k < nvec; ++k) {
        double scale = 0;
        for (sunindextype i = 0; i < n; ++i) scale += std::abs(NV_Ith_S(x.ref, i) * NV_Ith_S(Xr[k], i));
        expectReduction(dr[k], df[k], n, scale, "dotprodmulti", w);
        // and each equals the single dot product of the fast kernels to the same bound
        expectReduction(N_VDotProd(x.fast, Xf[k]), df[k], n, scale, "dotprodmulti vs dotprod", w);
      }
    }
  }
  w.print("fused ops");
}

TEST_F(FastNVectorOps, VectorArrayOpsMatchDebian) {
  Worst w;
  for (sunindextype n : kLengths) {
    Bank b(ctx_, n);
    auto array = [&](int count, Fill fill, std::vector<N_Vector>& r, std::vector<N_Vector>& f) {
      for (int k = 0; k < count; ++k) {
        const auto p = b.pair(rng_, fill);
        r.push_back(p.ref);
        f.push_back(p.fast);
      }
    };
    std::vector<N_Vector> Xr, Xf, Yr, Yf, Zr, Zf, Wr, Wf;
    array(4, Fill::kSigned, Xr, Xf);
    array(4, Fill::kSigned, Yr, Yf);
    array(4, Fill::kSigned, Zr, Zf);
    array(4, Fill::kWeights, Wr, Wf);
    const auto id = b.pair(rng_, Fill::kMask);
    const double ab[][2] = {{0.7, -1.3}, {1.0, 1.0}, {1.0, -1.0}, {-1.0, 1.0}, {1.0, 0.6}, {-2.0, -1.0}, {0.5, 0.5}};
    for (int nvec : {1, 4}) {
      for (const auto& c : ab) {
        ASSERT_EQ(N_VLinearSumVectorArray(nvec, c[0], Xr.data(), c[1], Yr.data(), Zr.data()), 0);
        ASSERT_EQ(N_VLinearSumVectorArray(nvec, c[0], Xf.data(), c[1], Yf.data(), Zf.data()), 0);
        for (int k = 0; k < nvec; ++k) expectSameBits(Zr[k], Zf[k], "linearsumvectorarray", w);
      }
      double sc[4] = {0.3, -1.0, 1.0, 4.1};
      ASSERT_EQ(N_VScaleVectorArray(nvec, sc, Xr.data(), Zr.data()), 0);
      ASSERT_EQ(N_VScaleVectorArray(nvec, sc, Xf.data(), Zf.data()), 0);
      for (int k = 0; k < nvec; ++k) expectSameBits(Zr[k], Zf[k], "scalevectorarray", w);
      ASSERT_EQ(N_VConstVectorArray(nvec, -0.625, Zr.data()), 0);
      ASSERT_EQ(N_VConstVectorArray(nvec, -0.625, Zf.data()), 0);
      for (int k = 0; k < nvec; ++k) expectSameBits(Zr[k], Zf[k], "constvectorarray", w);
      double nr[4] = {}, nf[4] = {}, mr[4] = {}, mf[4] = {};
      ASSERT_EQ(N_VWrmsNormVectorArray(nvec, Xr.data(), Wr.data(), nr), 0);
      ASSERT_EQ(N_VWrmsNormVectorArray(nvec, Xf.data(), Wf.data(), nf), 0);
      ASSERT_EQ(N_VWrmsNormMaskVectorArray(nvec, Xr.data(), Wr.data(), id.ref, mr), 0);
      ASSERT_EQ(N_VWrmsNormMaskVectorArray(nvec, Xf.data(), Wf.data(), id.fast, mf), 0);
      for (int k = 0; k < nvec; ++k) {
        expectReduction(nr[k], nf[k], n, nr[k], "wrmsnormvectorarray", w);
        expectReduction(mr[k], mf[k], n, mr[k], "wrmsnormmaskvectorarray", w);
        // each entry is the single-vector norm (of the fast kernels)
        expectReduction(N_VWrmsNorm(Xf[k], Wf[k]), nf[k], n, nf[k], "wrmsnormvectorarray vs wrmsnorm", w);
        expectReduction(N_VWrmsNormMask(Xf[k], Wf[k], id.fast), mf[k], n, mf[k], "wrmsnormmask array vs single", w);
      }
    }
  }
  w.print("vector-array ops");
}

// Outputs aliasing inputs, as SUNDIALS allows and CVODE uses (z == x, z == y; z == X[0]; Z == Y).
// Compared with Debian doing the same aliased call, and with the non-aliased result.
TEST_F(FastNVectorOps, AliasedOutputsMatchDebian) {
  Worst w;
  for (sunindextype n : kLengths) {
    Bank b(ctx_, n);
    const auto x0 = b.pair(rng_, Fill::kSigned), y0 = b.pair(rng_, Fill::kSigned), d0 = b.pair(rng_, Fill::kNonzero);
    const auto x = b.pair(rng_, Fill::kSigned), y = b.pair(rng_, Fill::kSigned), expect = b.pair(rng_, Fill::kSigned);
    auto reset = [&] {
      Bank::copy(x0, x);
      Bank::copy(y0, y);
    };
    // linearsum, z == x and z == y, with the coefficients of Debian's axpy branches too
    const double coeffs[][2] = {{0.7, -1.3}, {1.0, 0.45}, {-2.2, 1.0}, {1.0, 1.0}, {-1.0, 1.0}, {1.0, -1.0}};
    for (const auto& ab : coeffs) {
      N_VLinearSum(ab[0], x0.fast, ab[1], y0.fast, expect.fast);  // non-aliased result
      reset();
      N_VLinearSum(ab[0], x.ref, ab[1], y.ref, x.ref);
      N_VLinearSum(ab[0], x.fast, ab[1], y.fast, x.fast);
      expectSameBits(x.ref, x.fast, "linearsum z==x", w);
      expectSameBits(expect.fast, x.fast, "linearsum z==x vs non-aliased", w);
      reset();
      N_VLinearSum(ab[0], x.ref, ab[1], y.ref, y.ref);
      N_VLinearSum(ab[0], x.fast, ab[1], y.fast, y.fast);
      expectSameBits(y.ref, y.fast, "linearsum z==y", w);
      expectSameBits(expect.fast, y.fast, "linearsum z==y vs non-aliased", w);
      reset();
      N_VLinearSum(ab[0], x.ref, ab[1], x.ref, x.ref);  // x == y == z
      N_VLinearSum(ab[0], x.fast, ab[1], x.fast, x.fast);
      expectSameBits(x.ref, x.fast, "linearsum x==y==z", w);
    }
    // prod, div, scale, abs, inv, addconst in place
    reset();
    N_VProd(x.ref, y.ref, x.ref);
    N_VProd(x.fast, y.fast, x.fast);
    expectSameBits(x.ref, x.fast, "prod z==x", w);
    reset();
    N_VProd(x.ref, y.ref, y.ref);
    N_VProd(x.fast, y.fast, y.fast);
    expectSameBits(y.ref, y.fast, "prod z==y", w);
    reset();
    Bank::copy(d0, y);
    N_VDiv(x.ref, y.ref, y.ref);
    N_VDiv(x.fast, y.fast, y.fast);
    expectSameBits(y.ref, y.fast, "div z==y", w);
    reset();
    N_VDiv(x.ref, d0.ref, x.ref);
    N_VDiv(x.fast, d0.fast, x.fast);
    expectSameBits(x.ref, x.fast, "div z==x", w);
    for (double c : {0.3, -1.0, 1.0}) {
      reset();
      N_VScale(c, x.ref, x.ref);
      N_VScale(c, x.fast, x.fast);
      expectSameBits(x.ref, x.fast, "scale z==x", w);
    }
    reset();
    N_VAbs(x.ref, x.ref);
    N_VAbs(x.fast, x.fast);
    expectSameBits(x.ref, x.fast, "abs z==x", w);
    Bank::copy(d0, x);
    N_VInv(x.ref, x.ref);
    N_VInv(x.fast, x.fast);
    expectSameBits(x.ref, x.fast, "inv z==x", w);
    reset();
    N_VAddConst(x.ref, 2.5, x.ref);
    N_VAddConst(x.fast, 2.5, x.fast);
    expectSameBits(x.ref, x.fast, "addconst z==x", w);

    // linearcombination with z == X[0], nvec 1, 2, 5, c[0] == 1 and c[0] != 1
    std::vector<Bank::Pair> X0, X;
    for (int k = 0; k < 5; ++k) {
      X0.push_back(b.pair(rng_, Fill::kSigned));
      X.push_back(b.pair(rng_, Fill::kSigned));
    }
    std::vector<N_Vector> Xr, Xf, X0f;
    for (int k = 0; k < 5; ++k) {
      Xr.push_back(X[k].ref);
      Xf.push_back(X[k].fast);
      X0f.push_back(X0[k].fast);
    }
    double cs[][5] = {{0.7, -1.9, 3.3, -0.05, 1.25}, {1.0, -1.9, 3.3, -0.05, 1.25}, {-1.0, 1.0, 0.5, 2.0, -0.3}};
    for (auto& c : cs) {
      for (int nvec : {1, 2, 5}) {
        ASSERT_EQ(N_VLinearCombination(nvec, c, X0f.data(), expect.fast), 0);
        for (int k = 0; k < 5; ++k) Bank::copy(X0[k], X[k]);
        ASSERT_EQ(N_VLinearCombination(nvec, c, Xr.data(), Xr[0]), 0);
        ASSERT_EQ(N_VLinearCombination(nvec, c, Xf.data(), Xf[0]), 0);
        expectSameBits(Xr[0], Xf[0], "linearcombination z==X[0] nvec=" + std::to_string(nvec), w);
        expectSameBits(expect.fast, Xf[0], "linearcombination z==X[0] vs non-aliased", w);
      }
    }
    // scaleaddmulti with Z[k] == Y[k]: the same array (Debian's in-place branch) and a distinct
    // array holding the same vectors
    double a[3] = {-0.8, 1.0, 2.7};
    for (int nvec : {1, 3}) {
      for (int same_array = 0; same_array < 2; ++same_array) {
        for (int k = 0; k < 5; ++k) Bank::copy(X0[k], X[k]);
        std::vector<N_Vector> Zr(Xr), Zf(Xf);
        ASSERT_EQ(N_VScaleAddMulti(nvec, a, x0.ref, Xr.data(), same_array ? Xr.data() : Zr.data()), 0);
        ASSERT_EQ(N_VScaleAddMulti(nvec, a, x0.fast, Xf.data(), same_array ? Xf.data() : Zf.data()), 0);
        for (int k = 0; k < nvec; ++k) {
          expectSameBits(Xr[k], Xf[k], "scaleaddmulti Z==Y", w);
          N_VLinearSum(a[k], x0.fast, 1.0, X0[k].fast, expect.fast);
          expectSameBits(expect.fast, Xf[k], "scaleaddmulti Z==Y vs a x + y", w);
        }
      }
    }
    // vector arrays in place: linearsum Z == X and Z == Y, scale Z == X
    for (const auto& ab : {std::array<double, 2>{0.7, -1.3}, std::array<double, 2>{1.0, 0.2},
                           std::array<double, 2>{-0.4, 1.0}}) {
      for (int which = 0; which < 2; ++which) {
        std::vector<Bank::Pair> Y;
        for (int k = 0; k < 4; ++k) Y.push_back(b.pair(rng_, Fill::kSigned));
        std::vector<N_Vector> Yr, Yf;
        for (int k = 0; k < 4; ++k) Bank::copy(X0[k], X[k]);
        for (const auto& p : Y) {
          Yr.push_back(p.ref);
          Yf.push_back(p.fast);
        }
        std::vector<N_Vector>& Out_r = which == 0 ? Xr : Yr;
        std::vector<N_Vector>& Out_f = which == 0 ? Xf : Yf;
        ASSERT_EQ(N_VLinearSumVectorArray(4, ab[0], Xr.data(), ab[1], Yr.data(), Out_r.data()), 0);
        ASSERT_EQ(N_VLinearSumVectorArray(4, ab[0], Xf.data(), ab[1], Yf.data(), Out_f.data()), 0);
        for (int k = 0; k < 4; ++k) expectSameBits(Out_r[k], Out_f[k], "linearsumvectorarray aliased", w);
      }
    }
    for (int k = 0; k < 5; ++k) Bank::copy(X0[k], X[k]);
    double sc[5] = {0.3, -1.0, 1.0, 4.1, -0.9};
    ASSERT_EQ(N_VScaleVectorArray(5, sc, Xr.data(), Xr.data()), 0);
    ASSERT_EQ(N_VScaleVectorArray(5, sc, Xf.data(), Xf.data()), 0);
    for (int k = 0; k < 5; ++k) expectSameBits(Xr[k], Xf[k], "scalevectorarray Z==X", w);
  }
  w.print("aliased outputs");
}
}  // namespace test_nvector_ops
