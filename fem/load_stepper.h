#pragma once
/// Adaptive load stepping over the stages of a load programme (fem/README.md).

#include <cstddef>
#include <string>
#include <vector>

namespace fem
{
/**
 * Position of a run in its load programme and the size of its next load step. Each stage
 * runs its load factor λ from 0 to 1 in steps of nominal size 1/n_steps; a rejected step
 * halves the step size (a cut), and after two accepted steps in a row it doubles again, up
 * to the nominal size. Its state is saved in checkpoints, so that a restarted run takes the
 * same steps.
 *
 * Continuation (fem/README.md, "Continuation past the peak"): once start_continuation() is
 * called in a stage, its steps are arc-length steps. Their size is the arc length
 * nominal_arc_length() × step_fraction() (cut and regrown as Δλ is), λ is whatever the step
 * reached (accept_at(), possibly smaller than before), and the stage ends when λ reaches 1.
 */
class LoadStepper
{
public:
  /// Steps of each stage (0 counts as 1); starts at the beginning of stage 0.
  explicit LoadStepper(const std::vector<unsigned int> &steps_per_stage);

  /// Whether every stage is done.
  bool done() const { return stage_ >= steps_.size(); }
  /// Whether the current stage has load left (λ < 1).
  bool in_stage() const { return lambda_ < 1. - 1e-12; }
  /// Moves to the start of the next stage (nominal step, no cuts).
  void next_stage();

  unsigned int stage() const { return stage_; }
  /// λ of the current stage reached by the accepted steps [-].
  double lambda() const { return lambda_; }
  /// λ at the end of the next step: min(1, λ + Δλ) [-].
  double target() const;
  /// Δλ / nominal Δλ of the next step [-].
  double step_fraction() const { return dl_ / nominal(); }
  /// Accepted steps since the start of the run (restarts included).
  unsigned int step() const { return step_; }
  /// Whether the last accepted step ended the last stage.
  bool finished_programme() const { return stage_ + 1 >= steps_.size() && !in_stage(); }

  /// Accepts the step to target(); returns the cuts it took.
  unsigned int accept();
  /// Accepts a continuation step that ended at λ = `lambda` (clamped to at most 1); returns
  /// the cuts it took.
  unsigned int accept_at(double lambda);

  /// Whether the steps of the current stage are arc-length steps.
  bool continuation() const { return arc_length_ > 0.; }
  /// Makes the rest of the current stage arc-length steps of nominal arc length `arc_length`
  /// (> 0; the solver's measure, fem/README.md), starting from the nominal step size.
  void start_continuation(double arc_length);
  /// The arc length of the next step: nominal arc length × step_fraction() (0 without
  /// continuation).
  double arc_length() const { return arc_length_ * step_fraction(); }
  /// The nominal arc length given to start_continuation() (0 without continuation).
  double nominal_arc_length() const { return arc_length_; }
  /// Accepted steps of the current stage.
  unsigned int stage_steps() const { return stage_steps_; }
  /// Rejects the next step and halves Δλ; false when Δλ falls below `minimum_fraction` of
  /// the nominal step.
  bool cut(double minimum_fraction);

  /// Appends the position (stage, λ, Δλ, successes, cuts, step, nominal arc length, steps
  /// of the stage) to `out`.
  void save(std::string &out) const;
  /// Restores a position written by save() from `in` at `offset`, which is advanced; throws
  /// std::runtime_error when the bytes are too short or the stage does not exist (not
  /// checked by a stepper of no stages, which reads a checkpoint without its programme).
  void load(const std::string &in, std::size_t &offset);

private:
  double nominal() const;

  std::vector<unsigned int> steps_;
  unsigned int              stage_       = 0;
  double                    lambda_      = 0.;
  double                    dl_          = 0.; ///< Δλ of the next step
  unsigned int              successes_   = 0;  ///< accepted steps in a row
  unsigned int              cuts_        = 0;  ///< rejected attempts of the next step
  unsigned int              step_        = 0;
  double                    arc_length_  = 0.; ///< nominal arc length; 0: no continuation
  unsigned int              stage_steps_ = 0;  ///< accepted steps of the current stage
};
} // namespace fem
