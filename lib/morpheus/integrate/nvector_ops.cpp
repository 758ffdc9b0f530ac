#include "morpheus/integrate/nvector_ops.hpp"

#include <nvector/nvector_serial.h>

#include <algorithm>
#include <cmath>

namespace morpheus {

namespace {

inline sunindextype len(N_Vector v) { return NV_LENGTH_S(v); }
inline sunrealtype* dat(N_Vector v) { return NV_DATA_S(v); }

// Every kernel reads entry i of its inputs before it writes entry i of its output, so an output
// may be any of the inputs (SUNDIALS allows z == x or z == y). Vectors come from N_VNew_Serial or
// N_VClone, so two of them are the same or disjoint, never partly overlapping: no loop carries a
// dependence between iterations (MORPHEUS_IVDEP), which spares the compiler's run-time overlap
// test before the vector loop (linearSum on 13 entries: 90 -> 83 instructions per call).
#if defined(__clang__)
#define MORPHEUS_IVDEP _Pragma("clang loop vectorize(assume_safety)")
#elif defined(__GNUC__)
#define MORPHEUS_IVDEP _Pragma("GCC ivdep")
#else
#define MORPHEUS_IVDEP
#endif

void linearSum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  const sunindextype n = len(x);
  const sunrealtype *xd = dat(x), *yd = dat(y);
  sunrealtype* zd = dat(z);
  // CVODE's predictor and its undo (cvPredict, cvRestore) are sums and differences with
  // a = 1, b = +-1: the same values as the general line (1 * x is exact), one multiply less.
  if (a == 1.0 && b == 1.0) {
    MORPHEUS_IVDEP
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + yd[i];
  } else if (a == 1.0 && b == -1.0) {
    MORPHEUS_IVDEP
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] - yd[i];
  } else {
    MORPHEUS_IVDEP
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
  }
}

void constant(sunrealtype c, N_Vector z) {
  const sunindextype n = len(z);
  sunrealtype* zd = dat(z);
  MORPHEUS_IVDEP
  for (sunindextype i = 0; i < n; ++i) zd[i] = c;
}

void prod(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = len(x);
  const sunrealtype *xd = dat(x), *yd = dat(y);
  sunrealtype* zd = dat(z);
  MORPHEUS_IVDEP
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] * yd[i];
}

void div(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = len(x);
  const sunrealtype *xd = dat(x), *yd = dat(y);
  sunrealtype* zd = dat(z);
  MORPHEUS_IVDEP
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] / yd[i];
}

void scale(sunrealtype c, N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  sunrealtype* zd = dat(z);
  MORPHEUS_IVDEP
  for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
}

void absolute(N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  sunrealtype* zd = dat(z);
  MORPHEUS_IVDEP
  for (sunindextype i = 0; i < n; ++i) zd[i] = std::abs(xd[i]);
}

void inv(N_Vector x, N_Vector z) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  sunrealtype* zd = dat(z);
  MORPHEUS_IVDEP
  for (sunindextype i = 0; i < n; ++i) zd[i] = 1.0 / xd[i];
}

void addConst(N_Vector x, sunrealtype b, N_Vector z) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  sunrealtype* zd = dat(z);
  MORPHEUS_IVDEP
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + b;
}

sunrealtype dotProd(N_Vector x, N_Vector y) {
  const sunindextype n = len(x);
  const sunrealtype *xd = dat(x), *yd = dat(y);
  sunrealtype s = 0.0;
  for (sunindextype i = 0; i < n; ++i) s += xd[i] * yd[i];
  return s;
}

sunrealtype maxNorm(N_Vector x) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  sunrealtype m = 0.0;
  for (sunindextype i = 0; i < n; ++i) m = std::max(m, std::abs(xd[i]));
  return m;
}

sunrealtype wSqrSum(N_Vector x, N_Vector w) {
  const sunindextype n = len(x);
  const sunrealtype *xd = dat(x), *wd = dat(w);
  sunrealtype s = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    const sunrealtype p = xd[i] * wd[i];
    s += p * p;
  }
  return s;
}

sunrealtype wSqrSumMask(N_Vector x, N_Vector w, N_Vector id) {
  const sunindextype n = len(x);
  const sunrealtype *xd = dat(x), *wd = dat(w), *idd = dat(id);
  sunrealtype s = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    if (idd[i] > 0.0) {
      const sunrealtype p = xd[i] * wd[i];
      s += p * p;
    }
  }
  return s;
}

sunrealtype wrmsNorm(N_Vector x, N_Vector w) { return std::sqrt(wSqrSum(x, w) / static_cast<sunrealtype>(len(x))); }

sunrealtype wrmsNormMask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(wSqrSumMask(x, w, id) / static_cast<sunrealtype>(len(x)));
}

sunrealtype minimum(N_Vector x) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  sunrealtype m = xd[0];
  for (sunindextype i = 1; i < n; ++i) m = std::min(m, xd[i]);
  return m;
}

sunrealtype wl2Norm(N_Vector x, N_Vector w) { return std::sqrt(wSqrSum(x, w)); }

sunrealtype l1Norm(N_Vector x) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  sunrealtype s = 0.0;
  for (sunindextype i = 0; i < n; ++i) s += std::abs(xd[i]);
  return s;
}

// z = sum_k c_k X_k
int linearCombination(int nvec, sunrealtype* c, N_Vector* X, N_Vector z) {
  const sunindextype n = len(z);
  sunrealtype* zd = dat(z);
  if (nvec == 1) {
    scale(c[0], X[0], z);
    return 0;
  }
  if (nvec == 2) {
    linearSum(c[0], X[0], c[1], X[1], z);
    return 0;
  }
  // Accumulate in place: the first pass reads X[0] and X[1] before writing z (z may be X[0]);
  // later passes read z and X[k]. z == X[k] for k >= 2 is not allowed by SUNDIALS either
  // (its serial kernel also overwrites z first).
  const sunrealtype *x0 = dat(X[0]), *x1 = dat(X[1]);
  MORPHEUS_IVDEP
  for (sunindextype i = 0; i < n; ++i) zd[i] = c[0] * x0[i] + c[1] * x1[i];
  for (int k = 2; k < nvec; ++k) {
    const sunrealtype* xk = dat(X[k]);
    const sunrealtype ck = c[k];
    MORPHEUS_IVDEP
    for (sunindextype i = 0; i < n; ++i) zd[i] += ck * xk[i];
  }
  return 0;
}

// Z_k = a_k x + Y_k
int scaleAddMulti(int nvec, sunrealtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const sunindextype n = len(x);
  const sunrealtype* xd = dat(x);
  for (int k = 0; k < nvec; ++k) {
    const sunrealtype* yd = dat(Y[k]);
    sunrealtype* zd = dat(Z[k]);
    const sunrealtype ak = a[k];
    MORPHEUS_IVDEP
    for (sunindextype i = 0; i < n; ++i) zd[i] = ak * xd[i] + yd[i];
  }
  return 0;
}

int dotProdMulti(int nvec, N_Vector x, N_Vector* Y, sunrealtype* d) {
  for (int k = 0; k < nvec; ++k) d[k] = dotProd(x, Y[k]);
  return 0;
}

int linearSumVectorArray(int nvec, sunrealtype a, N_Vector* X, sunrealtype b, N_Vector* Y, N_Vector* Z) {
  for (int k = 0; k < nvec; ++k) linearSum(a, X[k], b, Y[k], Z[k]);
  return 0;
}

int scaleVectorArray(int nvec, sunrealtype* c, N_Vector* X, N_Vector* Z) {
  for (int k = 0; k < nvec; ++k) scale(c[k], X[k], Z[k]);
  return 0;
}

int constVectorArray(int nvec, sunrealtype c, N_Vector* Z) {
  for (int k = 0; k < nvec; ++k) constant(c, Z[k]);
  return 0;
}

int wrmsNormVectorArray(int nvec, N_Vector* X, N_Vector* W, sunrealtype* nrm) {
  for (int k = 0; k < nvec; ++k) nrm[k] = wrmsNorm(X[k], W[k]);
  return 0;
}

int wrmsNormMaskVectorArray(int nvec, N_Vector* X, N_Vector* W, N_Vector id, sunrealtype* nrm) {
  for (int k = 0; k < nvec; ++k) nrm[k] = wrmsNormMask(X[k], W[k], id);
  return 0;
}

}  // namespace

void installFastSerialOps(N_Vector v) {
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = linearSum;
  o->nvconst = constant;
  o->nvprod = prod;
  o->nvdiv = div;
  o->nvscale = scale;
  o->nvabs = absolute;
  o->nvinv = inv;
  o->nvaddconst = addConst;
  o->nvdotprod = dotProd;
  o->nvmaxnorm = maxNorm;
  o->nvwrmsnorm = wrmsNorm;
  o->nvwrmsnormmask = wrmsNormMask;
  o->nvmin = minimum;
  o->nvwl2norm = wl2Norm;
  o->nvl1norm = l1Norm;
  o->nvlinearcombination = linearCombination;
  o->nvscaleaddmulti = scaleAddMulti;
  o->nvdotprodmulti = dotProdMulti;
  o->nvlinearsumvectorarray = linearSumVectorArray;
  o->nvscalevectorarray = scaleVectorArray;
  o->nvconstvectorarray = constVectorArray;
  o->nvwrmsnormvectorarray = wrmsNormVectorArray;
  o->nvwrmsnormmaskvectorarray = wrmsNormMaskVectorArray;
  o->nvdotprodlocal = dotProd;
  o->nvmaxnormlocal = maxNorm;
  o->nvminlocal = minimum;
  o->nvl1normlocal = l1Norm;
  o->nvwsqrsumlocal = wSqrSum;
  o->nvwsqrsummasklocal = wSqrSumMask;
}

}  // namespace morpheus
