// The project's serial vector operations against SUNDIALS' own NVECTOR_SERIAL ones, on random
// vectors of the lengths CVODES meets here, with outputs that alias inputs as CVODES passes them.
#include "integrators/serial_vector_ops.hpp"

#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>
#include <vector>

namespace flexplan {
namespace {

// Two sets of `count` vectors with equal random contents: `lib` on SUNDIALS' operations (fused
// ones enabled), `ours` on installSerialVectorOps().
class VectorPair {
 public:
  VectorPair(int length, int count, unsigned seed) {
    SUNContext_Create(nullptr, &context_);
    N_Vector lib = N_VNew_Serial(length, context_);
    N_VEnableFusedOps_Serial(lib, SUNTRUE);
    N_Vector ours = N_VNew_Serial(length, context_);
    installSerialVectorOps(ours);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    for (int k = 0; k < count; ++k) {
      lib_.push_back(k == 0 ? lib : N_VClone(lib));
      ours_.push_back(k == 0 ? ours : N_VClone(ours));
      for (int i = 0; i < length; ++i) {
        const double v = u(rng);
        NV_Ith_S(lib_.back(), i) = v;
        NV_Ith_S(ours_.back(), i) = v;
      }
    }
  }
  ~VectorPair() {
    for (N_Vector v : lib_) N_VDestroy(v);
    for (N_Vector v : ours_) N_VDestroy(v);
    SUNContext_Free(&context_);
  }
  VectorPair(const VectorPair&) = delete;
  VectorPair& operator=(const VectorPair&) = delete;

  std::vector<N_Vector>& lib() { return lib_; }
  std::vector<N_Vector>& ours() { return ours_; }
  // Runs `op` on both sets, then expects every vector equal to round-off.
  void expectSame(const std::function<void(std::vector<N_Vector>&)>& op, const char* what) {
    op(lib_);
    op(ours_);
    for (std::size_t k = 0; k < lib_.size(); ++k) {
      for (sunindextype i = 0; i < NV_LENGTH_S(lib_[k]); ++i) {
        const double a = NV_Ith_S(lib_[k], i), b = NV_Ith_S(ours_[k], i);
        EXPECT_NEAR(a, b, 1e-14 * (1.0 + std::abs(a))) << what << ": vector " << k << " entry " << i;
      }
    }
  }

 private:
  SUNContext context_ = nullptr;
  std::vector<N_Vector> lib_, ours_;
};

constexpr int kLengths[] = {1, 5, 12, 48};

TEST(SerialVectorOps, ElementwiseOperationsMatchTheLibraryIncludingInPlace) {
  for (const int n : kLengths) {
    SCOPED_TRACE(::testing::Message() << "length " << n);
    VectorPair v(n, 3, 1 + n);
    v.expectSame([](auto& x) { N_VLinearSum(0.3, x[0], -1.7, x[1], x[2]); }, "linear sum");
    v.expectSame([](auto& x) { N_VLinearSum(1.0, x[0], 2.5, x[1], x[0]); }, "linear sum in place");
    v.expectSame([](auto& x) { N_VLinearSum(-1.0, x[1], 1.0, x[2], x[2]); }, "linear sum into y");
    v.expectSame([](auto& x) { N_VScale(-0.25, x[0], x[1]); }, "scale");
    v.expectSame([](auto& x) { N_VScale(3.0, x[1], x[1]); }, "scale in place");
    v.expectSame([](auto& x) { N_VProd(x[0], x[1], x[2]); }, "product");
    v.expectSame([](auto& x) { N_VDiv(x[0], x[1], x[0]); }, "quotient in place");
    v.expectSame([](auto& x) { N_VAbs(x[2], x[2]); }, "absolute value");
    v.expectSame([](auto& x) { N_VInv(x[1], x[2]); }, "inverse");
    v.expectSame([](auto& x) { N_VAddConst(x[0], 0.5, x[1]); }, "added constant");
    v.expectSame([](auto& x) { N_VCompare(0.8, x[0], x[1]); }, "compare");
    v.expectSame([](auto& x) { N_VConst(4.25, x[2]); }, "constant");
  }
}

TEST(SerialVectorOps, InverseTestReportsZerosAndLeavesTheirEntries) {
  VectorPair v(6, 2, 3);
  for (auto* set : {&v.lib(), &v.ours()}) NV_Ith_S((*set)[0], 2) = 0.0;
  booleantype lib_ok = SUNTRUE, our_ok = SUNTRUE;
  v.expectSame([&](auto& x) {
    (&x == &v.lib() ? lib_ok : our_ok) = N_VInvTest(x[0], x[1]);
  }, "inverse test");
  EXPECT_EQ(lib_ok, SUNFALSE);
  EXPECT_EQ(our_ok, SUNFALSE);
  VectorPair w(6, 2, 4);
  w.expectSame([&](auto& x) {
    (&x == &w.lib() ? lib_ok : our_ok) = N_VInvTest(x[0], x[1]);
  }, "inverse test without zeros");
  EXPECT_EQ(lib_ok, SUNTRUE);
  EXPECT_EQ(our_ok, SUNTRUE);
}

TEST(SerialVectorOps, ReductionsMatchTheLibrary) {
  for (const int n : kLengths) {
    SCOPED_TRACE(::testing::Message() << "length " << n);
    VectorPair v(n, 2, 10 + n);
    auto& a = v.lib();
    auto& b = v.ours();
    const auto near = [](double x, double y) { return std::abs(x - y) <= 1e-14 * (1.0 + std::abs(x)); };
    EXPECT_PRED2(near, N_VDotProd(a[0], a[1]), N_VDotProd(b[0], b[1]));
    EXPECT_PRED2(near, N_VMaxNorm(a[0]), N_VMaxNorm(b[0]));
    EXPECT_PRED2(near, N_VWrmsNorm(a[0], a[1]), N_VWrmsNorm(b[0], b[1]));
    EXPECT_PRED2(near, N_VMin(a[1]), N_VMin(b[1]));
  }
}

TEST(SerialVectorOps, FusedAndArrayOperationsMatchTheLibrary) {
  for (const int n : kLengths) {
    SCOPED_TRACE(::testing::Message() << "length " << n);
    constexpr int count = 9;  // 3 x 3: X, Y, Z triples for the array forms
    VectorPair v(n, count, 20 + n);
    double c[3] = {0.7, -1.3, 2.1};
    v.expectSame([&](auto& x) { N_VLinearCombination(3, c, x.data(), x[3]); }, "combination");
    v.expectSame([&](auto& x) { N_VLinearCombination(3, c, x.data(), x[0]); },
                 "combination into X_0");
    double one_first[3] = {1.0, 0.5, -0.5};
    v.expectSame([&](auto& x) { N_VLinearCombination(3, one_first, x.data(), x[0]); },
                 "combination accumulating into X_0");
    v.expectSame([&](auto& x) { N_VScaleAddMulti(3, c, x[0], &x[3], &x[6]); }, "scale-add-multi");
    v.expectSame([&](auto& x) { N_VScaleAddMulti(3, c, x[0], &x[3], &x[3]); },
                 "scale-add-multi in place");
    v.expectSame([&](auto& x) { N_VLinearSumVectorArray(3, 0.4, &x[0], -2.0, &x[3], &x[6]); },
                 "array linear sum");
    v.expectSame([&](auto& x) { N_VScaleVectorArray(3, c, &x[0], &x[0]); }, "array scale");
    v.expectSame([&](auto& x) { N_VConstVectorArray(3, -0.5, &x[6]); }, "array constant");
    // Y_j[k], Z_j[k]: j < 2 sums, k < 3 vectors.
    double a[2] = {0.25, -4.0};
    v.expectSame([&](auto& x) {
      N_Vector* Y[2] = {&x[3], &x[6]};
      N_VScaleAddMultiVectorArray(3, 2, a, &x[0], Y, Y);
    }, "array scale-add-multi");
    v.expectSame([&](auto& x) {
      N_Vector* X[3] = {&x[0], &x[3], &x[6]};
      N_VLinearCombinationVectorArray(3, 3, c, X, &x[0]);
    }, "array combination into X_0");
    double lib_norms[3], our_norms[3];
    N_VWrmsNormVectorArray(3, &v.lib()[0], &v.lib()[3], lib_norms);
    N_VWrmsNormVectorArray(3, &v.ours()[0], &v.ours()[3], our_norms);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(lib_norms[k], our_norms[k], 1e-14 * lib_norms[k]);
  }
}

TEST(SerialVectorOps, ClonesInheritTheOperations) {
  VectorPair v(4, 2, 5);
  EXPECT_EQ(v.ours()[1]->ops->nvlinearsum, v.ours()[0]->ops->nvlinearsum);
  EXPECT_NE(v.ours()[0]->ops->nvlinearsum, v.lib()[0]->ops->nvlinearsum);
}

TEST(SerialVectorOps, RefusesAVectorThatIsNotSerial) {
  EXPECT_THROW(installSerialVectorOps(nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
