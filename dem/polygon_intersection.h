#pragma once
/// Convex–convex polygon intersection and the contact geometry of MODEL.md §2:
/// overlap polygon, its area and centroid, the boundary intersection points C_k
/// and the contact line C = Σ (C_{2k} − C_{2k−1}).

#include "types.h"

#include <array>
#include <cstdint>

namespace dem
{
/// Largest number of vertices of one grain.
constexpr int max_polygon_vertices = 24;
/// Largest number of vertices of an overlap polygon (≤ na + nb).
constexpr int max_overlap_vertices = 2 * max_polygon_vertices;

/// Result of intersecting two convex counter-clockwise polygons A and B.
struct ConvexOverlap
{
  int                                    n_vertices = 0; ///< vertices of the overlap polygon
  std::array<Vec2, max_overlap_vertices> vertices;       ///< counter-clockwise [m]
  /// owner[k] = 0 when the edge vertices[k] → vertices[k+1] lies on the boundary of A,
  /// 1 when it lies on the boundary of B.
  std::array<std::uint8_t, max_overlap_vertices> owner;
  double                                         area = 0; ///< overlap area A [m²]
  Vec2 centroid    = Vec2::Zero();                         ///< centroid of the overlap polygon [m]
  int  n_crossings = 0; ///< number of boundary intersection points (2, 4, 6 …)
  std::array<Vec2, max_overlap_vertices> crossings; ///< C_k in counter-clockwise order [m]
  /// Contact line C (MODEL.md §2): sum over the chains of A's boundary inside B of
  /// (chain end − chain start), walking counter-clockwise. Two crossings give the chord
  /// C2 − C1; four give C1C2 + C3C4. Zero when the boundaries do not cross.
  Vec2 contact_line = Vec2::Zero();
};

/// Intersects the convex counter-clockwise polygons a[0..na) and b[0..nb) by
/// Sutherland–Hodgman clipping of A against the half-planes of B, tracking which
/// boundary each overlap edge lies on. Returns false (and n_vertices = 0, area = 0)
/// when the interiors do not overlap. Half-planes of B that contain the axis-aligned box of
/// the working polygon (A, then what is left of it after each cut; with a margin far above
/// rounding) are skipped without a vertex test: the result is bit-identical to
/// intersect_convex_full.
bool intersect_convex(const Vec2 *a, int na, const Vec2 *b, int nb, ConvexOverlap &out);

/// The same overlap by one walk round A (O(na·nb) sign tests, then O(na + nb)): every vertex
/// of A is tested once against every line of B; each edge of A is clipped to B by its
/// entering and leaving lines (Cyrus–Beck on those signs); the overlap is A's edges and
/// vertices inside B joined by the chains of B's vertices between an exit and the next
/// entry. A crossing on an edge of A that no other line of B cuts first is the clip's point
/// bit for bit; the others (an edge of A cut twice, B's corners, which the clip forms as
/// crossings of crossings) differ from intersect_convex in the last bits only (area,
/// centroid and contact line within 1e-12 relative; tests/dem/test_polygon_walk.cc). Signs
/// that contradict each other (rounding at a shared edge) fall back to
/// intersect_convex_full.
bool intersect_convex_walk(const Vec2 *a, int na, const Vec2 *b, int nb, ConvexOverlap &out);

/// The same clip with every half-plane of B tested on every working vertex: the reference
/// of intersect_convex in tests and benchmarks.
bool intersect_convex_full(const Vec2 *a, int na, const Vec2 *b, int nb, ConvexOverlap &out);

/// Code of a separating edge for separated_by(): k in [0, na) is edge k of A,
/// separating_edge_b + k edge k of B; no_separating_edge for none.
constexpr int separating_edge_b  = 32;
constexpr int no_separating_edge = -1;

/// True when edge `code` (separating_edge()) separates A and B by a gap far above rounding:
/// every vertex of the other polygon lies outside that edge's half-plane by more than
/// 1e-12 × the coordinates. Then intersect_convex returns false; the test costs one pass
/// over the other polygon's vertices (temporal coherence: last step's separating edge).
bool separated_by(const Vec2 *a, int na, const Vec2 *b, int nb, int code);

/// An edge of A or B that separates them in the sense of separated_by(), or
/// no_separating_edge (the boundaries overlap or touch within the margin).
int separating_edge(const Vec2 *a, int na, const Vec2 *b, int nb);

/// Quick rejection: true when the axis-aligned boxes of a and b overlap.
bool bounding_boxes_overlap(const Vec2 *a, int na, const Vec2 *b, int nb);

} // namespace dem
