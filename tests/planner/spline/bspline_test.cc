// Tests of the B-spline basis and the approach/stabilisation parameter layouts: end conditions,
// straight lines, time and parameter derivatives, convex-hull bounds, input checks, no allocation.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "planner/spline/bspline.h"
#include "planner/spline/joint_spline_layout.h"

// Counting every malloc of this process (Eigen allocates with malloc, not operator new) shows whether
// the evaluation hot path allocates. glibc's allocator stays underneath, so free/realloc still match.
#if defined(__SANITIZE_ADDRESS__)
#define SPINGRASP_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || __has_feature(thread_sanitizer)
#define SPINGRASP_COUNT_MALLOC 0
#endif
#endif
#if !defined(SPINGRASP_COUNT_MALLOC)
#if defined(__GLIBC__)
#define SPINGRASP_COUNT_MALLOC 1
#else
#define SPINGRASP_COUNT_MALLOC 0
#endif
#endif

namespace {
std::atomic<bool> g_count_mallocs{false};
std::atomic<long> g_malloc_count{0};
}  // namespace

#if SPINGRASP_COUNT_MALLOC
extern "C" void* __libc_malloc(size_t size);
extern "C" void* malloc(size_t size) {
  if (g_count_mallocs.load(std::memory_order_relaxed)) g_malloc_count.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
#endif

namespace spingrasp {
namespace {

using ::testing::HasSubstr;

constexpr int kJoints = 7;

Eigen::VectorXd RandomVector(std::mt19937& rng, int size, double lo, double hi) {
  std::uniform_real_distribution<double> uniform(lo, hi);
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) v[i] = uniform(rng);
  return v;
}

double RandomTime(std::mt19937& rng, double duration) {
  return std::uniform_real_distribution<double>(0.0, duration)(rng);
}

JointSplineLayout MakeApproach(double duration, int degree, int m, const Eigen::VectorXd& theta_in) {
  ApproachLayoutSpec spec;
  spec.duration = duration;
  spec.theta_in = theta_in;
  spec.num_interior = m;
  spec.degree = degree;
  spec.num_joints = static_cast<int>(theta_in.size());
  return JointSplineLayout::Approach(spec);
}

JointSplineLayout MakeStabilisation(double duration, int degree, int m, const Eigen::VectorXd& theta0,
                                    const Eigen::VectorXd& theta_dot0, const Eigen::VectorXd& theta_end) {
  StabilisationLayoutSpec spec;
  spec.duration = duration;
  spec.theta0 = theta0;
  spec.theta_dot0 = theta_dot0;
  spec.theta_end = theta_end;
  spec.num_interior = m;
  spec.degree = degree;
  spec.num_joints = static_cast<int>(theta0.size());
  return JointSplineLayout::Stabilisation(spec);
}

// A sample of layouts of both kinds over degrees 4, 5 and m = 1, 2, 3, with random fixed data.
std::vector<JointSplineLayout> SampleLayouts(std::mt19937& rng) {
  std::vector<JointSplineLayout> layouts;
  for (double duration : {10.0, 2.5}) {
    for (int degree : {4, 5}) {
      for (int m : {1, 2, 3}) {
        layouts.push_back(MakeApproach(duration, degree, m, RandomVector(rng, kJoints, -2.0, 2.0)));
        layouts.push_back(MakeStabilisation(duration, degree, m, RandomVector(rng, kJoints, -2.0, 2.0),
                                            RandomVector(rng, kJoints, -1.0, 1.0),
                                            RandomVector(rng, kJoints, -2.0, 2.0)));
      }
    }
  }
  return layouts;
}

Eigen::MatrixXd EvaluateAll(const JointSplineLayout& layout, const Eigen::VectorXd& p, double t) {
  Eigen::MatrixXd out(layout.num_joints(), BSpline::kNumDerivatives);
  layout.Evaluate(p, t, out);
  return out;
}

// Knot vector written out from its definition, independently of BSpline.
Eigen::VectorXd ReferenceKnots(int degree, int n, double duration) {
  Eigen::VectorXd knots(n + degree + 1);
  for (int i = 0; i < knots.size(); ++i) {
    const int j = std::clamp(i - degree, 0, n - degree);
    knots[i] = duration * j / (n - degree);
  }
  return knots;
}

// k-th derivative of N_{j,p}(t) by the Cox-de Boor recursion and the derivative recursion
// N'_{j,p} = p/(t_{j+p} - t_j) N_{j,p-1} - p/(t_{j+p+1} - t_{j+1}) N_{j+1,p-1}.
double CoxDeBoor(const Eigen::VectorXd& knots, int j, int p, double t, int k) {
  if (k > p) return 0.0;
  if (k == 0 && p == 0) {
    const double last = knots[knots.size() - 1];
    if (knots[j] <= t && t < knots[j + 1]) return 1.0;
    // t = T belongs to the last non-empty span.
    return t == last && knots[j] < knots[j + 1] && knots[j + 1] == last ? 1.0 : 0.0;
  }
  double value = 0.0;
  const double left_width = knots[j + p] - knots[j];
  const double right_width = knots[j + p + 1] - knots[j + 1];
  if (k == 0) {
    if (left_width > 0.0) value += (t - knots[j]) / left_width * CoxDeBoor(knots, j, p - 1, t, 0);
    if (right_width > 0.0) value += (knots[j + p + 1] - t) / right_width * CoxDeBoor(knots, j + 1, p - 1, t, 0);
  } else {
    if (left_width > 0.0) value += p / left_width * CoxDeBoor(knots, j, p - 1, t, k - 1);
    if (right_width > 0.0) value -= p / right_width * CoxDeBoor(knots, j + 1, p - 1, t, k - 1);
  }
  return value;
}

TEST(BSplineTest, KnotVectorIsClampedAndUniform) {
  for (int degree = 1; degree <= 6; ++degree) {
    for (int n = degree + 1; n <= degree + 5; ++n) {
      const BSpline spline(degree, n, 3.7);
      const Eigen::VectorXd expected = ReferenceKnots(degree, n, 3.7);
      ASSERT_EQ(spline.knots().size(), expected.size());
      EXPECT_LT((spline.knots() - expected).cwiseAbs().maxCoeff(), 1e-14) << "degree " << degree << " n " << n;
      EXPECT_EQ(spline.knots()[0], 0.0);
      EXPECT_EQ(spline.knots()[spline.knots().size() - 1], 3.7);
    }
  }
}

TEST(BSplineTest, BasisMatchesCoxDeBoorRecursion) {
  std::mt19937 rng(11);
  for (int degree = 1; degree <= 6; ++degree) {
    for (int n : {degree + 1, degree + 3, degree + 6}) {
      const double duration = 4.0;
      const BSpline spline(degree, n, duration);
      const Eigen::VectorXd knots = ReferenceKnots(degree, n, duration);
      std::vector<double> times = {0.0, duration};
      for (int s = 0; s < 20; ++s) times.push_back(RandomTime(rng, duration));
      for (double t : times) {
        for (int k = 0; k <= BSpline::kMaxDerivative; ++k) {
          Eigen::RowVectorXd row(n);
          spline.BasisRow(t, k, row);
          for (int j = 0; j < n; ++j) {
            const double expected = CoxDeBoor(knots, j, degree, t, k);
            EXPECT_NEAR(row[j], expected, 1e-11 * (1.0 + std::abs(expected)))
                << "degree " << degree << " n " << n << " t " << t << " k " << k << " j " << j;
          }
        }
      }
    }
  }
}

TEST(BSplineTest, BasisIsNonNegativePartitionOfUnity) {
  std::mt19937 rng(12);
  const BSpline spline(5, 11, 7.0);
  Eigen::MatrixXd basis(6, BSpline::kNumDerivatives);
  for (int s = 0; s < 500; ++s) {
    const double t = RandomTime(rng, 7.0);
    const int span = spline.EvaluateBasis(t, basis);
    EXPECT_LE(spline.knots()[span], t);
    EXPECT_LT(t, spline.knots()[span + 1]);
    EXPECT_GE(basis.col(0).minCoeff(), 0.0);
    EXPECT_NEAR(basis.col(0).sum(), 1.0, 1e-14);
    for (int k = 1; k <= BSpline::kMaxDerivative; ++k) {
      EXPECT_NEAR(basis.col(k).sum(), 0.0, 1e-10 * (1.0 + basis.col(k).cwiseAbs().maxCoeff()));
    }
  }
}

TEST(BSplineTest, TimeDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(13);
  for (int degree : {4, 5}) {
    for (int n : {degree + 1, degree + 4}) {
      const double duration = 10.0;
      const BSpline spline(degree, n, duration);
      const Eigen::MatrixXd control = Eigen::MatrixXd::NullaryExpr(
          kJoints, n, [&rng]() { return std::uniform_real_distribution<double>(-2.0, 2.0)(rng); });
      const double h = 1e-6 * duration;
      int checked = 0;
      while (checked < 50) {
        const double t = RandomTime(rng, duration);
        // The top derivative of a degree-4 spline has kinks at knots; central differences across
        // one are only first-order accurate.
        if ((spline.knots().array() - t).abs().minCoeff() < 3.0 * h) continue;
        ++checked;
        Eigen::MatrixXd plus(kJoints, BSpline::kNumDerivatives);
        Eigen::MatrixXd minus(kJoints, BSpline::kNumDerivatives);
        Eigen::MatrixXd center(kJoints, BSpline::kNumDerivatives);
        spline.Evaluate(control, t + h, plus);
        spline.Evaluate(control, t - h, minus);
        spline.Evaluate(control, t, center);
        for (int k = 1; k <= BSpline::kMaxDerivative; ++k) {
          const Eigen::VectorXd fd = (plus.col(k - 1) - minus.col(k - 1)) / (2.0 * h);
          const double scale = 1.0 + center.col(k).cwiseAbs().maxCoeff();
          EXPECT_LT((fd - center.col(k)).cwiseAbs().maxCoeff(), 1e-6 * scale)
              << "degree " << degree << " n " << n << " t " << t << " k " << k;
        }
      }
    }
  }
}

TEST(BSplineTest, DerivativeControlPointsDefineTheVelocitySpline) {
  std::mt19937 rng(14);
  for (int degree : {2, 4, 5}) {
    const int n = degree + 4;
    const double duration = 6.0;
    const BSpline spline(degree, n, duration);
    const Eigen::MatrixXd control = Eigen::MatrixXd::NullaryExpr(
        kJoints, n, [&rng]() { return std::uniform_real_distribution<double>(-2.0, 2.0)(rng); });
    const Eigen::MatrixXd velocity_control = spline.DerivativeControlPoints(control);
    ASSERT_EQ(velocity_control.cols(), n - 1);
    // The velocity spline has degree d-1 on the knots t_1 .. t_{n+d-1}.
    const Eigen::VectorXd knots = ReferenceKnots(degree, n, duration).segment(1, n + degree - 1);
    for (int s = 0; s < 30; ++s) {
      const double t = RandomTime(rng, duration);
      Eigen::VectorXd expected = Eigen::VectorXd::Zero(kJoints);
      for (int j = 0; j < n - 1; ++j) expected += CoxDeBoor(knots, j, degree - 1, t, 0) * velocity_control.col(j);
      EXPECT_LT((spline.Evaluate(control, t, 1) - expected).cwiseAbs().maxCoeff(), 1e-11) << "t " << t;
    }
  }
}

TEST(JointSplineLayoutTest, ApproachBoundaryConditionsHoldExactly) {
  std::mt19937 rng(21);
  for (double duration : {10.0, 2.5}) {
    for (int degree : {4, 5}) {
      for (int m : {1, 2, 3}) {
        const Eigen::VectorXd theta_in = RandomVector(rng, kJoints, -2.0, 2.0);
        const JointSplineLayout layout = MakeApproach(duration, degree, m, theta_in);
        ASSERT_EQ(layout.num_params_per_joint(), 1 + m);
        ASSERT_EQ(layout.num_params(), kJoints * (1 + m));
        ASSERT_EQ(layout.num_control_points(), 8 + m);
        for (int trial = 0; trial < 5; ++trial) {
          const Eigen::VectorXd p = RandomVector(rng, layout.num_params(), -2.0, 2.0);
          const Eigen::MatrixXd start = EvaluateAll(layout, p, 0.0);
          const Eigen::MatrixXd end = EvaluateAll(layout, p, duration);
          for (int i = 0; i < kJoints; ++i) {
            const double final_position = p[layout.ParameterOffset(i) + JointSplineLayout::kFinalPositionIndex];
            EXPECT_NEAR(start(i, 0), theta_in[i], 1e-12);
            EXPECT_NEAR(end(i, 0), final_position, 1e-12);
            for (int k = 1; k <= 3; ++k) {
              EXPECT_NEAR(start(i, k), 0.0, 1e-12) << "k " << k << " degree " << degree << " m " << m;
              EXPECT_NEAR(end(i, k), 0.0, 1e-12) << "k " << k << " degree " << degree << " m " << m;
            }
          }
        }
      }
    }
  }
}

TEST(JointSplineLayoutTest, StabilisationBoundaryConditionsHoldExactly) {
  std::mt19937 rng(22);
  for (double duration : {10.0, 2.5}) {
    for (int degree : {4, 5}) {
      for (int m : {1, 2, 3}) {
        const Eigen::VectorXd theta0 = RandomVector(rng, kJoints, -2.0, 2.0);
        const Eigen::VectorXd theta_dot0 = RandomVector(rng, kJoints, -1.0, 1.0);
        const Eigen::VectorXd theta_end = RandomVector(rng, kJoints, -2.0, 2.0);
        const JointSplineLayout layout = MakeStabilisation(duration, degree, m, theta0, theta_dot0, theta_end);
        ASSERT_EQ(layout.num_params_per_joint(), m);
        ASSERT_EQ(layout.num_params(), JointSplineLayout::StabilisationParameterCount(kJoints, m));
        ASSERT_EQ(layout.num_control_points(), 6 + m);
        for (int trial = 0; trial < 5; ++trial) {
          const Eigen::VectorXd p = RandomVector(rng, layout.num_params(), -2.0, 2.0);
          const Eigen::MatrixXd start = EvaluateAll(layout, p, 0.0);
          const Eigen::MatrixXd end = EvaluateAll(layout, p, duration);
          for (int i = 0; i < kJoints; ++i) {
            EXPECT_NEAR(start(i, 0), theta0[i], 1e-12);
            EXPECT_NEAR(start(i, 1), theta_dot0[i], 1e-12) << "degree " << degree << " m " << m;
            EXPECT_NEAR(end(i, 0), theta_end[i], 1e-12);
            for (int k = 1; k <= 3; ++k) {
              EXPECT_NEAR(end(i, k), 0.0, 1e-12) << "k " << k << " degree " << degree << " m " << m;
            }
          }
        }
      }
    }
  }
}

TEST(JointSplineLayoutTest, StraightLineParametersGiveMonotoneStraightLine) {
  std::mt19937 rng(23);
  for (int degree : {4, 5}) {
    for (int m : {0, 1, 2, 3, 6}) {
      const double duration = 10.0;
      const Eigen::VectorXd theta_in = RandomVector(rng, kJoints, -2.0, 2.0);
      const Eigen::VectorXd theta_target = RandomVector(rng, kJoints, -2.0, 2.0);
      const JointSplineLayout layout = MakeApproach(duration, degree, m, theta_in);
      const Eigen::VectorXd p = layout.StraightLineParameters(theta_target);
      const Eigen::VectorXd delta = theta_target - theta_in;
      double previous_s = 0.0;
      for (int s_index = 0; s_index < 200; ++s_index) {
        const double t = duration * s_index / 199.0;
        const Eigen::MatrixXd values = EvaluateAll(layout, p, t);
        const Eigen::VectorXd offset = values.col(0) - theta_in;
        const double s = offset.dot(delta) / delta.squaredNorm();
        EXPECT_LT((offset - s * delta).norm(), 1e-12 * (1.0 + delta.norm())) << "t " << t;
        EXPECT_GE(s, previous_s - 1e-14) << "t " << t << " degree " << degree << " m " << m;
        EXPECT_GE(s, -1e-14);
        EXPECT_LE(s, 1.0 + 1e-14);
        previous_s = s;
        if (s_index == 0) {
          EXPECT_NEAR(s, 0.0, 1e-14);
        }
        if (s_index == 199) {
          EXPECT_NEAR(s, 1.0, 1e-14);
        }
      }
    }
  }
}

TEST(JointSplineLayoutTest, ParameterJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(24);
  for (const JointSplineLayout& layout : SampleLayouts(rng)) {
    const double duration = layout.spline().duration();
    const int per_joint = layout.num_params_per_joint();
    const Eigen::VectorXd p = RandomVector(rng, layout.num_params(), -2.0, 2.0);
    for (int s = 0; s < 5; ++s) {
      const double t = RandomTime(rng, duration);
      Eigen::MatrixXd rows(BSpline::kNumDerivatives, per_joint);
      layout.ParameterRows(t, rows);
      for (int k = 0; k <= BSpline::kMaxDerivative; ++k) {
        const Eigen::MatrixXd jacobian = layout.ParameterJacobian(t, k);
        ASSERT_EQ(jacobian.rows(), kJoints);
        ASSERT_EQ(jacobian.cols(), layout.num_params());
        const double step = 1e-3;
        for (int q = 0; q < layout.num_params(); ++q) {
          Eigen::VectorXd plus = p;
          Eigen::VectorXd minus = p;
          plus[q] += step;
          minus[q] -= step;
          const Eigen::VectorXd fd =
              (EvaluateAll(layout, plus, t).col(k) - EvaluateAll(layout, minus, t).col(k)) / (2.0 * step);
          const double scale = 1.0 + EvaluateAll(layout, p, t).col(k).cwiseAbs().maxCoeff();
          EXPECT_LT((fd - jacobian.col(q)).cwiseAbs().maxCoeff(), 1e-8 * scale) << "k " << k << " q " << q;
        }
        Eigen::RowVectorXd row(per_joint);
        layout.ParameterRow(t, k, row);
        EXPECT_LT((row - rows.row(k)).cwiseAbs().maxCoeff(), 1e-15);
        for (int i = 0; i < kJoints; ++i) {
          const int offset = layout.ParameterOffset(i);
          EXPECT_LT((jacobian.row(i).segment(offset, per_joint) - row).cwiseAbs().maxCoeff(), 1e-15);
          EXPECT_DOUBLE_EQ(jacobian.row(i).head(offset).cwiseAbs().sum(), 0.0);
          EXPECT_DOUBLE_EQ(jacobian.row(i).tail(layout.num_params() - offset - per_joint).cwiseAbs().sum(), 0.0);
        }
      }
    }
  }
}

TEST(JointSplineLayoutTest, ControlPointRowsMatchControlPoints) {
  std::mt19937 rng(25);
  for (const JointSplineLayout& layout : SampleLayouts(rng)) {
    const int n = layout.num_control_points();
    const Eigen::VectorXd p = RandomVector(rng, layout.num_params(), -2.0, 2.0);
    const Eigen::MatrixXd control = layout.ControlPoints(p);
    const Eigen::MatrixXd velocity_control = layout.spline().DerivativeControlPoints(control);
    const AffineRows& position_rows = layout.PositionControlPointRows();
    const AffineRows& velocity_rows = layout.VelocityControlPointRows();
    const Eigen::VectorXd positions = position_rows.matrix * p + position_rows.offset;
    const Eigen::VectorXd velocities = velocity_rows.matrix * p + velocity_rows.offset;
    ASSERT_EQ(positions.size(), kJoints * n);
    ASSERT_EQ(velocities.size(), kJoints * (n - 1));
    for (int r = 0; r < positions.size(); ++r) {
      EXPECT_NEAR(positions[r], control(position_rows.joint[r], position_rows.index[r]), 1e-12);
    }
    for (int r = 0; r < velocities.size(); ++r) {
      EXPECT_NEAR(velocities[r], velocity_control(velocity_rows.joint[r], velocity_rows.index[r]), 1e-11);
    }
  }
}

TEST(JointSplineLayoutTest, ControlPointBoundsHoldOnDenseSampleAndAreTightAtTheEnds) {
  std::mt19937 rng(26);
  for (const JointSplineLayout& layout : SampleLayouts(rng)) {
    const double duration = layout.spline().duration();
    const int n = layout.num_control_points();
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::VectorXd p = RandomVector(rng, layout.num_params(), -2.0, 2.0);
      const ControlPointBounds position = layout.PositionBounds(p);
      const ControlPointBounds velocity = layout.VelocityBounds(p);
      for (int s = 0; s < 2000; ++s) {
        const double t = duration * s / 1999.0;
        const Eigen::MatrixXd values = EvaluateAll(layout, p, t);
        for (int i = 0; i < kJoints; ++i) {
          EXPECT_GE(values(i, 0), position.lower[i] - 1e-12);
          EXPECT_LE(values(i, 0), position.upper[i] + 1e-12);
          EXPECT_GE(values(i, 1), velocity.lower[i] - 1e-12);
          EXPECT_LE(values(i, 1), velocity.upper[i] + 1e-12);
        }
      }
      // The curve and its velocity interpolate their first and last control points.
      const Eigen::MatrixXd control = layout.ControlPoints(p);
      const Eigen::MatrixXd velocity_control = layout.spline().DerivativeControlPoints(control);
      const Eigen::MatrixXd start = EvaluateAll(layout, p, 0.0);
      const Eigen::MatrixXd end = EvaluateAll(layout, p, duration);
      EXPECT_LT((start.col(0) - control.col(0)).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((end.col(0) - control.col(n - 1)).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((start.col(1) - velocity_control.col(0)).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((end.col(1) - velocity_control.col(n - 2)).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(JointSplineLayoutTest, StraightLineBoundsAreTheEndpoints) {
  std::mt19937 rng(27);
  const Eigen::VectorXd theta_in = RandomVector(rng, kJoints, -2.0, 2.0);
  const Eigen::VectorXd theta_target = RandomVector(rng, kJoints, -2.0, 2.0);
  const JointSplineLayout layout = MakeApproach(10.0, 4, 3, theta_in);
  const ControlPointBounds bounds = layout.PositionBounds(layout.StraightLineParameters(theta_target));
  EXPECT_LT((bounds.lower - theta_in.cwiseMin(theta_target)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((bounds.upper - theta_in.cwiseMax(theta_target)).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(JointSplineLayoutTest, BoundGradientsMatchFiniteDifferences) {
  std::mt19937 rng(28);
  for (const JointSplineLayout& layout : SampleLayouts(rng)) {
    const Eigen::VectorXd p = RandomVector(rng, layout.num_params(), -2.0, 2.0);
    const ControlPointBounds position = layout.PositionBounds(p);
    const ControlPointBounds velocity = layout.VelocityBounds(p);
    // A small step keeps the extreme control point the same (ties among free points have probability 0).
    const double step = 1e-7;
    for (int q = 0; q < layout.num_params(); ++q) {
      Eigen::VectorXd plus = p;
      Eigen::VectorXd minus = p;
      plus[q] += step;
      minus[q] -= step;
      const ControlPointBounds position_plus = layout.PositionBounds(plus);
      const ControlPointBounds position_minus = layout.PositionBounds(minus);
      const ControlPointBounds velocity_plus = layout.VelocityBounds(plus);
      const ControlPointBounds velocity_minus = layout.VelocityBounds(minus);
      const auto fd = [step](const Eigen::VectorXd& a, const Eigen::VectorXd& b) -> Eigen::VectorXd {
        return (a - b) / (2.0 * step);
      };
      EXPECT_LT((fd(position_plus.lower, position_minus.lower) - position.lower_gradient.col(q)).cwiseAbs().maxCoeff(), 1e-6);
      EXPECT_LT((fd(position_plus.upper, position_minus.upper) - position.upper_gradient.col(q)).cwiseAbs().maxCoeff(), 1e-6);
      EXPECT_LT((fd(velocity_plus.lower, velocity_minus.lower) - velocity.lower_gradient.col(q)).cwiseAbs().maxCoeff(), 1e-6);
      EXPECT_LT((fd(velocity_plus.upper, velocity_minus.upper) - velocity.upper_gradient.col(q)).cwiseAbs().maxCoeff(), 1e-6);
    }
  }
}

TEST(JointSplineLayoutTest, BoundInequalitiesAgreeWithControlPoints) {
  std::mt19937 rng(29);
  const JointSplineLayout layout = MakeApproach(10.0, 4, 2, RandomVector(rng, kJoints, -0.5, 0.5));
  const Eigen::VectorXd lower = Eigen::VectorXd::Constant(kJoints, -1.0);
  const Eigen::VectorXd upper = Eigen::VectorXd::Constant(kJoints, 1.0);
  const LinearInequalities inequalities = BoundInequalities(layout.PositionControlPointRows(), lower, upper);
  // Only the free control points (m interior + 4 final per joint) give rows, each two-sided.
  EXPECT_EQ(inequalities.matrix.rows(), 2 * kJoints * (2 + 4));
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd p = RandomVector(rng, layout.num_params(), -1.3, 1.3);
    const Eigen::MatrixXd control = layout.ControlPoints(p);
    const bool inside = control.minCoeff() >= -1.0 && control.maxCoeff() <= 1.0;
    const bool satisfied = ((inequalities.matrix * p - inequalities.upper).array() <= 0.0).all();
    EXPECT_EQ(inside, satisfied);
  }
  // One-sided: an infinite bound gives no row.
  const LinearInequalities upper_only = BoundInequalities(
      layout.PositionControlPointRows(), Eigen::VectorXd::Constant(kJoints, -INFINITY), upper);
  EXPECT_EQ(upper_only.matrix.rows(), kJoints * (2 + 4));
}

TEST(BSplineTest, EvaluationDoesNotAllocate) {
#if !SPINGRASP_COUNT_MALLOC
  GTEST_SKIP() << "malloc counting needs glibc without sanitizers";
#else
  std::mt19937 rng(31);
  const JointSplineLayout layout = MakeApproach(10.0, 4, 1, RandomVector(rng, kJoints, -2.0, 2.0));
  const Eigen::VectorXd p = RandomVector(rng, layout.num_params(), -2.0, 2.0);
  const Eigen::MatrixXd control = layout.ControlPoints(p);
  Eigen::MatrixXd derivatives(kJoints, BSpline::kNumDerivatives);
  Eigen::MatrixXd basis(layout.spline().degree() + 1, BSpline::kNumDerivatives);
  Eigen::RowVectorXd basis_row(layout.num_control_points());
  Eigen::RowVectorXd parameter_row(layout.num_params_per_joint());
  Eigen::MatrixXd parameter_rows(BSpline::kNumDerivatives, layout.num_params_per_joint());
  Eigen::MatrixXd jacobian(kJoints, layout.num_params());
  Eigen::MatrixXd control_out(kJoints, layout.num_control_points());
  Eigen::Matrix<double, kJoints, BSpline::kNumDerivatives> fixed_derivatives;
  g_malloc_count = 0;
  g_count_mallocs = true;
  for (int s = 0; s < 100; ++s) {
    const double t = 0.1 * s;
    layout.spline().EvaluateBasis(t, basis);
    layout.spline().BasisRow(t, 2, basis_row);
    layout.spline().Evaluate(control, t, derivatives);
    layout.spline().Evaluate(control, t, fixed_derivatives);
    layout.Evaluate(p, t, derivatives);
    layout.ParameterRow(t, 1, parameter_row);
    layout.ParameterRows(t, parameter_rows);
    layout.ParameterJacobian(t, 3, jacobian);
    layout.ControlPoints(p, control_out);
  }
  g_count_mallocs = false;
  EXPECT_EQ(g_malloc_count.load(), 0);
  // The counter itself works: a convenience call that returns a matrix does allocate.
  g_malloc_count = 0;
  g_count_mallocs = true;
  const Eigen::VectorXd allocated = layout.spline().Evaluate(control, 1.0, 0);
  g_count_mallocs = false;
  EXPECT_GT(g_malloc_count.load(), 0);
  EXPECT_EQ(allocated.size(), kJoints);
#endif
}

std::string ErrorOf(const std::function<void()>& action) {
  try {
    action();
  } catch (const std::invalid_argument& error) {
    return error.what();
  } catch (...) {
    return "<wrong exception type>";
  }
  return "<no exception>";
}

TEST(BSplineTest, BadInputThrowsNamingTheArgument) {
  EXPECT_THAT(ErrorOf([] { BSpline(4, 9, 0.0); }), HasSubstr("duration T = 0"));
  EXPECT_THAT(ErrorOf([] { BSpline(4, 9, -1.0); }), HasSubstr("duration T = -1"));
  EXPECT_THAT(ErrorOf([] { BSpline(4, 9, std::nan("")); }), HasSubstr("duration"));
  EXPECT_THAT(ErrorOf([] { BSpline(0, 9, 1.0); }), HasSubstr("degree = 0"));
  EXPECT_THAT(ErrorOf([] { BSpline(4, 4, 1.0); }), HasSubstr("num_control_points = 4 must be >= degree + 1 = 5"));

  const BSpline spline(4, 9, 10.0);
  const Eigen::MatrixXd control = Eigen::MatrixXd::Zero(kJoints, 9);
  Eigen::MatrixXd derivatives(kJoints, BSpline::kNumDerivatives);
  EXPECT_THAT(ErrorOf([&] { spline.Evaluate(control, -0.1, derivatives); }), HasSubstr("t = -0.1"));
  EXPECT_THAT(ErrorOf([&] { spline.Evaluate(control, 10.001, derivatives); }), HasSubstr("time t = 10.001"));
  EXPECT_THAT(ErrorOf([&] { spline.Evaluate(control, std::nan(""), derivatives); }), HasSubstr("time t = nan"));
  EXPECT_THAT(ErrorOf([&] { spline.Evaluate(Eigen::MatrixXd::Zero(kJoints, 8), 1.0, derivatives); }),
              HasSubstr("control_points has 8 columns"));
  Eigen::MatrixXd bad_control = control;
  bad_control(3, 4) = INFINITY;
  EXPECT_THAT(ErrorOf([&] { spline.Evaluate(bad_control, 1.0, derivatives); }), HasSubstr("control_points"));
  Eigen::MatrixXd small(kJoints, 2);
  EXPECT_THAT(ErrorOf([&] { spline.Evaluate(control, 1.0, small); }), HasSubstr("derivatives is 7 x 2"));
  EXPECT_THAT(ErrorOf([&] { spline.Evaluate(control, 1.0, 4); }), HasSubstr("k = 4"));

  // Within 1e-12 T of the interval, t is clamped.
  const Eigen::MatrixXd ramp = Eigen::RowVectorXd::LinSpaced(9, 0.0, 1.0);
  EXPECT_EQ(spline.Evaluate(ramp, 10.0 * (1.0 + 1e-13), 0)[0], spline.Evaluate(ramp, 10.0, 0)[0]);
  EXPECT_EQ(spline.Evaluate(ramp, -1e-13, 0)[0], spline.Evaluate(ramp, 0.0, 0)[0]);
}

TEST(JointSplineLayoutTest, BadInputThrowsNamingTheArgument) {
  const Eigen::VectorXd seven = Eigen::VectorXd::Zero(kJoints);
  ApproachLayoutSpec approach;
  approach.duration = 10.0;
  approach.theta_in = seven;

  ApproachLayoutSpec bad = approach;
  bad.theta_in = Eigen::VectorXd::Zero(6);
  EXPECT_THAT(ErrorOf([&] { JointSplineLayout::Approach(bad); }),
              HasSubstr("theta_in has size 6, expected num_joints = 7"));
  bad = approach;
  bad.theta_in[2] = std::nan("");
  EXPECT_THAT(ErrorOf([&] { JointSplineLayout::Approach(bad); }), HasSubstr("theta_in[2] = nan"));
  bad = approach;
  bad.duration = 0.0;
  EXPECT_THAT(ErrorOf([&] { JointSplineLayout::Approach(bad); }), HasSubstr("duration T = 0"));
  bad = approach;
  bad.degree = 3;
  EXPECT_THAT(ErrorOf([&] { JointSplineLayout::Approach(bad); }), HasSubstr("degree = 3 < 4"));
  bad = approach;
  bad.degree = 9;  // 8 + 1 = 9 control points, a degree-9 spline needs 10
  EXPECT_THAT(ErrorOf([&] { JointSplineLayout::Approach(bad); }),
              HasSubstr("= 9 < degree + 1 = 10; need num_interior >= 2"));
  bad = approach;
  bad.num_interior = -1;
  EXPECT_THAT(ErrorOf([&] { JointSplineLayout::Approach(bad); }), HasSubstr("num_interior = -1"));

  StabilisationLayoutSpec stabilisation;
  stabilisation.duration = 10.0;
  stabilisation.theta0 = seven;
  stabilisation.theta_dot0 = seven;
  stabilisation.theta_end = seven;
  StabilisationLayoutSpec bad_stabilisation = stabilisation;
  bad_stabilisation.theta_dot0 = Eigen::VectorXd::Zero(8);
  EXPECT_THAT(ErrorOf([&] { JointSplineLayout::Stabilisation(bad_stabilisation); }),
              HasSubstr("theta_dot0 has size 8"));
  bad_stabilisation = stabilisation;
  bad_stabilisation.theta_end[6] = INFINITY;
  EXPECT_THAT(ErrorOf([&] { JointSplineLayout::Stabilisation(bad_stabilisation); }),
              HasSubstr("theta_end[6] = inf"));
  bad_stabilisation = stabilisation;
  bad_stabilisation.degree = 2;
  EXPECT_THAT(ErrorOf([&] { JointSplineLayout::Stabilisation(bad_stabilisation); }), HasSubstr("degree = 2"));

  const JointSplineLayout layout = JointSplineLayout::Approach(approach);
  Eigen::MatrixXd derivatives(kJoints, BSpline::kNumDerivatives);
  EXPECT_THAT(ErrorOf([&] { layout.Evaluate(Eigen::VectorXd::Zero(13), 1.0, derivatives); }),
              HasSubstr("p has size 13, expected num_params = 14"));
  Eigen::VectorXd p = Eigen::VectorXd::Zero(14);
  p[5] = std::nan("");
  EXPECT_THAT(ErrorOf([&] { layout.Evaluate(p, 1.0, derivatives); }), HasSubstr("p[5] = nan"));
  p[5] = 0.0;
  EXPECT_THAT(ErrorOf([&] { layout.Evaluate(p, 11.0, derivatives); }), HasSubstr("time t = 11"));
  EXPECT_THAT(ErrorOf([&] { layout.ParameterJacobian(-1.0, 0); }), HasSubstr("time t = -1"));
  EXPECT_THAT(ErrorOf([&] { layout.ParameterJacobian(1.0, 5); }), HasSubstr("k = 5"));
  EXPECT_THAT(ErrorOf([&] { layout.PositionBounds(Eigen::VectorXd::Zero(3)); }), HasSubstr("p has size 3"));
  EXPECT_THAT(ErrorOf([&] { layout.StraightLineParameters(Eigen::VectorXd::Zero(2)); }),
              HasSubstr("theta_target has size 2"));
  EXPECT_THAT(ErrorOf([&] { JointSplineLayout::Stabilisation(stabilisation).StraightLineParameters(seven); }),
              HasSubstr("approach"));
  EXPECT_THAT(ErrorOf([&] { layout.ParameterOffset(7); }), HasSubstr("joint = 7"));
  EXPECT_THAT(ErrorOf([&] {
                BoundInequalities(layout.PositionControlPointRows(), Eigen::VectorXd::Constant(kJoints, 1.0),
                                  Eigen::VectorXd::Constant(kJoints, -1.0));
              }),
              HasSubstr("lower = 1, upper = -1"));
}

}  // namespace
}  // namespace spingrasp
