// Two-directional Chamfer distance between points sampled on the deforming mesh and points
// sampled on the guide mesh, with the gradient sent to the mesh vertices through the samples'
// barycentric coordinates. The two directions have separate weights because they do different
// jobs: mesh -> guide pulls the garment onto the guide, guide -> mesh makes it cover the guide
// (one direction alone lets a template shrink; see docs on the deformation stage).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "gg/geometry/sample_surface.h"
#include "gg/mesh/tri_mesh.h"

namespace gg {

struct ChamferValue {
  double forward = 0.0;  // cd    = mean over mesh samples p of |p - nn_guide(p)|^2
  double reverse = 0.0;  // cdrev = mean over guide samples q of |q - nn_mesh(q)|^2 (skipped -> 0)
  int num_skipped = 0;   // guide samples left out of cdrev by the opening protection
};

// Nearest neighbours of the previous evaluation, used to seed the searches of the next one:
// forward[i] an index into the guide points for mesh sample i, reverse[j] an index into the mesh
// samples for guide point j. Any in-range index is a valid hint (it only bounds the search), so
// hints stay correct when samples change; they save time while the samples are the same ones.
// Lists of the wrong length are ignored.
struct ChamferHints {
  std::vector<std::uint32_t> forward, reverse;
};

struct ChamferWeights {
  double forward = 1.0;  // w_cd
  double reverse = 1.0;  // w_cdrev
};

// Usage: build once per guide sample set (set_guide_points builds a KD-tree over them; rebuilding
// every iteration for freshly resampled guide points is the caller's choice and costs about a
// millisecond for 10K points), then call evaluate() every iteration with fresh mesh samples.
//
// Opening protection. The guide is watertight, so its caps cover the garment's neck, sleeve and
// hem openings; guide samples on a cap are nearest to the opening's rim and the reverse term would
// pull the rim inward until the opening is a slit. With set_protected_faces(mask), a guide sample
// whose nearest mesh sample lies on a protected face contributes nothing to cdrev (it is still
// counted in the mean's denominator, so the value does not jump when the skipped set changes)
// and is counted in ChamferValue::num_skipped. rim_faces() below builds the usual mask: the faces
// within a k-ring of the openings' boundary vertices. The forward term is never masked.
class ChamferLoss {
 public:
  ChamferLoss();
  // Same as default construction followed by set_guide_points(guide_points).
  explicit ChamferLoss(const Eigen::Ref<const MatX3d>& guide_points);
  ~ChamferLoss();
  ChamferLoss(ChamferLoss&&) noexcept;
  ChamferLoss& operator=(ChamferLoss&&) noexcept;

  // Q: #Q by 3 guide samples (copied). Rebuilds the KD-tree. Throws InvalidInputError on an empty
  // or non-finite set.
  void set_guide_points(const Eigen::Ref<const MatX3d>& Q);
  const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& guide_points() const;

  // mask: #F flags, true = guide samples nearest to this face are skipped. Empty = no protection.
  void set_protected_faces(std::vector<bool> mask);
  const std::vector<bool>& protected_faces() const { return protected_; }

  // V #V by 3, F #F by 3 the current mesh; samples: (face, bary) on it — their points are
  // recomputed from V, so fixed samples may be reused at different V. Returns both terms
  // separately. If grad != nullptr it is resized to #V by 3 and set to
  // d(w.forward * cd + w.reverse * cdrev)/dV, with the nearest-neighbour assignment held fixed
  // (exact almost everywhere). Deterministic for any thread count. hints: when not null, read
  // to seed the nearest-neighbour searches and overwritten with this evaluation's neighbours
  // (the values do not depend on the hints, up to ties between equally near points).
  // Throws InvalidInputError when no guide points are set, the samples are empty, or the
  // protected-face mask does not have #F entries.
  ChamferValue evaluate(const Eigen::Ref<const MatX3d>& V, const Eigen::Ref<const MatX3i>& F,
                        const SurfaceSamples& samples, const ChamferWeights& w, MatX3d* grad,
                        ChamferHints* hints = nullptr) const;

 private:
  struct GuideIndex;
  std::unique_ptr<GuideIndex> guide_;
  std::vector<bool> protected_;
};

// Faces within `rings` rings of the openings' rims: rings = 1 marks the faces that touch a vertex
// of a loop, rings = k also those touching a vertex at most k-1 edges away from one. rings = 0
// marks nothing. loops: boundary loops as vertex index lists (order irrelevant here).
// Returns #F flags for ChamferLoss::set_protected_faces.
std::vector<bool> rim_faces(int num_vertices, const Eigen::Ref<const MatX3i>& F,
                            const std::vector<std::vector<int>>& loops, int rings = 1);

}  // namespace gg
