#pragma once
/// Floppy membrane: stress control of a sample without kinematic constraint (MODEL.md §3,
/// thesis §3.3, Eq. (3.4)).
///
/// Detection (at the first step, every K steps, or on demand):
/// (1) the outer contour of the sample is traced through the contact points: start at the
///     lowest vertex (smallest y, then smallest x) of the largest cluster of grains in
///     contact, walk counter-clockwise along polygon P until its boundary enters a
///     neighbour Q (the first crossing along the edge), continue on Q, … until the start
///     vertex is reached again. Crossings within merge_distance of their neighbour on the
///     contour are dropped. **Choice:** neighbours are the pairs whose polygons, dilated by
///     1 + touch_tolerance, overlap, so that grains of a perfect packing that only touch
///     count as being in contact; crossings are computed on the dilated polygons and mapped
///     back onto the grains. Each grain is dilated about its centroid shifted by 0.1 R in a
///     fixed direction of its own (golden-angle sequence), so that collinear edges of
///     neighbours (a row of squares, a box-clipped packing) become distinct and every
///     crossing is transversal. A walk that does not close within 4 (Σ vertices) + 64
///     moves, or whose contour encloses less than the cluster's Σ A − Σ overlaps (up to
///     10⁻⁴), is abandoned (status trace_failed, the previous membrane is kept).
/// (2) the membrane starts from the convex hull of the contour points (strict hull);
/// (3) between consecutive membrane points b_i, b_j the contour point b_k lying between them
///     along the contour that maximises the angle ∠(b_i − b_k, b_j − b_k) ∈ [0, π] is
///     inserted when that angle is ≥ θth, recursively, until no pair qualifies. A point close
///     to the chord b_i b_j (angle near π) is inserted, a point deep in a fjord (small angle)
///     is not: θth = π gives the convex hull, smaller θth follows the contour further into
///     the fjords, and the point set for a smaller θth contains the one for a larger θth.
/// (4) each membrane segment b_i → b_j (counter-clockwise) has the outward normal-length
///     vector N = (Δy, −Δx) in code coordinates, i.e. the thesis's N = (Δx2, −Δx1) with
///     N1 = N_y (axis 1 = y) and N2 = N_x (axis 2 = x), and carries
///     f = −(σ1ᶜ N1 e1 + σ2ᶜ N2 e2), f_x = −σ2ᶜ N_x, f_y = −σ1ᶜ N_y, with the compressive
///     applied stresses σᶜ ≥ 0. An "A-type" segment (b_i, b_j consecutive contour points:
///     it lies on one polygon edge) is loaded at its midpoint on the polygon owning that
///     edge; a "B-type" segment (bridging polygons) carries f/2 at each end on the grain
///     owning that end point. Torques follow from the lever arms about the centroids.
///     The loaded grains are damped by −γb m v once each (translation only), γb =
///     SimulationParameters::wall_damping.
///
/// Membrane points are material points: grain index and body-frame position (a polygon
/// vertex, or a crossing of two boundaries attached to the grain the contour continues on),
/// so between detections they move with their grains. A frozen membrane keeps its point set
/// (used during envelope probes, MODEL.md §3).
///
/// Partial loading (biaxial test, MODEL.md §3/T4.2): segments whose two end points lie
/// within wall_tolerance of one of the unloaded_walls are not loaded (and, with
/// unload_between_wall_contacts, every segment between the outermost two points on such a
/// wall); the membrane then ends at the outermost grain vertices in contact with those
/// walls. **Choice:** the normal
/// vector of a loaded segment ending at such a wall contact is computed with that end
/// projected onto the wall plane, so that the sides span exactly the wall separation and the
/// lateral loads of the two sides balance (otherwise the different penetrations of the two
/// end vertices, ~10⁻⁶ m, leave a net lateral force that drives a rigid drift along the
/// frictionless walls); the load is applied at the material point.
///
/// Failure modes (MODEL.md §3) are reported as a status rather than thrown (checked at each
/// detection, the first one kept until clear_status()):
/// - detached: a grain carrying a membrane point at the previous detection is not in the
///   largest cluster of grains in contact (small θth lets the membrane into the fjords and
///   pulls boundary grains off; unloading concave boundary parts, e.g. switching an
///   equilibrated sample to θth = π, also lets rebounding grains escape);
/// - flipping: over the last flip_window detections the point set changed in at least
///   flip_fraction of the transitions and came back to an earlier configuration (θth near π:
///   the sample never settles). **Choice:** the set is compared by its polygon vertices
///   off the unloaded walls only (grain, vertex index): the crossings at the contacts, and
///   the nearly collinear vertices along a wall, come and go with the overlaps (~p ℓ / kn)
///   at every detection without changing the loaded membrane; vertices of touching grains
///   closer than 0.01 R̄ to each other count as one point;
/// - trace_failed / degenerate: the walk did not close, or < 3 points or no enclosed area.
/// **Choice:** K = 100 steps (10 ts) by default; membrane points move with their grains in
/// between, so K only bounds how long a new contact or a lost one goes unnoticed.

#include "force_field.h"
#include "types.h"

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

namespace dem
{
class Assembly;

/// Parameters of the floppy membrane (defaults: MODEL.md §4 table).
struct MembraneParameters
{
  double axial_stress       = 160e3;    ///< σ1ᶜ, compressive stress along axis 1 = y [Pa]
  double lateral_stress     = 160e3;    ///< σ2ᶜ, compressive stress along axis 2 = x [Pa]
  double threshold_angle    = M_PI / 4; ///< θth of the insertion rule, in (0, π] [rad]
  int    detection_interval = 100;      ///< K: steps between re-detections, ≥ 1
  /// Relative dilation of the polygons for the neighbour test and the contour walk, so that
  /// touching grains are neighbours, in [0, 10⁻³].
  double touch_tolerance = 1e-6;
  /// A boundary crossing closer than this fraction of the mean equal-area radius to its
  /// neighbour on the contour is dropped, in [0, 0.1] (near-degenerate crossings of
  /// touching grains would otherwise make the point set change at random).
  double merge_distance = 1e-3;
  /// Walls along which the membrane carries no load (e.g. the top and bottom walls of the
  /// biaxial test); empty: the membrane is loaded all around.
  std::vector<int> unloaded_walls;
  /// Along each unloaded wall, also leave the membrane unloaded between the outermost two
  /// points on that wall (where it dips into a notch between two wall contacts), so that
  /// it ends at the outermost wall contacts (MODEL.md §3: "the membrane's end points attach
  /// to the wall contacts"). The stretch kept loaded is the one, between two consecutive
  /// wall points along the membrane, that reaches farthest from the wall plane (the sides).
  /// The points on those free stretches only are not held by the membrane: their grains
  /// leaving the sample is not a detachment (a grain in a notch under a wall, left behind by
  /// the compression, floats until the wall or the sample meets it again) and their coming
  /// and going is not flipping. Needed where a
  /// jagged outline touches a wall at a few vertices (biaxial_sample.h); a flat outline
  /// along the wall is the same with or without it.
  bool unload_between_wall_contacts = false;
  /// A membrane point lies on a wall (is a wall contact) when it penetrates the wall or is
  /// at most this fraction of the mean equal-area grain radius outside its plane, in [0, 1].
  /// **Choice:** 10⁻⁶, so that only the vertices touching a wall end the side membrane
  /// (the perfect packing touches the walls exactly); a larger value drops the lateral load
  /// of nearly flat corner segments and leaves the sample a net lateral force.
  double wall_tolerance = 1e-6;
  /// Number of successive detections over which flipping is judged, in [3, 10⁴]. **Choice:**
  /// 50 (5000 steps at K = 100, 500 ts): contacts that open and close while a sample
  /// settles change the set a dozen times in its first ~20 detections without flipping.
  int flip_window = 50;
  /// Flipping: the point set changed in at least this fraction of the transitions of the
  /// window and an earlier configuration came back, in (0, 1].
  double flip_fraction = 0.5;

  /// Throws ParameterError naming the first parameter outside its range.
  void validate() const;
};

enum class MembraneStatus
{
  ok,
  trace_failed, ///< the contour walk did not close (degenerate geometry); previous set kept
  degenerate,   ///< fewer than three membrane points or a non-positive enclosed area
  detached,     ///< a grain that was on the membrane lost contact with the sample
  flipping      ///< the point set keeps changing between configurations
};

/// Name of a status ("ok", "trace_failed", …).
const char *to_string(MembraneStatus status);

/// A point of the traced contour: world position at detection and the grain it is attached
/// to. Crossings of two boundaries are attached to the grain the walk continues on.
struct ContourPoint
{
  Vec2 position   = Vec2::Zero(); ///< [m]
  int  grain      = 0;            ///< grain owning the point
  int  edge_grain = 0;            ///< grain whose edge leads from this point to the next one
  bool crossing   = false;        ///< boundary crossing (true) or polygon vertex (false)
  /// Identity independent of small motions: vertex index, or the two crossing edges.
  std::uint64_t key = 0;
};

/// A material point of the membrane.
struct MembranePoint
{
  int  grain = 0; ///< grain index
  Vec2 body =
      Vec2::Zero(); ///< position in the grain's body frame (relative to its centroid at φ = 0) [m]
  Vec2 position      = Vec2::Zero(); ///< world position at the last evaluation [m]
  int  contour_index = 0;            ///< index into the contour of the last detection
  int  wall          = -1;           ///< unloaded wall the point lies on at detection, or −1
};

/// Segment from point first to point second of the membrane (counter-clockwise).
struct MembraneSegment
{
  int  first = 0, second = 0;
  int  edge_grain = -1;   ///< A-type: grain whose edge it lies on; −1 for B-type
  bool loaded     = true; ///< false along an unloaded wall
  /// Unloaded wall on which the first / second end point lies (−1: none); the load of the
  /// segment is then computed with that end projected onto the wall plane.
  int first_wall = -1, second_wall = -1;
};

/// A force applied by the membrane (pressure load, damping excluded).
struct BoundaryForce
{
  int  grain = 0;
  Vec2 point = Vec2::Zero(); ///< point of application [m]
  Vec2 force = Vec2::Zero(); ///< [N/m]
};

class Membrane : public ForceField
{
public:
  /// Validates the parameters.
  explicit Membrane(const MembraneParameters &parameters = MembraneParameters());

  std::unique_ptr<ForceField> clone() const override;
  std::string                 name() const override { return "membrane"; }
  ForceFieldState             state() const override;
  void                        restore(const ForceFieldState &state) override;
  /// Re-detects when due (first call, every K steps unless frozen, or requested), then adds
  /// the membrane loads and the damping of the loaded grains at the predicted state.
  void add_forces(const Assembly &assembly, std::vector<double> &force) override;

  /// Traces the contour and rebuilds the point set now, from the assembly's current state
  /// (also when frozen). Updates status().
  void detect(const Assembly &assembly);
  /// The next add_forces re-detects (unless frozen).
  void request_detection() { detection_requested_ = true; }
  /// Keeps the current point set until unfreeze() (MODEL.md §3: envelope probes).
  void freeze() { frozen_ = true; }
  void unfreeze() { frozen_ = false; }
  bool frozen() const { return frozen_; }

  /// Sets the compressive applied stresses σ1ᶜ (axis 1 = y) and σ2ᶜ (axis 2 = x) [Pa].
  void set_stresses(double axial_stress, double lateral_stress);
  /// Replaces the parameters (validated); the point set is kept.
  void                      set_parameters(const MembraneParameters &parameters);
  const MembraneParameters &parameters() const { return param_; }

  /// First failure met since construction or clear_status() (ok if none), and its message.
  MembraneStatus     status() const { return status_; }
  const std::string &message() const { return message_; }
  void               clear_status();

  /// Membrane points in counter-clockwise order, positions at the last evaluation.
  const std::vector<MembranePoint>   &points() const { return points_; }
  const std::vector<MembraneSegment> &segments() const { return segments_; }
  /// The contour traced at the last detection, counter-clockwise.
  const std::vector<ContourPoint> &contour() const { return contour_; }
  /// Pressure loads of the last evaluation (MODEL.md §6 boundary form).
  const std::vector<BoundaryForce> &boundary_forces() const { return forces_; }
  /// Area enclosed by the membrane points at the last evaluation [m²].
  double enclosed_area() const;
  /// Boundary-form stress (1/V) Σ_b x_b ⊗ f_b of the membrane loads, V = enclosed_area()
  /// (MODEL.md §6) [Pa]; equals diag(−σ2ᶜ, −σ1ᶜ) in (x, y) for a membrane loaded all around.
  Mat2 boundary_stress() const;
  /// Σ_b (x_b − x_g) ⊗ f_b over the membrane loads, x_g the centroid of the loaded grain at
  /// the assembly's current state: the membrane's share of the branch-vector sum of
  /// thesis Eq. (5.9), to be added to the contacts' share [N m/m].
  Mat2 branch_vector_sum(const Assembly &assembly) const;
  /// Distinct grains carrying membrane loads, ascending.
  std::vector<int> loaded_grains() const;
  /// Number of detections so far.
  long n_detections() const { return n_detections_; }
  /// Number of detections that changed the set of polygon vertices on the membrane.
  long n_changes() const { return n_changes_; }

private:
  void raise(MembraneStatus status, const std::string &message);
  void update_positions(const Assembly &assembly);
  void build_segments(const Assembly &assembly);

  MembraneParameters           param_;
  std::vector<ContourPoint>    contour_;
  std::vector<MembranePoint>   points_;
  std::vector<MembraneSegment> segments_;
  std::vector<BoundaryForce>   forces_;
  std::vector<int>             previous_grains_;
  std::deque<std::uint64_t>    signatures_;
  MembraneStatus               status_ = MembraneStatus::ok;
  std::string                  message_;
  bool                         frozen_                = false;
  bool                         detection_requested_   = false;
  long                         steps_since_detection_ = 0;
  long                         n_detections_          = 0;
  long                         n_changes_             = 0;
};

/// Outer contour of the assembly at its current state (step (1) above), for analysis and
/// tests; empty when the walk fails.
std::vector<ContourPoint>
trace_contour(const Assembly &assembly, double touch_tolerance, double merge_distance = 1e-3);

/// Indices into `contour` of the membrane points for threshold θth (steps (2) and (3)).
std::vector<int> membrane_indices(const std::vector<ContourPoint> &contour, double threshold_angle);
} // namespace dem
