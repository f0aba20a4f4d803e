// garmentgen's own parametric body. Its surface is the smooth union (log-sum-exp) of a lofted torso
// with elliptical sections and rounded limb segments, head and feet placed along a skeleton by
// the shape parameters; it is meshed once per shape with guaranteed triangle quality, skinned to the
// skeleton by smoothed soft ownership of the parts, and posed with linear blend skinning.
// The rest pose is the A-pose; Y up, facing +Z, metres, soles on y = 0, left side on +x.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "gg/body/body_shape.h"
#include "gg/body/skeleton.h"
#include "gg/mesh/tri_mesh.h"

namespace gg::body {

// Where a surface point sits relative to the part that owns it: part index and four normalised
// coordinates (position along the part, two cross-section coordinates, cap overshoot). Placing the
// same coordinates on another shape's parts gives the corresponding point of that shape.
struct PartCoord {
  int part = 0;
  std::array<double, 4> c{};
};

// The implicit surface of one shape in the rest pose.
class BodyImplicit {
 public:
  // `calibration` scales the chest, waist and hip sections (1 = the plain ellipse perimeters);
  // by default the constructor computes the scales that make the surface's tape-measured girths
  // equal the parameters.
  explicit BodyImplicit(const BodyShape& shape);
  BodyImplicit(const BodyShape& shape, const std::array<double, 3>& calibration);

  // Smooth-union field: negative inside, positive outside, about the distance near the surface.
  double operator()(const Eigen::Vector3d& p) const;

  const BodyShape& shape() const { return shape_; }
  const Skeleton& skeleton() const { return skeleton_; }
  const std::array<double, 3>& calibration() const { return calibration_; }
  // Heights of the chest, waist and hip girth sections, and the torso centre (x, z) there.
  std::array<double, 3> girth_levels() const;
  Eigen::Vector2d torso_centre(double y) const;

  int num_parts() const;
  PartCoord locate(const Eigen::Vector3d& p) const;   // coordinates in the owning part
  Eigen::Vector3d place(const PartCoord& c) const;    // inverse of locate for this shape
  // Soft ownership turned into joint weights (#J, summing to 1) at p.
  Eigen::VectorXd joint_weights(const Eigen::Vector3d& p) const;
  // Points near the surface of every part (seeds for meshing), an inside point and a bounding radius.
  std::vector<Eigen::Vector3d> seeds() const;
  Eigen::Vector3d inside_point() const;
  double bounding_radius() const;

  // A limb part: elliptical sections (radii r1 along e1, r2 along e2 = u x e1) varying linearly
  // from a to b, closed by half-ellipsoid caps of half-lengths cap_a / cap_b along the axis u.
  struct Segment {
    int joint = 0;
    Eigen::Vector3d a, b, e1;
    double r1a, r2a, r1b, r2b, cap_a, cap_b;
  };
  struct Ellipsoid {
    int joint = 0;
    Eigen::Vector3d c, r;
  };

 private:
  void build();
  // A point in one part's own normalised coordinates (the PartCoord layout; the part's surface is
  // where the last three have unit norm) and the part's smallest radius, which turns that norm
  // into an approximate distance.
  struct LocalCoord {
    std::array<double, 4> c{};
    double scale = 1.0;
  };
  LocalCoord part_coord(int part, const Eigen::Vector3d& p) const;
  double part_value(int part, const Eigen::Vector3d& p) const;

  BodyShape shape_;
  std::array<double, 3> calibration_{1.0, 1.0, 1.0};
  Skeleton skeleton_;
  std::vector<double> ly_, la_, lb_, lz_;  // torso loft knots: height, half width, half depth, centre z
  double cap_bot_ = 0, cap_top_ = 0;
  std::array<int, 3> torso_joints_{};      // pelvis, spine, chest
  std::vector<Segment> segments_;
  std::vector<Ellipsoid> ellipsoids_;
  double k_ = 0.008;  // smooth-union radius
};

struct BodyMeshOptions {
  double edge_scale = 1.0;  // multiplies the target edge length (about 1.8 cm at 1.70 m)
  int weight_smoothing_iterations = 8;
};

struct ParametricBody {
  BodyShape shape;
  std::array<double, 3> calibration{1.0, 1.0, 1.0};
  Skeleton skeleton;                 // rest (A-pose) joints
  TriMesh mesh;                      // rest mesh, metres
  Eigen::MatrixXd W;                 // #V by #J skin weights, rows sum to 1
  std::vector<PartCoord> coords;     // #V part coordinates (for reshape)
};

// Builds the implicit surface of `shape`, meshes it and computes skin weights.
ParametricBody make_parametric_body(const BodyShape& shape, const BodyMeshOptions& options = {});

// The template's rest vertices (#V by 3) and joints (#J by 3) carried to another shape, same
// topology and weights (the template's girth calibration is kept, so this is smooth in `shape`).
void reshape(const ParametricBody& body, const BodyShape& shape, MatX3d& V, MatX3d& J);

// Axis-angle rotation (radians) per joint. Names: "a" (rest, all zero), "t" (arms horizontal,
// legs straight), or a JSON file {"joint name": [rx, ry, rz] in degrees, ...}. Throws
// InvalidInputError for unknown names, joints or malformed files.
std::vector<Eigen::Vector3d> body_pose(const Skeleton& skeleton, const std::string& name);

// Rest vertices V (#V by 3) posed by LBS with joints J (#J by 3).
MatX3d pose_vertices(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3d>& J,
                     const std::vector<int>& parents, const Eigen::Ref<const Eigen::MatrixXd>& W,
                     const std::vector<Eigen::Vector3d>& pose);

}  // namespace gg::body
