// A kinematic tree of joints: names, parents and rest positions. Shared by garmentgen's own body
// and by SMPL-family models, so one forward-kinematics / skinning code serves both.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "gg/mesh/tri_mesh.h"

namespace gg::body {

struct Skeleton {
  std::vector<std::string> names;  // #J joint names
  std::vector<int> parents;        // #J parent index, -1 for the root; parents[j] < j
  MatX3d J;                        // #J by 3 rest joint positions

  int num_joints() const { return static_cast<int>(parents.size()); }
  // Index of the joint called `name`, -1 when there is none.
  int find(std::string_view name) const;
};

}  // namespace gg::body
