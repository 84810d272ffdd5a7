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
  /// Rejects the next step and halves Δλ; false when Δλ falls below `minimum_fraction` of
  /// the nominal step.
  bool cut(double minimum_fraction);

  /// Appends the position (stage, λ, Δλ, successes, cuts, step) to `out`.
  void save(std::string &out) const;
  /// Restores a position written by save() from `in` at `offset`, which is advanced; throws
  /// std::runtime_error when the bytes are too short or the stage does not exist (not
  /// checked by a stepper of no stages, which reads a checkpoint without its programme).
  void load(const std::string &in, std::size_t &offset);

private:
  double nominal() const;

  std::vector<unsigned int> steps_;
  unsigned int              stage_     = 0;
  double                    lambda_    = 0.;
  double                    dl_        = 0.; ///< Δλ of the next step
  unsigned int              successes_ = 0;  ///< accepted steps in a row
  unsigned int              cuts_      = 0;  ///< rejected attempts of the next step
  unsigned int              step_      = 0;
};
} // namespace fem
