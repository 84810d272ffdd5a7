#include "load_stepper.h"

#include "material.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fem
{
LoadStepper::LoadStepper(const std::vector<unsigned int> &steps_per_stage) : steps_(steps_per_stage)
{
  dl_ = done() ? 1. : nominal();
}

double LoadStepper::nominal() const
{
  return 1. / std::max(1u, stage_ < steps_.size() ? steps_[stage_] : 1u);
}

void LoadStepper::next_stage()
{
  ++stage_;
  lambda_      = 0.;
  dl_          = nominal();
  successes_   = 0;
  cuts_        = 0;
  arc_length_  = 0.;
  stage_steps_ = 0;
}

double LoadStepper::target() const
{
  return std::min(1., lambda_ + dl_);
}

unsigned int LoadStepper::accept()
{
  return accept_at(target());
}

unsigned int LoadStepper::accept_at(const double lambda)
{
  lambda_ = std::min(1., lambda);
  ++step_;
  ++stage_steps_;
  const unsigned int cuts = cuts_;
  cuts_                   = 0;
  if (++successes_ >= 2)
    dl_ = std::min(nominal(), 2. * dl_);
  return cuts;
}

void LoadStepper::start_continuation(const double arc_length)
{
  if (!(arc_length > 0.) || !std::isfinite(arc_length))
    throw std::invalid_argument("continuation: the nominal arc length must be positive and "
                                "finite, got " +
                                std::to_string(arc_length));
  arc_length_ = arc_length;
  dl_         = nominal();
  successes_  = 0;
}

bool LoadStepper::cut(const double minimum_fraction)
{
  ++cuts_;
  successes_ = 0;
  dl_ *= 0.5;
  return dl_ >= minimum_fraction * nominal() * (1. - 1e-12);
}

void LoadStepper::save(std::string &out) const
{
  append_bytes(out, stage_);
  append_bytes(out, lambda_);
  append_bytes(out, dl_);
  append_bytes(out, successes_);
  append_bytes(out, cuts_);
  append_bytes(out, step_);
  append_bytes(out, arc_length_);
  append_bytes(out, stage_steps_);
}

void LoadStepper::load(const std::string &in, std::size_t &offset)
{
  read_bytes(in, offset, stage_);
  read_bytes(in, offset, lambda_);
  read_bytes(in, offset, dl_);
  read_bytes(in, offset, successes_);
  read_bytes(in, offset, cuts_);
  read_bytes(in, offset, step_);
  read_bytes(in, offset, arc_length_);
  read_bytes(in, offset, stage_steps_);
  if (!steps_.empty() && stage_ > steps_.size())
    throw std::runtime_error("load position: stage " + std::to_string(stage_) + " of a " +
                             std::to_string(steps_.size()) + "-stage programme");
  if (!(dl_ > 0.))
    dl_ = nominal();
}
} // namespace fem
