// MultibodyModel: construction, look-ups and consistency checks.
#include "planner/dynamics/multibody_model.h"

#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace spingrasp {

double MultibodyModel::TotalMass() const {
  double m = 0.0;
  for (const Body& b : bodies_) m += b.inertia.mass;
  return m;
}

int MultibodyModel::BodyIndex(const std::string& name) const {
  for (int i = 0; i < num_bodies(); ++i)
    if (bodies_[i].name == name) return i;
  throw std::invalid_argument("MultibodyModel: no body named '" + name + "'");
}

bool MultibodyModel::HasFrame(const std::string& name) const {
  for (const Frame& f : frames_)
    if (f.name == name) return true;
  return false;
}

int MultibodyModel::FrameIndex(const std::string& name) const {
  for (int i = 0; i < static_cast<int>(frames_.size()); ++i)
    if (frames_[i].name == name) return i;
  throw std::invalid_argument("MultibodyModel: no frame named '" + name + "'");
}

Eigen::VectorXd MultibodyModel::LowerLimits() const {
  Eigen::VectorXd v(num_joints());
  for (int j = 0; j < num_joints(); ++j) v(j) = bodies_[j + 1].lower;
  return v;
}
Eigen::VectorXd MultibodyModel::UpperLimits() const {
  Eigen::VectorXd v(num_joints());
  for (int j = 0; j < num_joints(); ++j) v(j) = bodies_[j + 1].upper;
  return v;
}
Eigen::VectorXd MultibodyModel::VelocityLimits() const {
  Eigen::VectorXd v(num_joints());
  for (int j = 0; j < num_joints(); ++j) v(j) = bodies_[j + 1].velocity_limit;
  return v;
}

int MultibodyModel::AddBase(const std::string& name, const RigidInertia& inertia) {
  if (!bodies_.empty()) throw std::invalid_argument("MultibodyModel: base '" + name + "' added twice");
  Body b;
  b.name = name;
  b.inertia = inertia;
  bodies_.push_back(b);
  frames_.push_back(Frame{name, 0, Posed::Identity()});
  return 0;
}

int MultibodyModel::AddRevoluteBody(const Body& body) {
  if (bodies_.empty()) throw std::invalid_argument("MultibodyModel: add the base before body '" + body.name + "'");
  if (body.parent < 0 || body.parent >= num_bodies())
    throw std::invalid_argument("MultibodyModel: body '" + body.name + "' has unknown parent index " +
                                std::to_string(body.parent));
  bodies_.push_back(body);
  const int index = num_bodies() - 1;
  frames_.push_back(Frame{body.name, index, Posed::Identity()});
  return index;
}

int MultibodyModel::AddFrame(const Frame& frame) {
  if (frame.body < 0 || frame.body >= num_bodies())
    throw std::invalid_argument("MultibodyModel: frame '" + frame.name + "' on unknown body index " +
                                std::to_string(frame.body));
  if (HasFrame(frame.name)) throw std::invalid_argument("MultibodyModel: frame '" + frame.name + "' added twice");
  frames_.push_back(frame);
  return static_cast<int>(frames_.size()) - 1;
}

MultibodyModel MultibodyModel::WithPayload(int body, const RigidInertia& payload, const Posed& X_B_payload) const {
  if (body < 0 || body >= num_bodies())
    throw std::invalid_argument("MultibodyModel::WithPayload: unknown body index " + std::to_string(body));
  MultibodyModel out = *this;
  out.bodies_[body].inertia = bodies_[body].inertia.Combined(payload, X_B_payload);
  return out;
}

namespace {
void CheckInertia(const std::string& what, const RigidInertia& I) {
  std::ostringstream err;
  if (!(I.mass > 0.0) || !std::isfinite(I.mass)) {
    err << what << ": mass must be positive and finite, got " << I.mass;
    throw std::invalid_argument(err.str());
  }
  if (!I.com.allFinite() || !I.inertia_com.allFinite()) throw std::invalid_argument(what + ": non-finite inertia");
  if ((I.inertia_com - I.inertia_com.transpose()).norm() > 1e-9 * (1.0 + I.inertia_com.norm()))
    throw std::invalid_argument(what + ": inertia tensor is not symmetric");
  Eigen::SelfAdjointEigenSolver<Matrix3d> es(I.inertia_com);
  const Vector3d e = es.eigenvalues();
  if (e.minCoeff() <= 0.0) {
    err << what << ": inertia tensor is not positive definite (eigenvalues " << e.transpose() << ")";
    throw std::invalid_argument(err.str());
  }
  // Principal moments of a real body satisfy the triangle inequality.
  const double tol = 1e-9 * e.sum();
  if (e(0) + e(1) < e(2) - tol) {
    err << what << ": principal moments " << e.transpose() << " violate the triangle inequality";
    throw std::invalid_argument(err.str());
  }
}
}  // namespace

void MultibodyModel::Validate() const {
  if (bodies_.empty()) throw std::invalid_argument("MultibodyModel: no bodies");
  for (int i = 0; i < num_bodies(); ++i) {
    const Body& b = bodies_[i];
    CheckInertia("body '" + b.name + "'", b.inertia);
    if (i == 0) continue;
    if (std::abs(b.axis.norm() - 1.0) > 1e-9)
      throw std::invalid_argument("joint '" + b.joint_name + "': axis is not a unit vector");
    if (!(b.lower < b.upper))
      throw std::invalid_argument("joint '" + b.joint_name + "': lower limit " + std::to_string(b.lower) +
                                  " is not below upper limit " + std::to_string(b.upper));
    if (!(b.velocity_limit > 0.0))
      throw std::invalid_argument("joint '" + b.joint_name + "': velocity limit must be positive, got " +
                                  std::to_string(b.velocity_limit));
  }
}

}  // namespace spingrasp
