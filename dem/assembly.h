#pragma once
/// A 2D assembly of rigid convex polygons with walls and an optional periodic cell,
/// advanced in time by one of the integrators of integrator.h (MODEL.md §1–§4).

#include "contact_law.h"
#include "force_field.h"
#include "integrator.h"
#include "neighbor_search.h"
#include "polygon_intersection.h"
#include "util/assert.h"
#include "wall.h"

#include <memory>
#include <string>
#include <vector>

namespace dem
{
/// Model parameters of Table 3.1 of the thesis (MODEL.md §4 defaults).
struct SimulationParameters
{
  ContactParameters contact;
  double            wall_stiffness = 160e6;  ///< kn of vertex–wall contacts [N/m²]
  double            wall_damping   = 4e1;    ///< γb [1/s]
  double            density        = 1e3;    ///< ρ [kg/m³]
  double            time_step      = 2.5e-6; ///< dt [s]
  std::string       integrator     = "gear"; ///< gear (c0 = 3/16), gear-3/20, verlet
  /// Overlap of two grains (MODEL.md §2): "sutherland-hodgman" (intersect_convex, the
  /// thesis experiments' clip) or "walk" (intersect_convex_walk: the same overlap within
  /// 1e-12, ≈ 0.7 of the time; the coupling's update protocol). The last bits differ, so a
  /// run's trajectory depends on the choice.
  std::string clip = "sutherland-hodgman";
  /// Verlet-list skin as a fraction of the mean equal-area radius.
  double skin_fraction = 0.2;
  /// Blow-up guard: a step fails when an overlap area exceeds this fraction of the smaller
  /// grain's area, or a wall penetration exceeds it times the grain's equal-area radius.
  double max_overlap_fraction = 0.2;

  void validate() const;
};

/// Rigid convex polygon: its shape in the body frame and its mass properties.
struct Grain
{
  std::vector<Vec2> shape;            ///< vertices relative to the centroid at φ = 0, ccw [m]
  double            area         = 0; ///< [m²]
  double            mass         = 0; ///< ρ A [kg/m]
  double            inertia      = 0; ///< ρ ∫|x − c|² dA [kg m]
  double            radius       = 0; ///< equal-area radius R [m]
  double            circumradius = 0; ///< largest vertex distance from the centroid [m]
};

/// An active grain–grain contact: key, history and the results of the last step.
struct Contact
{
  CandidatePair  key; ///< grains i < j and the periodic image of j
  ContactHistory history;
  Vec2           point          = Vec2::Zero(); ///< centroid of the overlap polygon [m]
  Vec2           normal         = Vec2::Zero(); ///< n from i to j
  Vec2           force          = Vec2::Zero(); ///< force on i [N/m]
  Vec2           branch         = Vec2::Zero(); ///< x_j + H k − x_i [m]
  Vec2           contact_line   = Vec2::Zero(); ///< C of MODEL.md §2 [m]
  Vec2           chord_midpoint = Vec2::Zero(); ///< (C1 + C2)/2 of the first chord [m]
  double         area           = 0;            ///< overlap area [m²]
  double         normal_elastic = 0;            ///< kn A / Lc [N/m]
  double         slip           = 0;            ///< slipped tangential displacement this step [m]
  bool           sliding        = false;
  int            n_crossings    = 0;
};

/// A vertex–wall contact of the last step.
struct WallContact
{
  int  grain = 0, wall = 0;
  Vec2 point = Vec2::Zero(); ///< penetrating vertex [m]
  Vec2 force = Vec2::Zero(); ///< force on the grain [N/m]
};

enum class StepStatus
{
  ok,
  non_finite,       ///< a position, velocity or force became NaN or infinite
  excessive_overlap ///< an overlap beyond SimulationParameters::max_overlap_fraction
};

/// Outcome of a step or a run: status, the step number at which it was detected, a message.
struct StepResult
{
  StepStatus  status = StepStatus::ok;
  long        step   = 0;
  std::string message;
  bool        ok() const { return status == StepStatus::ok; }
};

/// Everything an Assembly holds except its force fields, as plain data: what a state file
/// stores (state_io.h) and what restarts continue from bit-identically. Arrays per grain
/// DOF hold x, y, φ of each grain; per wall one value.
struct AssemblyState
{
  SimulationParameters       parameters;
  std::vector<Grain>         grains;
  std::vector<Wall>          walls;
  MotionState                grain_motion;   ///< 3 DOFs per grain
  MotionState                wall_motion;    ///< 1 DOF per wall
  std::vector<double>        external_force; ///< constant external forces of the grain DOFs
  std::vector<double>        grain_force;    ///< generalised forces at the last evaluation
  std::vector<double>        wall_force;     ///< net force on each wall DOF at the last step [N/m]
  std::vector<double>        wall_load;      ///< normal load of the grains on each wall [N/m]
  std::vector<double>        accumulated_slip; ///< ξ per grain [m]
  std::vector<Contact>       contacts;         ///< sorted by key, without duplicates
  std::vector<WallContact>   wall_contacts;
  std::vector<CandidatePair> neighbor_candidates;      ///< Verlet list
  std::vector<Vec2>          neighbor_build_positions; ///< grain positions at its build [m]
  Mat2                       neighbor_build_cell    = Mat2::Identity(); ///< cell at its build
  double                     neighbor_skin          = 0;                ///< [m]
  bool                       neighbors_valid        = false;
  bool                       periodic               = false;
  Mat2                       cell                   = Mat2::Identity(); ///< H [m]
  Mat2                       cell_velocity_gradient = Mat2::Zero();     ///< L [1/s]
  double                     time                   = 0;                ///< [s]
  long                       step_count             = 0;
};

class Assembly
{
public:
  explicit Assembly(const SimulationParameters &param = SimulationParameters());
  /// An assembly in `state`, without force fields (add them with add_force_field). Throws
  /// std::invalid_argument naming the first array whose size or contents do not fit the
  /// grains and walls of the state.
  explicit Assembly(const AssemblyState &state);
  Assembly(const Assembly &other);
  Assembly &operator=(const Assembly &other);

  /// Adds a grain from its vertices in world coordinates (convex, counter-clockwise); the
  /// centroid becomes its position and φ = 0. Returns its index.
  int add_grain(const std::vector<Vec2> &world_vertices);
  /// Adds a wall and returns its index.
  int add_wall(const Wall &wall);
  /// Makes the assembly periodic with cell matrix H (columns = cell vectors) and origin 0;
  /// grain positions are wrapped into the cell.
  void set_periodic_cell(const Mat2 &cell);

  /// Fixes (kinematic, keeps its velocity) or frees the three DOFs of a grain.
  void set_grain_fixed(int grain, bool fixed);
  void set_grain_velocity(int grain, const Vec2 &v, double omega);
  /// Constant external force and torque on a grain, added every step [N/m], [N].
  void set_external_force(int grain, const Vec2 &force, double torque);
  /// Adds a force field evaluated every step; returns its index. The assembly owns it.
  int               add_force_field(std::unique_ptr<ForceField> field);
  int               n_force_fields() const { return static_cast<int>(fields_.size()); }
  ForceField       &force_field(int k) { return *fields_.at(k); }
  const ForceField &force_field(int k) const { return *fields_.at(k); }
  void              remove_force_fields() { fields_.clear(); }

  /// Periodic cell deformation (MODEL.md §3): velocity gradient L of the homogeneous field,
  /// Ḣ = L H. Grain velocities are absolute; a contact across the boundary sees the image
  /// of j shifted by H k and moving with L H k. Zero by default (rigid cell).
  void        set_cell_velocity_gradient(const Mat2 &l) { cell_velocity_gradient_ = l; }
  const Mat2 &cell_velocity_gradient() const { return cell_velocity_gradient_; }
  /// Replaces the cell matrix (e.g. by a cell controller); grains are not moved.
  void set_cell(const Mat2 &cell);

  /// One time step: predict, forces at the predicted state, correct. Never leaves NaNs in
  /// the state silently: a failure is reported and the state is that of the failed step.
  StepResult step();
  /// Runs n steps, stopping at the first failure.
  StepResult run(long n_steps);

  // --- state access -------------------------------------------------------------
  int          n_grains() const { return static_cast<int>(grains_.size()); }
  const Grain &grain(int i) const { return grains_[i]; }
  Vec2         position(int i) const { return Vec2(motion_.d[0][3 * i], motion_.d[0][3 * i + 1]); }
  double       orientation(int i) const { return motion_.d[0][3 * i + 2]; }
  Vec2         velocity(int i) const { return Vec2(motion_.d[1][3 * i], motion_.d[1][3 * i + 1]); }
  double       angular_velocity(int i) const { return motion_.d[1][3 * i + 2]; }
  /// World vertices of grain i at the current state.
  std::vector<Vec2> vertices(int i) const;
  /// World vertices of grain i as computed at the last force evaluation (predicted state):
  /// pointer to n_vertices(i) points.
  const Vec2 *predicted_vertices(int i) const
  {
    FEDEM_ASSERT(i >= 0 && i < n_grains(), "grain index in range");
    return &world_vertices_[vertex_offset_[i]];
  }
  int n_vertices(int i) const { return vertex_offset_[i + 1] - vertex_offset_[i]; }
  /// Net force and torque on grain i at the last force evaluation (predicted state).
  Vec2   net_force(int i) const { return Vec2(force_[3 * i], force_[3 * i + 1]); }
  double net_torque(int i) const { return force_[3 * i + 2]; }

  const std::vector<Contact>     &contacts() const { return contacts_; }
  const std::vector<WallContact> &wall_contacts() const { return wall_contacts_; }
  int                             n_walls() const { return static_cast<int>(walls_.size()); }
  const Wall                     &wall(int w) const { return walls_[w]; }
  Wall                           &wall(int w) { return walls_[w]; }
  double                          wall_position(int w) const { return wall_motion_.d[0][w]; }
  double                          wall_velocity(int w) const { return wall_motion_.d[1][w]; }
  /// Normal force of the grains on wall w at the last step (along its normal) [N/m].
  double wall_load(int w) const { return wall_load_[w]; }

  bool                        periodic() const { return periodic_; }
  const Mat2                 &cell() const { return cell_; }
  double                      time() const { return time_; }
  long                        step_count() const { return step_count_; }
  const SimulationParameters &parameters() const { return param_; }
  /// Changes parameters (e.g. μ for preparation); validated.
  void set_parameters(const SimulationParameters &param);
  /// Per-grain accumulated plastic slip ξ (MODEL.md §2, thesis Eq. (4.3)) [m].
  const std::vector<double> &accumulated_slip() const { return slip_; }
  void                       reset_accumulated_slip();

  /// Kinetic energy of translation and rotation [J/m].
  double kinetic_energy() const;
  /// Kinetic energy of the fluctuations: Σ ½ m |v − v̄ − L (x − x̄)|² + ½ I (ω − ω_L)² with
  /// v̄, x̄ the mass-weighted means and ω_L = (L21 − L12)/2 [J/m] (a uniform translation of a
  /// periodic assembly and its homogeneous deformation are not fluctuations). With
  /// contacting_only, grains without a grain–grain contact (rattlers in free flight, which
  /// no damping slows down) are left out of the sum.
  double fluctuation_kinetic_energy(bool contacting_only = false) const;

  /// Copy of the complete state without the force fields (see AssemblyState).
  AssemblyState state() const;
  /// Forces the Verlet list to be rebuilt at the next step (e.g. after grains were moved).
  void invalidate_neighbors() { neighbors_valid_ = false; }

  // Raw motion state for integrator tests and wall drivers.
  MotionState       &grain_motion() { return motion_; }
  const MotionState &grain_motion() const { return motion_; }
  MotionState       &wall_motion() { return wall_motion_; }
  const MotionState &wall_motion() const { return wall_motion_; }
  const Integrator  &integrator() const { return *integrator_; }
  /// Generalised forces of the grain DOFs at the last force evaluation [N/m, N].
  const std::vector<double> &grain_forces() const { return force_; }

  /// Threads of the grain–grain contact loop (default 1). Results are bit-identical for
  /// any count: contacts are evaluated independently, then summed per grain in key order.
  void set_threads(int n_threads);
  int  threads() const { return threads_; }

private:
  void compute_forces(StepResult &result);
  /// Narrow phase and contact law of candidate pair `cand` at the predicted state; `old` is
  /// its history (null for a new contact). Appends the contact to out and returns true when
  /// the grains overlap. `separating` is the pair's separating-edge cache (temporal
  /// coherence, polygon_intersection.h: tested before the clip, set when the clip finds no
  /// overlap); it changes no result. Reads the assembly only otherwise (safe to call from
  /// several threads, each on its own pairs).
  bool evaluate_pair(const CandidatePair  &cand,
                     const ContactHistory *old,
                     std::vector<Contact> &out,
                     std::int8_t          &separating) const;
  /// Evaluates candidates_[begin, end) into out (cleared), in order.
  void evaluate_candidates(std::size_t begin, std::size_t end, std::vector<Contact> &out) const;
  void update_world_vertices();
  void update_neighbors();
  void wrap_into_cell();
  void check_finite(StepResult &result) const;
  Vec2 image_shift(const CandidatePair &p) const;
  /// Adds a grain whose shape and mass properties are taken as given, at rest at the origin.
  int add_raw_grain(const Grain &grain);

  SimulationParameters        param_;
  bool                        walk_clip_ = false; ///< param_.clip == "walk"
  std::unique_ptr<Integrator> integrator_;
  std::vector<Grain>          grains_;
  std::vector<Wall>           walls_;
  MotionState                 motion_;      ///< 3 DOFs per grain: x, y, φ
  MotionState                 wall_motion_; ///< 1 DOF per wall
  std::vector<double>         force_;       ///< generalised forces of the grain DOFs
  std::vector<double>         external_;    ///< constant external forces of the grain DOFs
  std::vector<double>         wall_force_;
  std::vector<double>         wall_load_;
  std::vector<double>         slip_;

  std::vector<Contact>       contacts_; ///< active contacts, sorted by key
  std::vector<WallContact>   wall_contacts_;
  std::vector<CandidatePair> candidates_;
  /// Per candidate: last separating edge of its grains (separating_edge()), a cache that
  /// changes no result; reset when the candidates are rebuilt.
  mutable std::vector<std::int8_t> separating_;
  std::vector<Vec2>                built_positions_;
  bool                             neighbors_valid_ = false;
  double                           skin_            = 0;

  std::vector<int>     vertex_offset_; ///< into world_vertices_, size n_grains + 1
  std::vector<Vec2>    world_vertices_;
  std::vector<Vec2>    box_lo_, box_hi_; ///< axis-aligned box of each grain's world vertices
  std::vector<Contact> contact_buffer_;  ///< reused storage of the next step's contacts
  /// Per-thread contacts of threads 1 … threads_ − 1 (thread 0 writes contact_buffer_).
  std::vector<std::vector<Contact>> thread_contacts_;
  int                               threads_ = 1;
  std::vector<double>               neighbor_radius_;   ///< circumradii for the search
  std::vector<int>                  wrap_mx_, wrap_my_; ///< image shifts of wrap_into_cell
  NeighborSearchWorkspace           neighbor_work_;

  std::vector<std::unique_ptr<ForceField>> fields_;

  bool   periodic_               = false;
  Mat2   cell_                   = Mat2::Identity();
  Mat2   cell_velocity_gradient_ = Mat2::Zero();
  Mat2   built_cell_             = Mat2::Identity(); ///< cell at the last neighbour build
  double time_                   = 0;
  long   step_count_             = 0;
};
} // namespace dem
