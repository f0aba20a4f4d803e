// Plausible ranges for the joint rotations a fit may choose, and how strongly the pose prior holds
// each joint at rest: a garment that covers a body loosely (a flat generated T-shirt) says little
// about its spine or knees, and without limits the fit twisted the spine by 56 degrees.
#pragma once

#include <string_view>

#include <Eigen/Core>

namespace gg::body {

struct JointLimit {
  // Bounds on the axis-angle components (radians) of the joint's rotation relative to its parent
  // (x: bend forward/back, y: twist about the vertical, z: bend sideways, in the rest frame).
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(-3.2), hi = Eigen::Vector3d::Constant(3.2);
  double prior_weight = 1.0;  // multiplies FitOptions::pose_prior for this joint
};

// The limits of a joint of garmentgen's body or an SMPL-family model, by name ("spine", "chest",
// "spine1".."spine3", "neck", "head", "*_clavicle", "*_collar", "*_shoulder", "*_elbow", "*_hip",
// "*_knee"); other names are unlimited with prior weight 1.
JointLimit joint_limit(std::string_view name);

}  // namespace gg::body
