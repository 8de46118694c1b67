#pragma once
// The exact 3D audit: lines of sight and camera bodies checked against the model's own
// triangles, not against a rasterisation of them. The ground truth the height columns
// (height_columns.h: conservative bit columns) are tested against; nothing in the
// planners calls it yet.
//
// Exactness: the triangles are the scene's float vertices, held as doubles (every float
// is a double, so nothing is rounded), and every decision is an exact predicate or exact
// rational arithmetic on those doubles and on the query's doubles. The answers are the
// true answers for the stored geometry, with no tolerance: touching counts as meeting.
//
// Degenerate triangles are kept, as what they are: three collinear vertices are the
// segment between the outer two, three equal vertices a point. A segment of zero length
// is a point and is tested as one. The trees are built up front, so the const queries
// may run concurrently.
#include <memory>
#include <optional>

#include "tourgen/base/diagnostics.h"
#include "tourgen/layout/height_columns.h"
#include "tourgen/scene/scene.h"

namespace tourgen {

/// What the audit holds. buildTriangleAudit checks them and names a bad one.
struct TriangleAuditOptions {
  /// World heights [m] of interest, closed: only triangles with a point in
  /// [y_lo_m, y_hi_m] are kept (less memory); queries must then stay inside it.
  /// nullopt: every triangle, any height. [Limit: finite, y_lo_m <= y_hi_m.]
  std::optional<double> y_lo_m, y_hi_m;
};

class TriangleAudit {
 public:
  TriangleAudit(TriangleAudit&&) noexcept;
  TriangleAudit& operator=(TriangleAudit&&) noexcept;
  ~TriangleAudit();

  /// True when the closed segment from `from` to `to` meets no triangle (touching an
  /// edge, a vertex or lying in a triangle's plane across it counts as meeting).
  /// Exact (see above). False, as "cannot know", when an end is not finite or, with a
  /// height range, an end lies outside it (the segment lies within the range when both
  /// ends do). O(log n + triangles whose boxes the segment meets) with the AABB tree.
  bool segmentClear(const WorldPoint& from, const WorldPoint& to) const;

  /// True when the closed vertical cylinder of radius_m about the world point (x_m, z_m)
  /// from height y_lo_m to y_hi_m (the camera body bodyFree models) meets no triangle.
  /// Exact: a triangle meets it when its part in the slab y in [y_lo_m, y_hi_m],
  /// projected onto the floor, comes within radius_m of the axis (distance <= radius_m,
  /// so a body exactly touching a wall is NOT free; bodyFree calls it free). Decided
  /// with exact rational arithmetic after an exact box filter.
  /// False, as "cannot know", for non-finite input or, with a height range, a body
  /// reaching outside it. [Limit: radius_m >= 0, y_lo_m <= y_hi_m; else false.]
  bool cylinderClear(double x_m, double z_m, double radius_m, double y_lo_m, double y_hi_m) const;

  std::size_t triangleCount() const;    ///< proper (non-degenerate) triangles kept
  std::size_t degenerateCount() const;  ///< degenerate triangles kept (segments, points)
  double memoryBytes() const;           ///< the estimate checked before building [bytes]
  double build_s = 0;                   ///< wall time of the build

 private:
  friend std::optional<TriangleAudit> buildTriangleAudit(const Scene&, const TriangleAuditOptions&, Diagnostics&);
  struct Impl;
  explicit TriangleAudit(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Memory the audit of `triangles` proper triangles takes at most [bytes]: the triangle
/// copies, the tree's primitives (twice, for the vector's growth) and its nodes.
double triangleAuditBytes(std::size_t triangles);

/// Builds the audit of `scene`'s triangles (world, +Y up, metres). Bad options, a
/// vertex that is not finite, or an audit over the memory budget (estimated from the
/// triangles kept before anything is allocated) give nullopt with one error in `diag`.
/// O(n log n) for n triangles kept.
std::optional<TriangleAudit> buildTriangleAudit(const Scene& scene, const TriangleAuditOptions& options,
                                                Diagnostics& diag);

}  // namespace tourgen
