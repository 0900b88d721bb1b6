// The serial chain of revolute joints both compiled kernels build from
// boomplan.planning.kernel.model_parts (one definition for _newton_kernel and
// _control_kernel; each module compiles its own copy, as they cannot share C++ types).
#pragma once

#include <nanobind/ndarray.h>

#include <pinocchio/multibody.hpp>

#include <stdexcept>
#include <string>
#include <vector>

namespace boomplan_kernel {

using ChainArray1 =
    nanobind::ndarray<const double, nanobind::ndim<1>, nanobind::c_contig, nanobind::device::cpu>;
using ChainArray2 =
    nanobind::ndarray<const double, nanobind::ndim<2>, nanobind::c_contig, nanobind::device::cpu>;

// Adds the chain to `model` and returns the tip frame. Joint kinds: 0, 1, 2 = revolute
// about the joint frame's x, y, z (JointModelRX/RY/RZ); 3 = revolute about `axes[i]`
// (JointModelRevoluteUnaligned). `placements` stacks one 4 x 4 placement per joint, m;
// `lower`/`upper` are the position limits, rad. Errors start with `who`.
inline pinocchio::FrameIndex build_chain(pinocchio::Model& model, const std::vector<int>& parents,
                                         const std::vector<int>& kinds, const ChainArray2& axes,
                                         const ChainArray2& placements, const ChainArray1& lower,
                                         const ChainArray1& upper, int tip_parent,
                                         const ChainArray2& tip_placement,
                                         const std::string& who) {
  const size_t n = kinds.size();
  if (parents.size() != n || axes.shape(0) != n || axes.shape(1) != 3 ||
      placements.shape(0) != 4 * n || placements.shape(1) != 4 || lower.shape(0) != n ||
      upper.shape(0) != n || tip_placement.shape(0) != 4 || tip_placement.shape(1) != 4)
    throw std::invalid_argument(who + ": inconsistent model shapes");
  auto se3 = [](const double* m) {
    Eigen::Matrix4d M = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(m);
    return pinocchio::SE3(M.topLeftCorner<3, 3>(), M.topRightCorner<3, 1>());
  };
  for (size_t i = 0; i < n; ++i) {
    const pinocchio::SE3 placement = se3(placements.data() + 16 * i);
    const std::string name = "j" + std::to_string(i + 1);
    const Eigen::VectorXd effort = Eigen::VectorXd::Constant(1, 1e30);
    const Eigen::VectorXd lo = Eigen::VectorXd::Constant(1, lower(i));
    const Eigen::VectorXd up = Eigen::VectorXd::Constant(1, upper(i));
    const auto parent = static_cast<pinocchio::JointIndex>(parents[i]);
    switch (kinds[i]) {
      case 0:
        model.addJoint(parent, pinocchio::JointModelRX(), placement, name, effort, effort, lo, up);
        break;
      case 1:
        model.addJoint(parent, pinocchio::JointModelRY(), placement, name, effort, effort, lo, up);
        break;
      case 2:
        model.addJoint(parent, pinocchio::JointModelRZ(), placement, name, effort, effort, lo, up);
        break;
      case 3: {
        const Eigen::Vector3d axis(axes(i, 0), axes(i, 1), axes(i, 2));
        model.addJoint(parent, pinocchio::JointModelRevoluteUnaligned(axis), placement, name,
                       effort, effort, lo, up);
        break;
      }
      default:
        throw std::invalid_argument(who + ": unknown joint kind");
    }
  }
  if (tip_parent < 0 || tip_parent > static_cast<int>(n))
    throw std::invalid_argument(who + ": tip parent out of range");
  return model.addFrame(pinocchio::Frame("tip", static_cast<pinocchio::JointIndex>(tip_parent),
                                         se3(tip_placement.data()), pinocchio::OP_FRAME));
}

}  // namespace boomplan_kernel
