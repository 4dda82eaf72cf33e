#include <console_bridge/console.h>

#include <urdf_parser/urdf_parser.h>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <mutex>
#include <sstream>
#include <vector>

#include "brickkit/errors.hpp"
#include "brickkit/kinematics.hpp"
#include "brickkit/panda.hpp"

namespace brickkit {
namespace {

// Collects urdfdom's console_bridge messages while a URDF is parsed, so that a parse failure
// can say why (urdfdom only returns a null model).
class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!text_.empty()) text_ += "; ";
      text_ += text;
    }
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << pose.position.x, pose.position.y, pose.position.z;
  X.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  return X;
}

}  // namespace

HigherOrderLimitTable PandaHigherOrderLimits() {
  HigherOrderLimitTable table;
  for (int i = 0; i < panda::kDof; ++i) {
    table["panda_joint" + std::to_string(i + 1)] = {panda::kMaxAcceleration[i], panda::kMaxJerk[i]};
  }
  return table;
}

Chain Chain::FromUrdfFile(const std::string& path, const std::string& base, const std::string& tip,
                          const HigherOrderLimitTable& higher_order) {
  std::ifstream in(path);
  ThrowUnless(in.good(), "cannot read URDF file " + path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return FromUrdfString(buffer.str(), base, tip, higher_order, path);
}

Chain Chain::FromUrdfString(const std::string& xml, const std::string& base, const std::string& tip,
                            const HigherOrderLimitTable& higher_order,
                            const std::string& source_name) {
  urdf::ModelInterfaceSharedPtr model;
  {
    static std::mutex console_mutex;  // console_bridge's handler is global
    std::lock_guard<std::mutex> lock(console_mutex);
    CollectingHandler handler;
    struct Restore {  // also when urdfdom throws
      ~Restore() { console_bridge::restorePreviousOutputHandler(); }
    } restore;
    console_bridge::useOutputHandler(&handler);
    try {
      model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      throw InputError(source_name + ": not a valid URDF: " + e.what());
    }
    ThrowUnless(model != nullptr, source_name + ": not a valid URDF" +
                                      (handler.text().empty() ? "" : ": " + handler.text()));
  }
  ThrowUnless(model->getLink(base) != nullptr,
              source_name + ": the chain's base link '" + base + "' is missing");
  urdf::LinkConstSharedPtr link = model->getLink(tip);
  ThrowUnless(link != nullptr, source_name + ": the chain's tip link '" + tip + "' is missing");

  // Walk from the tip up to the base, then reverse.
  std::vector<urdf::JointConstSharedPtr> joints;
  while (link->name != base) {
    ThrowUnless(link->parent_joint != nullptr,
                source_name + ": link '" + tip + "' is not below the base link '" + base + "'");
    joints.push_back(link->parent_joint);
    link = model->getLink(link->parent_joint->parent_link_name);
  }
  std::reverse(joints.begin(), joints.end());

  Chain chain;
  chain.base_ = base;
  chain.tip_ = tip;
  int n = 0;
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();  // fixed offsets since last joint
  for (const auto& joint : joints) {
    pending = pending * ToIsometry(joint->parent_to_joint_origin_transform);
    if (joint->type == urdf::Joint::FIXED) continue;
    ThrowUnless(joint->type == urdf::Joint::REVOLUTE,
                source_name + ": joint '" + joint->name +
                    "' on the chain is not revolute or fixed (only revolute joints are supported)");
    ThrowUnless(n < kChainDof, source_name + ": the chain " + base + " -> " + tip +
                                   " has more than " + std::to_string(kChainDof) +
                                   " moving joints");
    ThrowUnless(joint->limits != nullptr,
                source_name + ": joint '" + joint->name + "' has no <limit>");
    const auto& l = *joint->limits;
    ThrowUnless(l.lower < l.upper, source_name + ": joint '" + joint->name +
                                       "' has no position range (lower must be below upper)");
    ThrowUnless(l.velocity > 0,
                source_name + ": joint '" + joint->name + "' has no velocity limit");
    ThrowUnless(l.effort > 0, source_name + ": joint '" + joint->name + "' has no effort limit");
    auto extra = higher_order.find(joint->name);
    ThrowUnless(
        extra != higher_order.end() && extra->second.acceleration > 0 && extra->second.jerk > 0,
        source_name + ": joint '" + joint->name +
            "' has no acceleration and jerk limits in the limits table");
    Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
    ThrowUnless(axis.norm() > 0.5, source_name + ": joint '" + joint->name + "' has no axis");
    chain.joint_names_[n] = joint->name;
    chain.limits_[n] = {
        l.lower, l.upper, l.velocity, extra->second.acceleration, extra->second.jerk, l.effort};
    chain.origins_[n] = pending;
    chain.axes_[n] = axis.normalized();
    pending = Eigen::Isometry3d::Identity();
    ++n;
  }
  ThrowUnless(n == kChainDof, source_name + ": the chain " + base + " -> " + tip + " has " +
                                  std::to_string(n) + " moving joints, expected " +
                                  std::to_string(kChainDof));
  chain.tip_offset_ = pending;
  return chain;
}

JointVector Chain::lower() const {
  JointVector v;
  for (int i = 0; i < kChainDof; ++i) v[i] = limits_[i].lower;
  return v;
}

JointVector Chain::upper() const {
  JointVector v;
  for (int i = 0; i < kChainDof; ++i) v[i] = limits_[i].upper;
  return v;
}

bool Chain::WithinLimits(const JointVector& q, double tolerance) const {
  for (int i = 0; i < kChainDof; ++i) {
    if (!(q[i] >= limits_[i].lower - tolerance && q[i] <= limits_[i].upper + tolerance)) {
      return false;
    }
  }
  return true;
}

}  // namespace brickkit
