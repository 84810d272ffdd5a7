#pragma once
/// The verdicts of `rve reproduce` (TARGETS.md): every row of TARGETS.md judged from the
/// summary.json files of the experiments that measure it, under the pass rule (≥ 5 seeds,
/// mean ± standard error, INCONCLUSIVE when the error exceeds half the band's width), and
/// the report (report.md for people, summary.json for machines).
///
/// A row has one or more *items* (the separate conditions of its band column); the row is
/// MISS when any item misses, otherwise INCONCLUSIVE when any item is, otherwise PASS.
/// Every item is judged over per-seed values (one value per independent sample), so the
/// standard error is that of the seed mean. Conditions of a row that no number decides
/// ("stiffness falls continuously") are listed as notes, not judged.

#include "experiment.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace rve
{
/// One experiment run by `rve reproduce`: the `rve` command, its arguments and cost.
struct ReproduceStage
{
  std::string              name;           ///< directory name under the report directory
  std::string              command;        ///< `rve` subcommand
  std::vector<std::string> args;           ///< arguments (without --out)
  std::string              rows;           ///< TARGETS.md rows it measures, e.g. "B1 B2 B3"
  double                   cpu_s     = 0;  ///< CPU time of the stage (all threads, plot scripts)
  double                   wall_s    = 0;  ///< wall-clock time of the stage
  int                      exit_code = -1; ///< -1: not run
  nlohmann::json           summary;        ///< its summary.json (null when missing)
  /// Of a stage that has not finished but left checkpoints of a run in progress (a stage
  /// longer than a session, `rve cyclic`): what they hold, e.g. "1 of its runs finished, 2
  /// running (cycles done: 120, 110)"; empty otherwise.
  std::string progress;
};

/// One judged condition of a row.
struct ReproduceItem
{
  std::string name;      ///< what is judged, e.g. "E(0.16 MPa, q = 0) [MPa]"
  std::string band_text; ///< the band as written in the report
  MeanSe      value;     ///< mean ± standard error over seeds
  Band        band{0, 0};
  Verdict     verdict = Verdict::inconclusive;
  std::string note; ///< why it is inconclusive, what it is measured on, …
};

/// One TARGETS.md row.
struct ReproduceRow
{
  std::string                id;         ///< "V1", "B1", …
  std::string                experiment; ///< TARGETS.md "experiment" column (short)
  std::string                thesis;     ///< TARGETS.md "thesis result" column (short)
  std::string                stage;      ///< stage that measured it
  std::vector<ReproduceItem> items;
  std::vector<std::string>   notes;        ///< conditions not judged, choices, causes
  std::string                quasi_static; ///< the quasi-static check of its stage, as text
  Verdict                    verdict = Verdict::inconclusive;
  std::size_t                seeds   = 0; ///< smallest number of seeds of its items
  /// Our own variant of a thesis row (the periodic cell of the coupling), judged by the same
  /// bands but reported in its own table, never in place of the thesis's sample.
  bool variant = false;
};

/// What `rve reproduce` runs: the common options and the sizes of the cyclic and biaxial
/// stages.
struct ReproducePlan
{
  std::uint64_t seed    = 1;
  int           samples = 5;
  int           threads = 1;
  bool          plot    = true;
  bool          quick   = false; ///< the reduced run: small samples, few directions
  /// C1 (TARGETS.md): at least 600 cycles at t0/ts = 10⁴ (t0 = 0.25 s) on 3 samples.
  int    cyclic_cycles         = 600;
  double cyclic_t0             = 0.25; ///< [s]
  int    cyclic_samples        = 3;
  int    cyclic_control_cycles = 20;
  int    cyclic_prep_cycles    = 600; ///< wall-load cycles of the preparation (lab/README.md)
  int    biaxial_samples       = 6;
};

/// The stages of a full run (the sizes are the choices documented in lab/README.md) or of
/// the reduced run of `quick`.
std::vector<ReproduceStage> make_reproduce_stages(const ReproducePlan &plan);

/// Reads DIR/stage.json: cost and exit code of an earlier run of `st` with the same command
/// and arguments (thread count aside: the commands give bit-identical results for any).
/// Returns false when there is none or it differs.
bool load_finished_stage(const std::filesystem::path &dir, ReproduceStage &st);

/// Runs the stage's command with its arguments (and --out) and returns the exit code.
using StageRunner = std::function<int(const ReproduceStage &, const std::vector<std::string> &)>;

/// Runs `st` in DIR through `run` (progress and cost on stderr): its CPU and wall time, exit
/// code (1 for an exception) and summary.json; writes DIR/stage.json.
void run_reproduce_stage(const std::filesystem::path &dir,
                         ReproduceStage              &st,
                         const StageRunner           &run);

/// The row verdict from its items (MISS > INCONCLUSIVE > PASS; no items: INCONCLUSIVE).
Verdict combine_verdicts(const std::vector<ReproduceItem> &items);

/// Judges every TARGETS.md row (V1, B1–B5, E1–E5, C1) from the stages' summaries; a row
/// whose stage is missing or failed has no items and a note saying so.
std::vector<ReproduceRow> evaluate_rows(const std::map<std::string, ReproduceStage> &stages);

/// Writes `dir`/report.md (tables per row, the stages with their costs, the plots) and
/// `dir`/summary.json (`rows` with `id`, `verdict`, `seeds`, `items`; `stages` with
/// `command`, `args`, `cpu_s`, `wall_s`; `total_cpu_s`, `total_wall_s`).
void write_reproduce_report(const std::filesystem::path                 &dir,
                            const std::map<std::string, ReproduceStage> &stages,
                            const std::vector<ReproduceRow>             &rows,
                            const std::string                           &header_note);
} // namespace rve
