// Tests of the Target's flat spin and Cardan orientation: the closed form against numerical
// integration of Euler's equations, the geometry of R_pre and the Cardan angles (paper eq. 7),
// the grasp-frame twist and acceleration against finite differences, and AD in time.
#include <array>
#include <cmath>
#include <random>

#include <boost/numeric/odeint.hpp>
#include <gtest/gtest.h>

#include "planner/dynamics/autodiff.h"
#include "planner/target/target_motion.h"
#include "planner/target/target_orientation.h"

namespace spingrasp {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Rotation between two orientations, as an angle [rad].
double AngleBetween(const Matrix3d& A, const Matrix3d& B) { return LogSO3(A.transpose() * B).norm(); }

Matrix3d RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

// A target whose T axes are not principal, so the principal-axis code has work to do.
// Principal moments 300, 450, 600 kg m^2 about the axes R_principal e_k.
const Matrix3d kPrincipalFrame =
    Eigen::AngleAxisd(0.7, Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();

TargetSpec MakeTarget() {
  TargetSpec t;
  t.inertia.mass = 800.0;
  t.inertia.inertia_com = kPrincipalFrame * Vector3d(300.0, 450.0, 600.0).asDiagonal() * kPrincipalFrame.transpose();
  t.X_TG = Posed(Eigen::AngleAxisd(0.4, Vector3d(1, 2, -1).normalized()).toRotationMatrix(), Vector3d(0.35, -0.8, 0.45));
  t.p_O_com = Vector3d(3.0, 0.0, 0.2);
  return t;
}

TEST(PrincipalAxes, ReconstructInertiaAndFollowSignRule) {
  const TargetSpec target = MakeTarget();
  const PrincipalAxes pa = ComputePrincipalAxes(target.inertia.inertia_com);
  EXPECT_NEAR(pa.moments(0), 300.0, 1e-9);
  EXPECT_NEAR(pa.moments(2), 600.0, 1e-9);
  EXPECT_NEAR(pa.axes.determinant(), 1.0, 1e-12);
  EXPECT_LT((pa.axes * pa.moments.asDiagonal() * pa.axes.transpose() - target.inertia.inertia_com).norm(), 1e-9);
  for (int k = 1; k < 3; ++k) {
    Eigen::Index i = 0;
    pa.axes.col(k).cwiseAbs().maxCoeff(&i);
    EXPECT_GT(pa.axes(i, k), 0.0) << "axis " << k;
  }
  // The major axis is the principal frame's third axis, up to the sign rule.
  EXPECT_NEAR(std::abs(MajorAxis(target.inertia.inertia_com).dot(kPrincipalFrame.col(2))), 1.0, 1e-12);
}

TEST(PrincipalAxes, RepeatedLargestMomentIsAnError) {
  EXPECT_THROW(MajorAxis(Vector3d(1.0, 2.0, 2.0).asDiagonal()), std::invalid_argument);
  EXPECT_THROW(MajorAxis(Vector3d(1.0, 2.0, 2.0 + 1e-7).asDiagonal()), std::invalid_argument);
  EXPECT_NO_THROW(MajorAxis(Vector3d(1.0, 1.0, 2.0).asDiagonal()));  // a repeated minor moment is fine
  EXPECT_THROW(ComputePrincipalAxes(Vector3d(1.0, -2.0, 3.0).asDiagonal()), std::invalid_argument);
}

// Euler's equations for the torque-free rigid body: q_dot = 1/2 q (x) [0, w], I w_dot = -w x I w.
using EulerState = std::array<double, 7>;

struct EulerRhs {
  Matrix3d I, I_inv;
  void operator()(const EulerState& x, EulerState& dx, double /*t*/) const {
    const Eigen::Vector4d q(x[0], x[1], x[2], x[3]);
    const Vector3d w(x[4], x[5], x[6]);
    const Eigen::Vector4d qd = QuatDerivative<double>(q, w);
    const Vector3d wd = I_inv * (-w.cross(I * w));
    for (int i = 0; i < 4; ++i) dx[i] = qd(i);
    for (int i = 0; i < 3; ++i) dx[4 + i] = wd(i);
  }
};

// Integrates from R0 with body rate w0 over [0, t_end]; returns the final orientation and body rate.
std::pair<Matrix3d, Vector3d> IntegrateEuler(const Matrix3d& I, const Matrix3d& R0, const Vector3d& w0, double t_end) {
  namespace odeint = boost::numeric::odeint;
  const Eigen::Vector4d q0 = RotationToQuat(R0);
  EulerState x{q0(0), q0(1), q0(2), q0(3), w0(0), w0(1), w0(2)};
  EulerRhs rhs{I, I.inverse()};
  odeint::integrate_adaptive(odeint::make_controlled(1e-13, 1e-13, odeint::runge_kutta_dopri5<EulerState>()), rhs, x,
                             0.0, t_end, 1e-2);
  const Eigen::Vector4d q = Eigen::Vector4d(x[0], x[1], x[2], x[3]).normalized();
  return {QuatToRotation<double>(q), Vector3d(x[4], x[5], x[6])};
}

TEST(TargetMotion, ClosedFormMatchesIntegratedEulerEquations) {
  const TargetSpec target = MakeTarget();
  std::mt19937 rng(7);
  for (double rate : {4.0 * kDeg, -4.0 * kDeg, 0.5}) {
    const Matrix3d R0 = RandomRotation(rng);
    const double t_ref = 1.5;
    const TargetMotion motion(target, R0, t_ref, rate);
    const double duration = 25.0;
    const auto [R_int, w_int] = IntegrateEuler(target.inertia.inertia_com, R0, motion.AngularVelocity_T(), duration);
    EXPECT_LT(AngleBetween(motion.Orientation(t_ref + duration), R_int), 1e-8) << "rate " << rate;
    // A flat spin about the major axis keeps its body rate.
    EXPECT_LT((w_int - motion.AngularVelocity_T()).norm(), 1e-10 * (1.0 + std::abs(rate)));
  }
}

TEST(TargetMotion, EulerIntegratorShowsStableAndUnstableAxes) {
  // Sanity of the reference integrator: spin about the minor axis is stable, about the intermediate
  // axis unstable (tennis-racket theorem). Growth rate there is w sqrt((I3-I2)(I2-I1)/(I1 I3)).
  const Matrix3d I = Vector3d(300.0, 450.0, 600.0).asDiagonal();
  const double w = 1.0, eps = 1e-6, duration = 25.0;
  const auto minor = IntegrateEuler(I, Matrix3d::Identity(), Vector3d(w, eps, eps), duration);
  const auto middle = IntegrateEuler(I, Matrix3d::Identity(), Vector3d(eps, w, eps), duration);
  const double minor_off = std::hypot(minor.second(1), minor.second(2));
  const double middle_off = std::hypot(middle.second(0), middle.second(2));
  EXPECT_LT(minor_off, 10.0 * eps);
  EXPECT_GT(middle_off, 1000.0 * eps);
}

TEST(TargetMotion, AngularVelocityIsConstantInBothFrames) {
  const TargetSpec target = MakeTarget();
  std::mt19937 rng(3);
  const TargetMotion motion(target, RandomRotation(rng), 0.0, 3.0 * kDeg);
  for (double t : {-20.0, 0.0, 7.3, 40.0}) {
    EXPECT_LT((motion.Orientation(t) * motion.AngularVelocity_T() - motion.AngularVelocity_O()).norm(), 1e-15);
    EXPECT_LT((motion.GraspFrameTwist(t).head<3>() - motion.AngularVelocity_O()).norm(), 1e-15);
    EXPECT_NEAR(motion.Quaternion(t).norm(), 1.0, 1e-14);
  }
}

TEST(Cardan, PreRotationTakesGraspPointOntoMinusX) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Vector3d> cases = {Vector3d(2.0, 0.0, 0.0), Vector3d(-1.5, 0.0, 0.0), Vector3d(1.0, 1e-13, 0.0),
                                 Vector3d(1.0, 0.0, 1e-9), Vector3d(1.0, 0.0, 1e-200), Vector3d(0.0, 0.7, 0.0)};
  for (int i = 0; i < 50; ++i) cases.emplace_back(n(rng), n(rng), n(rng));
  for (const Vector3d& r : cases) {
    const Matrix3d R = PreRotation(r);
    EXPECT_LT((R.transpose() * R - Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
    EXPECT_LT((R * r + r.norm() * Vector3d::UnitX()).norm(), 1e-14 * r.norm()) << r.transpose();
    // Minimal rotation: its axis is perpendicular to both r and e_x (unless r is along x).
    const Vector3d axis = LogSO3(R);
    if (std::hypot(r.y(), r.z()) > 1e-6 * r.norm()) {
      EXPECT_LT(std::abs(axis.dot(r)) / r.norm(), 1e-12);
      EXPECT_LT(std::abs(axis.x()), 1e-12);
    }
  }
  EXPECT_LT((PreRotation(Vector3d(-1.5, 0.0, 0.0)) - Matrix3d::Identity()).norm(), 1e-15);
  // The antipodal rule: the rotation by pi about z.
  EXPECT_LT((PreRotation(Vector3d(2.0, 0.0, 0.0)) - Vector3d(-1.0, -1.0, 1.0).asDiagonal().toDenseMatrix()).norm(),
            1e-15);
  EXPECT_THROW(PreRotation(Vector3d::Zero()), std::invalid_argument);
}

TEST(Cardan, Phi3AloneKeepsGraspPointOnMinusXOfTheCentreOfMass) {
  const TargetSpec target = MakeTarget();
  const double r = target.X_TG.p.norm();
  for (double phi3 = -kPi; phi3 < kPi; phi3 += 0.37) {
    const TargetMotion motion = TargetMotion::FromCardan(target, Vector3d(0.0, 0.0, phi3), 12.5, 4.0 * kDeg);
    const Vector3d p = motion.GraspFramePose(12.5).p - target.p_O_com;
    EXPECT_LT((p - Vector3d(-r, 0.0, 0.0)).norm(), 1e-14) << "phi3 = " << phi3;
  }
}

TEST(Cardan, Phi1AndPhi2PlaceTheGraspPointAndPhi3DoesNotMoveIt) {
  // R r_GP = -|r| Rz(phi1) Ry(phi2) e_x = -|r| (cos1 cos2, sin1 cos2, -sin2): longitude and latitude
  // on the sphere around the centre of mass; phi1, phi2 in [-90, 90] deg face the Servicer (-x).
  const TargetSpec target = MakeTarget();
  const double r = target.X_TG.p.norm();
  for (double phi1 = -90.0; phi1 <= 90.0; phi1 += 30.0)
    for (double phi2 = -90.0; phi2 <= 90.0; phi2 += 45.0) {
      const double a = phi1 * kDeg, b = phi2 * kDeg;
      const Vector3d expected = -r * Vector3d(std::cos(a) * std::cos(b), std::sin(a) * std::cos(b), -std::sin(b));
      for (double phi3 = 0.0; phi3 < 360.0; phi3 += 45.0) {
        const Matrix3d R = TargetOrientationFromCardan(target, Vector3d(a, b, phi3 * kDeg));
        EXPECT_LT((R * target.X_TG.p - expected).norm(), 1e-14);
        EXPECT_LE(expected.x(), 1e-12);
      }
    }
}

TEST(Cardan, RoundTripOnTheDocumentedBranch) {
  const TargetSpec target = MakeTarget();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    const Vector3d phi(kPi * u(rng), 0.5 * kPi * u(rng), kPi * u(rng));
    const Matrix3d R_OT = TargetOrientationFromCardan(target, phi);
    const Vector3d back = CardanAnglesOf(target, R_OT);
    EXPECT_LT((back - phi).norm(), 1e-9) << phi.transpose() << " -> " << back.transpose();
    EXPECT_LT(AngleBetween(TargetOrientationFromCardan(target, back), R_OT), 1e-12);
  }
  // Angles off the branch give the same rotation back on the branch.
  for (int i = 0; i < 100; ++i) {
    const Vector3d phi(3.0 * kPi * u(rng), 2.0 * kPi * u(rng), 3.0 * kPi * u(rng));
    const Matrix3d R_OT = TargetOrientationFromCardan(target, phi);
    const Vector3d back = CardanAnglesOf(target, R_OT);
    EXPECT_LE(std::abs(back(1)), 0.5 * kPi);
    EXPECT_LE(std::abs(back(0)), kPi);
    EXPECT_LE(std::abs(back(2)), kPi);
    EXPECT_LT(AngleBetween(TargetOrientationFromCardan(target, back), R_OT), 1e-9);
  }
}

TEST(Cardan, GimbalLockSetsPhi1ToZero) {
  const TargetSpec target = MakeTarget();
  for (double phi2 : {0.5 * kPi, -0.5 * kPi})
    for (double phi1 : {-1.2, 0.0, 0.9}) {
      const Matrix3d R_OT = TargetOrientationFromCardan(target, Vector3d(phi1, phi2, 0.4));
      const Vector3d back = CardanAnglesOf(target, R_OT);
      EXPECT_EQ(back(0), 0.0);
      EXPECT_NEAR(back(1), phi2, 1e-12);
      EXPECT_LT(AngleBetween(TargetOrientationFromCardan(target, back), R_OT), 1e-12);
    }
  EXPECT_THROW(CardanAnglesOf(target, 2.0 * Matrix3d::Identity()), std::invalid_argument);
}

TEST(TargetMotion, GraspFrameTwistAndAccelerationMatchFiniteDifferences) {
  const TargetSpec target = MakeTarget();
  std::mt19937 rng(9);
  const double h = 1e-4;
  for (double rate : {4.0 * kDeg, -2.5 * kDeg, 0.8}) {
    const TargetMotion motion(target, RandomRotation(rng), 2.0, rate);
    for (double t : {-3.0, 2.0, 14.5}) {
      const Posed Xp = motion.GraspFramePose(t + h), Xm = motion.GraspFramePose(t - h);
      const Vector6d V = motion.GraspFrameTwist(t);
      const Vector3d omega_fd = LogSO3(Xp.R * Xm.R.transpose()) / (2.0 * h);
      const Vector3d v_fd = (Xp.p - Xm.p) / (2.0 * h);
      EXPECT_LT((omega_fd - V.head<3>()).norm(), 1e-9 * (1.0 + std::abs(rate)));
      EXPECT_LT((v_fd - V.tail<3>()).norm(), 1e-8 * (1.0 + rate * rate));
      const Vector6d A_fd = (motion.GraspFrameTwist(t + h) - motion.GraspFrameTwist(t - h)) / (2.0 * h);
      EXPECT_LT((A_fd - motion.GraspFrameAcceleration(t)).norm(), 1e-8 * (1.0 + rate * rate));
      // The grasp frame keeps its place on the body.
      const Posed X_TG = motion.BodyPose(t).Inverse() * motion.GraspFramePose(t);
      EXPECT_LT((X_TG.p - target.X_TG.p).norm(), 1e-14);
      EXPECT_LT((X_TG.R - target.X_TG.R).norm(), 1e-14);
    }
  }
}

TEST(TargetMotion, AdTimeDerivativeOfPoseMatchesFiniteDifferences) {
  const TargetSpec target = MakeTarget();
  std::mt19937 rng(13);
  const TargetMotion motion(target, RandomRotation(rng), 12.5, -4.0 * kDeg);
  const double h = 1e-5;
  for (double t0 : {0.0, 12.5, 21.0}) {
    const AdScalar t = AdVariable(t0, 1, 0);
    const Pose<AdScalar> X = motion.GraspFramePose(t);
    const Posed Xp = motion.GraspFramePose(t0 + h), Xm = motion.GraspFramePose(t0 - h);
    const Vec4<AdScalar> q = motion.Quaternion(t);
    const Eigen::Vector4d q_fd = (motion.Quaternion(t0 + h) - motion.Quaternion(t0 - h)) / (2.0 * h);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(X.p(i).derivatives()(0), (Xp.p(i) - Xm.p(i)) / (2.0 * h), 1e-9);
      EXPECT_NEAR(X.p(i).value(), motion.GraspFramePose(t0).p(i), 1e-15);
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(X.R(i, j).derivatives()(0), (Xp.R(i, j) - Xm.R(i, j)) / (2.0 * h), 1e-9);
    }
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(q(i).derivatives()(0), q_fd(i), 1e-9);
    // And against the twist: dp/dt = v_G.
    const Vector6d V = motion.GraspFrameTwist(t0);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(X.p(i).derivatives()(0), V(3 + i), 1e-15);
  }
}

TEST(FlatSpinFromState, RecoversRateAndOrientation) {
  const TargetSpec target = MakeTarget();
  std::mt19937 rng(17);
  for (double rate : {3.5 * kDeg, -1.0 * kDeg, 0.0}) {
    const Matrix3d R = RandomRotation(rng);
    const Vector3d axis = MajorAxis(target.inertia.inertia_com);
    const FlatSpinState s = FlatSpinFromState(target, RotationToQuat(R), R * (rate * axis), 40.0);
    EXPECT_NEAR(s.spin_rate, rate, 1e-15);
    EXPECT_LT(s.off_axis_rate, 1e-15);
    EXPECT_LT(AngleBetween(s.motion.Orientation(40.0), R), 1e-14);
    // The same motion as one propagated from a different epoch of the same spin.
    const TargetMotion direct(target, R, 40.0, rate);
    EXPECT_LT(AngleBetween(s.motion.Orientation(55.0), direct.Orientation(55.0)), 1e-14);
  }
}

TEST(FlatSpinFromState, RejectsNutationAndBadQuaternions) {
  const TargetSpec target = MakeTarget();
  const Vector3d axis = MajorAxis(target.inertia.inertia_com);
  const Vector3d off = axis.cross(Vector3d::UnitX()).normalized();
  const Eigen::Vector4d q(1.0, 0.0, 0.0, 0.0);
  try {
    FlatSpinFromState(target, q, 0.07 * axis + 2e-3 * off, 0.0);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0.002"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(FlatSpinFromState(target, q, 0.07 * axis + 5e-7 * off, 0.0));
  EXPECT_THROW(FlatSpinFromState(target, Eigen::Vector4d(1.0, 0.1, 0.0, 0.0), 0.07 * axis, 0.0),
               std::invalid_argument);
  EXPECT_THROW(TargetMotion(target, 1.1 * Matrix3d::Identity(), 0.0, 0.1), std::invalid_argument);
}

}  // namespace
}  // namespace spingrasp
