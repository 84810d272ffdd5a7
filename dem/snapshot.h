#pragma once
/// Snapshots of an assembly for inspection and plotting: CSV tables of the grains and
/// contacts, and an SVG picture with grains coloured by a per-grain scalar, walls and
/// force chains. Coordinates are those of the code (y up, MODEL.md §0); the SVG flips y.
/// Numbers in the CSVs are written in the shortest round-trip form (JsonWriter), so the
/// output is deterministic and locale independent.

#include "assembly.h"

#include <string>
#include <vector>

namespace dem
{
/// Per-grain scalar that colours the grains of an SVG snapshot.
enum class SnapshotField
{
  pressure, ///< p = −tr(σ_g)/2 of the per-grain stress (compression positive) [Pa]
  slip      ///< accumulated plastic slip ξ (MODEL.md §2, thesis Eq. (4.3)) [m]
};

/// Drawing options of write_snapshot_svg.
struct SvgOptions
{
  SnapshotField field = SnapshotField::pressure;
  /// Colour range of the field; with range_min ≥ range_max the range of the grains is used.
  double range_min = 0;
  double range_max = 0;
  double width_px  = 800; ///< width of the drawing area [px]; the height follows the aspect
  /// Force chains: contacts with |f| > force_threshold × mean |f| are drawn as the polyline
  /// centroid i → contact point → centroid j (grain–grain contacts only).
  double force_threshold = 1.0;
  /// Line width of a chain segment of force mean |f| [px]; it scales as |f| / mean |f|.
  double      force_width_px    = 1.5;
  bool        draw_force_chains = true;
  bool        draw_walls        = true;
  std::string title; ///< optional caption above the drawing
};

/// Names of the files written by write_snapshot_csv.
struct SnapshotFiles
{
  std::string grains;   ///< one row per grain vertex
  std::string contacts; ///< one row per grain–grain and per vertex–wall contact
};

/// Writes two CSV tables of the current state. If `dir_or_prefix` names an existing
/// directory or ends with '/', the files are DIR/grains.csv and DIR/contacts.csv;
/// otherwise PREFIX_grains.csv and PREFIX_contacts.csv. Each starts with one '#' line
/// (time, units, signs).
///  - grains: grain, vertex, x, y [m] (world vertices), cx, cy (centroid) [m],
///    slip ξ [m], pressure p = −(σ_xx + σ_yy)/2 of grain_stresses() [Pa, compression
///    positive];
///  - contacts: kind ("grain" or "wall"), i (grain), j (grain, or wall index for wall
///    contacts), x, y (point of application: overlap centroid, or penetrating vertex) [m],
///    nx, ny (n from i to j; for walls the outward wall normal), fx, fy (force on i)
///    [N/m], fn = −f·n (≥ 0 in compression), ft = f·t with t = (−ny, nx) [N/m],
///    sliding (0/1; always 0 for frictionless walls).
/// Throws std::runtime_error when a file cannot be written.
SnapshotFiles write_snapshot_csv(const Assembly &assembly, const std::string &dir_or_prefix);

/// Writes an SVG picture of the current state to `path`: grains filled by
/// options.field with a colour bar, walls as thick lines, force chains with widths
/// ∝ |f| / mean |f| (sliding contacts in red, sticking ones in black, a dot at the
/// contact point). Periodic images of j are drawn at x_i + branch. Throws
/// std::runtime_error when the file cannot be written.
void write_snapshot_svg(const Assembly    &assembly,
                        const std::string &path,
                        const SvgOptions  &options);

/// Per-grain pressure p = −tr(σ_g)/2 of grain_stresses() [Pa, compression positive].
std::vector<double> grain_pressures(const Assembly &assembly);
} // namespace dem
