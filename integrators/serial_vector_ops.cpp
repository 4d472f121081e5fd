#include "integrators/serial_vector_ops.hpp"

#include <nvector/nvector_serial.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace flexplan {
namespace {

using Index = sunindextype;

Index length(N_Vector v) { return NV_LENGTH_S(v); }
double* data(N_Vector v) { return NV_DATA_S(v); }

// ---- elementwise: z = f(x, y), entry by entry ---------------------------------------------------

void linearSum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (Index i = 0, n = length(z); i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}

void constant(double c, N_Vector z) { std::fill_n(data(z), length(z), c); }

void product(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (Index i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] * yd[i];
}

void quotient(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (Index i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] / yd[i];
}

void scale(double c, N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (Index i = 0, n = length(z); i < n; ++i) zd[i] = c * xd[i];
}

void absolute(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (Index i = 0, n = length(z); i < n; ++i) zd[i] = std::abs(xd[i]);
}

void inverse(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (Index i = 0, n = length(z); i < n; ++i) zd[i] = 1.0 / xd[i];
}

void addConstant(N_Vector x, double b, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (Index i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] + b;
}

void compare(double c, N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (Index i = 0, n = length(z); i < n; ++i) zd[i] = std::abs(xd[i]) >= c ? 1.0 : 0.0;
}

// z = 1/x where x != 0; false if some x is 0 (its z entry is left as it was, as the library does).
booleantype inverseTest(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  bool all = true;
  for (Index i = 0, n = length(z); i < n; ++i) {
    if (xd[i] == 0.0) {
      all = false;
    } else {
      zd[i] = 1.0 / xd[i];
    }
  }
  return all ? SUNTRUE : SUNFALSE;
}

// ---- reductions ---------------------------------------------------------------------------------

double dotProduct(N_Vector x, N_Vector y) {
  const double *xd = data(x), *yd = data(y);
  double sum = 0.0;
  for (Index i = 0, n = length(x); i < n; ++i) sum += xd[i] * yd[i];
  return sum;
}

double maxNorm(N_Vector x) {
  const double* xd = data(x);
  double peak = 0.0;
  for (Index i = 0, n = length(x); i < n; ++i) peak = std::max(peak, std::abs(xd[i]));
  return peak;
}

double weightedRmsNorm(N_Vector x, N_Vector w) {
  const double *xd = data(x), *wd = data(w);
  const Index n = length(x);
  double sum = 0.0;
  for (Index i = 0; i < n; ++i) sum += (xd[i] * wd[i]) * (xd[i] * wd[i]);
  return std::sqrt(sum / static_cast<double>(n));
}

double minimum(N_Vector x) {
  const double* xd = data(x);
  double least = std::numeric_limits<double>::max();
  for (Index i = 0, n = length(x); i < n; ++i) least = std::min(least, xd[i]);
  return least;
}

// ---- fused and vector-array operations ----------------------------------------------------------

// z = Σ_k c_k X_k, summed in k order as the library does; z may be X_0 (not another X_k).
int linearCombination(int count, double* c, N_Vector* X, N_Vector z) {
  double* zd = data(z);
  const Index n = length(z);
  const double* x0 = data(X[0]);
  for (Index i = 0; i < n; ++i) zd[i] = c[0] * x0[i];
  for (int k = 1; k < count; ++k) {
    const double* xk = data(X[k]);
    for (Index i = 0; i < n; ++i) zd[i] += c[k] * xk[i];
  }
  return 0;
}

// Z_k = a_k x + Y_k.
int scaleAddMulti(int count, double* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const double* xd = data(x);
  const Index n = length(x);
  for (int k = 0; k < count; ++k) {
    const double* yd = data(Y[k]);
    double* zd = data(Z[k]);
    for (Index i = 0; i < n; ++i) zd[i] = a[k] * xd[i] + yd[i];
  }
  return 0;
}

int linearSumArray(int count, double a, N_Vector* X, double b, N_Vector* Y, N_Vector* Z) {
  for (int k = 0; k < count; ++k) linearSum(a, X[k], b, Y[k], Z[k]);
  return 0;
}

int scaleArray(int count, double* c, N_Vector* X, N_Vector* Z) {
  for (int k = 0; k < count; ++k) scale(c[k], X[k], Z[k]);
  return 0;
}

int constantArray(int count, double c, N_Vector* Z) {
  for (int k = 0; k < count; ++k) constant(c, Z[k]);
  return 0;
}

int weightedRmsNormArray(int count, N_Vector* X, N_Vector* W, double* norms) {
  for (int k = 0; k < count; ++k) norms[k] = weightedRmsNorm(X[k], W[k]);
  return 0;
}

// Z_j[k] = a_j X[k] + Y_j[k] for j < sums, k < count.
int scaleAddMultiArray(int count, int sums, double* a, N_Vector* X, N_Vector** Y, N_Vector** Z) {
  for (int k = 0; k < count; ++k) {
    const double* xd = data(X[k]);
    const Index n = length(X[k]);
    for (int j = 0; j < sums; ++j) {
      const double* yd = data(Y[j][k]);
      double* zd = data(Z[j][k]);
      for (Index i = 0; i < n; ++i) zd[i] = a[j] * xd[i] + yd[i];
    }
  }
  return 0;
}

// Z[k] = Σ_j c_j X_j[k] for k < count, j < sums (Z[k] may be X_0[k]).
int linearCombinationArray(int count, int sums, double* c, N_Vector** X, N_Vector* Z) {
  for (int k = 0; k < count; ++k) {
    double* zd = data(Z[k]);
    const Index n = length(Z[k]);
    const double* x0 = data(X[0][k]);
    for (Index i = 0; i < n; ++i) zd[i] = c[0] * x0[i];
    for (int j = 1; j < sums; ++j) {
      const double* xj = data(X[j][k]);
      for (Index i = 0; i < n; ++i) zd[i] += c[j] * xj[i];
    }
  }
  return 0;
}

}  // namespace

void installSerialVectorOps(N_Vector v) {
  if (v == nullptr || v->ops == nullptr || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL) {
    throw std::invalid_argument("installSerialVectorOps: expected a serial N_Vector");
  }
  // The library's fused operations first, so that any this file does not replace are still on.
  if (N_VEnableFusedOps_Serial(v, SUNTRUE) != 0) {
    throw std::invalid_argument("installSerialVectorOps: N_VEnableFusedOps_Serial failed");
  }
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linearSum;
  ops->nvconst = constant;
  ops->nvprod = product;
  ops->nvdiv = quotient;
  ops->nvscale = scale;
  ops->nvabs = absolute;
  ops->nvinv = inverse;
  ops->nvaddconst = addConstant;
  ops->nvcompare = compare;
  ops->nvinvtest = inverseTest;
  ops->nvdotprod = dotProduct;
  ops->nvmaxnorm = maxNorm;
  ops->nvwrmsnorm = weightedRmsNorm;
  ops->nvmin = minimum;
  ops->nvlinearcombination = linearCombination;
  ops->nvscaleaddmulti = scaleAddMulti;
  ops->nvlinearsumvectorarray = linearSumArray;
  ops->nvscalevectorarray = scaleArray;
  ops->nvconstvectorarray = constantArray;
  ops->nvwrmsnormvectorarray = weightedRmsNormArray;
  ops->nvscaleaddmultivectorarray = scaleAddMultiArray;
  ops->nvlinearcombinationvectorarray = linearCombinationArray;
}

}  // namespace flexplan
