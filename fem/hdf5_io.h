#pragma once
/// HDF5 files of the solver: checkpoints (named byte blobs with a header, written
/// atomically and hashed) and the per-quadrature-point output series.

#include <string>
#include <utility>
#include <vector>

namespace fem
{
/// Named byte blobs of one checkpoint; `header` is plain text ("key value" lines).
struct BlobFile
{
  std::string                                      header;
  std::vector<std::pair<std::string, std::string>> blobs; ///< (name, bytes), in file order

  /// The bytes of blob `name`; throws std::runtime_error when absent.
  const std::string &blob(const std::string &name) const;
};

/**
 * Writes `file` to `path` atomically: the data go to `path + ".tmp"`, which is flushed to
 * disk and renamed to `path`. Layout (format version 2): a 512-byte user block holding the
 * text "fedem-checkpoint\nformat_version 2\nsize N\nfnv1a64 H\n" (N the file's size, H the
 * FNV-1a hash of the bytes after the block; read_blob_file checks it before HDF5 opens the
 * file), then the HDF5 file: root attributes magic =
 * "fedem-checkpoint", format_version = 2, fnv1a64 (FNV-1a hash of the header and of every
 * blob's name, size and bytes, in order); dataset /header (uint8, the text); group /blobs
 * with one uint8 dataset per blob (name = blob name, a trailing zero byte so that empty
 * blobs have a dataset) and attribute order (the names joined by '\n'). HDF5 file locking
 * is off (STACK.md). Throws std::runtime_error naming the file when it cannot be written.
 */
void write_blob_file(const std::string &path, const BlobFile &file);

/// Reads a file written by write_blob_file. Throws std::runtime_error naming the file and the
/// problem when it is missing, not a checkpoint, of another format version, or damaged (size
/// or hash of the user block, unreadable by HDF5, hash of the contents).
BlobFile read_blob_file(const std::string &path);

/// Appends group `group` to the HDF5 file `path` (created if missing, with the dataset
/// /coordinates, n × 2 [m], on creation): one double dataset of length n per name, and the
/// attribute time; an existing group of that name is replaced (restarts). A file whose
/// /coordinates are not `coordinates` (another mesh's) is replaced by a new one. Throws
/// std::runtime_error naming the file.
void append_point_output(const std::string              &path,
                         const std::string              &group,
                         double                          time,
                         const std::vector<double>      &coordinates,
                         const std::vector<std::string> &names,
                         const std::vector<double>      &values);

/// One output step of a file written by append_point_output().
struct PointOutputStep
{
  std::string         group;       ///< its group name ("output_NNNN")
  double              time = 0.;   ///< its attribute time
  std::vector<double> coordinates; ///< x0, y0, x1, y1, ... [m]
  std::vector<double> values;      ///< the dataset `name`, one value per point
};

/// The names of the groups of a file written by append_point_output(), sorted (output steps
/// in order). Throws std::runtime_error naming the file.
std::vector<std::string> point_output_groups(const std::string &path);

/// The coordinates and the dataset `name` of group `group` of a file written by
/// append_point_output(). Throws std::runtime_error naming the file, group or dataset.
PointOutputStep
read_point_output(const std::string &path, const std::string &group, const std::string &name);
} // namespace fem
