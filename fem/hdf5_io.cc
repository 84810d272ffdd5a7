#include "hdf5_io.h"

#include "util/atomic_file.h"
#include "util/hash.h"
#include "util/hdf5.h"
#include "util/user_block.h"

#include <hdf5.h>

#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace fem
{
namespace
{
/// Version 2: the HDF5 file after a 512-byte user block whose header is checked before
/// HDF5 parses anything (util/user_block.h).
constexpr int                  format_version = 2;
const char *const              magic_name     = "fedem-checkpoint";
const util::user_block::Format checkpoint_format{
    magic_name,
    format_version,
    "an HDF5 file without the header of a checkpoint of format version 2 (an older "
    "checkpoint or not a checkpoint)",
    "not a fedem checkpoint (no header)"};
constexpr std::size_t user_block_size = util::user_block::size;

/// Writes the header into the user block of the closed HDF5 file `path`.
void stamp_user_block(const std::string &path)
{
  std::string bytes = util::read_file(path);
  util::user_block::stamp(checkpoint_format, bytes);
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(user_block_size));
  f.close();
  if (!f)
    throw std::runtime_error("cannot write the header of '" + path + "'");
}

using util::hdf5::check;
using util::hdf5::file_access;
using util::hdf5::Handle;
using util::hdf5::QuietErrors;

std::uint64_t file_hash(const BlobFile &f)
{
  std::uint64_t h = util::fnv1a64(f.header);
  for (const auto &[name, bytes] : f.blobs)
    {
      const std::uint64_t size = bytes.size();
      h                        = util::fnv1a64(h, name.data(), name.size());
      h = util::fnv1a64(h, reinterpret_cast<const char *>(&size), sizeof(size));
      h = util::fnv1a64(h, bytes.data(), bytes.size());
    }
  return h;
}

void write_bytes(hid_t where, const std::string &name, const std::string &bytes)
{
  const std::string padded = bytes + '\0';
  const hsize_t     n      = padded.size();
  util::hdf5::write_dataset(where, name, H5T_NATIVE_UINT8, 1, &n, padded.data());
}

std::string read_bytes_set(hid_t where, const std::string &name)
{
  Handle  set(H5Dopen2(where, name.c_str(), H5P_DEFAULT), H5Dclose, "no dataset " + name);
  Handle  space(H5Dget_space(set.get()), H5Sclose, "no dataspace of " + name);
  hsize_t n = 0;
  if (H5Sget_simple_extent_ndims(space.get()) != 1 ||
      H5Sget_simple_extent_dims(space.get(), &n, nullptr) < 0 || n < 1)
    throw std::runtime_error("dataset " + name + " has an unexpected shape");
  // a damaged header may declare any size: never allocate more than the file can hold
  hsize_t file_size = 0;
  {
    Handle file(H5Iget_file_id(where), H5Fclose, "no file of dataset " + name);
    check(H5Fget_filesize(file.get(), &file_size), "cannot get the size of the file");
  }
  const hsize_t stored = H5Dget_storage_size(set.get());
  if (n > stored || n > file_size)
    throw std::runtime_error("dataset " + name + " declares " + std::to_string(n) +
                             " bytes, more than the file stores (" + std::to_string(stored) +
                             " of " + std::to_string(file_size) + " bytes): damaged");
  std::string bytes(n, '\0');
  check(H5Dread(set.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()),
        "cannot read dataset " + name);
  bytes.pop_back();
  return bytes;
}

template <typename T>
void write_attribute(hid_t where, const char *name, hid_t type, const T &value)
{
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "cannot create a dataspace");
  Handle a(H5Acreate2(where, name, type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose,
           std::string("cannot create attribute ") + name);
  check(H5Awrite(a.get(), type, &value), std::string("cannot write attribute ") + name);
}

template <typename T> T read_attribute(hid_t where, const char *name, hid_t type)
{
  Handle a(H5Aopen(where, name, H5P_DEFAULT), H5Aclose, std::string("no attribute ") + name);
  T      value{};
  check(H5Aread(a.get(), type, &value), std::string("cannot read attribute ") + name);
  return value;
}

} // namespace

const std::string &BlobFile::blob(const std::string &name) const
{
  for (const auto &b : blobs)
    if (b.first == name)
      return b.second;
  throw std::runtime_error("checkpoint has no blob '" + name + "'");
}

void write_blob_file(const std::string &path, const BlobFile &f)
{
  QuietErrors quiet;
  try
    {
      util::replace_file_atomically(path, [&f](const std::string &tmp) {
        {
          Handle fapl = file_access();
          Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose, "cannot create a property list");
          check(H5Pset_userblock(fcpl.get(), user_block_size), "cannot reserve the user block");
          Handle      file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()),
                      H5Fclose,
                      "cannot create '" + tmp + "'");
          const char *magic = magic_name;
          Handle      str(H5Tcopy(H5T_C_S1), H5Tclose, "cannot create a string type");
          check(H5Tset_size(str.get(), std::string(magic).size() + 1), "string type");
          Handle space(H5Screate(H5S_SCALAR), H5Sclose, "cannot create a dataspace");
          Handle a(
              H5Acreate2(file.get(), "magic", str.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
              H5Aclose,
              "cannot create attribute magic");
          check(H5Awrite(a.get(), str.get(), magic), "cannot write attribute magic");
          write_attribute(file.get(), "format_version", H5T_NATIVE_INT, format_version);
          const unsigned long long hash = file_hash(f);
          write_attribute(file.get(), "fnv1a64", H5T_NATIVE_ULLONG, hash);
          write_bytes(file.get(), "header", f.header);
          Handle      group(H5Gcreate2(file.get(), "blobs", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                       H5Gclose,
                       "cannot create group blobs");
          std::string order;
          for (const auto &[name, bytes] : f.blobs)
            {
              write_bytes(group.get(), name, bytes);
              order += name + '\n';
            }
          write_bytes(group.get(), ".order", order);
          check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "cannot flush '" + tmp + "'");
        }
        stamp_user_block(tmp); // the file closed: its bytes are final
      });
    }
  catch (const std::exception &e)
    {
      throw std::runtime_error(std::string("checkpoint: ") + e.what());
    }
}

BlobFile read_blob_file(const std::string &path)
{
  QuietErrors quiet;
  try
    {
      if (::access(path.c_str(), R_OK) != 0)
        throw std::runtime_error("the file does not exist or is not readable");
      util::user_block::check(checkpoint_format, util::read_file(path));
      Handle fapl = file_access();
      Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()),
                  H5Fclose,
                  "cannot open it as HDF5 (truncated or damaged?)");
      {
        Handle      a(H5Aopen(file.get(), "magic", H5P_DEFAULT),
                 H5Aclose,
                 "not a fedem checkpoint (no magic attribute)");
        Handle      type(H5Aget_type(a.get()), H5Tclose, "cannot read attribute magic");
        std::string magic(H5Tget_size(type.get()), '\0');
        check(H5Aread(a.get(), type.get(), magic.data()), "cannot read attribute magic");
        if (std::string(magic.c_str()) != magic_name)
          throw std::runtime_error("not a fedem checkpoint (magic '" + std::string(magic.c_str()) +
                                   "')");
      }
      const int version = read_attribute<int>(file.get(), "format_version", H5T_NATIVE_INT);
      if (version != format_version)
        throw std::runtime_error("format version " + std::to_string(version) + ", expected " +
                                 std::to_string(format_version));
      const auto hash =
          read_attribute<unsigned long long>(file.get(), "fnv1a64", H5T_NATIVE_ULLONG);
      BlobFile f;
      f.header = read_bytes_set(file.get(), "header");
      Handle group(H5Gopen2(file.get(), "blobs", H5P_DEFAULT), H5Gclose, "no group blobs");
      const std::string order = read_bytes_set(group.get(), ".order");
      std::size_t       begin = 0;
      for (std::size_t end; (end = order.find('\n', begin)) != std::string::npos; begin = end + 1)
        {
          const std::string name = order.substr(begin, end - begin);
          f.blobs.emplace_back(name, read_bytes_set(group.get(), name));
        }
      if (file_hash(f) != hash)
        throw std::runtime_error("damaged: the content does not match its hash");
      return f;
    }
  catch (const std::exception &e)
    {
      throw std::runtime_error("checkpoint '" + path + "' refused: " + e.what());
    }
}

namespace
{
std::vector<double> read_doubles(hid_t where, const std::string &name, const hsize_t columns)
{
  Handle    set(H5Dopen2(where, name.c_str(), H5P_DEFAULT), H5Dclose, "no dataset " + name);
  Handle    space(H5Dget_space(set.get()), H5Sclose, "no dataspace of " + name);
  hsize_t   dims[2] = {0, 0};
  const int rank    = H5Sget_simple_extent_ndims(space.get());
  if (rank != (columns > 1 ? 2 : 1) || H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0 ||
      (columns > 1 && dims[1] != columns))
    throw std::runtime_error("dataset " + name + " has an unexpected shape");
  std::vector<double> v(dims[0] * columns);
  check(H5Dread(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
        "cannot read dataset " + name);
  return v;
}
} // namespace

void append_point_output(const std::string              &path,
                         const std::string              &group_name,
                         const double                    time,
                         const std::vector<double>      &coordinates,
                         const std::vector<std::string> &names,
                         const std::vector<double>      &values)
{
  QuietErrors quiet;
  try
    {
      Handle fapl  = file_access();
      bool   fresh = !std::filesystem::exists(path);
      if (!fresh)
        {
          // a file of another mesh (a run with other cells in the same output directory) is
          // replaced: its groups would be read with this run's points' coordinates
          Handle old(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose, "cannot open it");
          fresh = H5Lexists(old.get(), "coordinates", H5P_DEFAULT) <= 0 ||
                  read_doubles(old.get(), "coordinates", 2) != coordinates;
        }
      Handle file(fresh ? H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get())
                        : H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl.get()),
                  H5Fclose,
                  "cannot open or create it");
      const hsize_t n = coordinates.size() / 2;
      auto          write =
          [](hid_t where, const std::string &name, const double *data, hsize_t rows, hsize_t cols) {
            const hsize_t dims[2] = {rows, cols};
            util::hdf5::write_dataset(where, name, H5T_NATIVE_DOUBLE, cols > 1 ? 2 : 1, dims, data);
          };
      if (fresh)
        write(file.get(), "coordinates", coordinates.data(), n, 2);
      // a run restarted from a checkpoint rewrites the output steps after it
      if (H5Lexists(file.get(), group_name.c_str(), H5P_DEFAULT) > 0)
        check(H5Ldelete(file.get(), group_name.c_str(), H5P_DEFAULT),
              "cannot replace group " + group_name);
      Handle group(
          H5Gcreate2(file.get(), group_name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
          H5Gclose,
          "cannot create group " + group_name);
      write_attribute(group.get(), "time", H5T_NATIVE_DOUBLE, time);
      for (std::size_t k = 0; k < names.size(); ++k)
        write(group.get(), names[k], values.data() + k * n, n, 1);
    }
  catch (const std::exception &e)
    {
      throw std::runtime_error("per-point output '" + path + "': " + e.what());
    }
}

std::vector<std::string> point_output_groups(const std::string &path)
{
  QuietErrors quiet;
  try
    {
      Handle fapl = file_access();
      Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose, "cannot open it");
      H5G_info_t info;
      check(H5Gget_info(file.get(), &info), "cannot list it");
      std::vector<std::string> groups;
      for (hsize_t i = 0; i < info.nlinks; ++i)
        {
          const ssize_t n = H5Lget_name_by_idx(
              file.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
          if (n < 0)
            throw std::runtime_error("cannot read a link name");
          std::string name(static_cast<std::size_t>(n) + 1, '\0');
          H5Lget_name_by_idx(file.get(),
                             ".",
                             H5_INDEX_NAME,
                             H5_ITER_INC,
                             i,
                             name.data(),
                             name.size(),
                             H5P_DEFAULT);
          name.resize(static_cast<std::size_t>(n));
          if (name != "coordinates")
            groups.push_back(name);
        }
      std::sort(groups.begin(), groups.end());
      return groups;
    }
  catch (const std::exception &e)
    {
      throw std::runtime_error("per-point output '" + path + "': " + e.what());
    }
}

PointOutputStep
read_point_output(const std::string &path, const std::string &group, const std::string &name)
{
  QuietErrors quiet;
  try
    {
      Handle fapl = file_access();
      Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose, "cannot open it");
      PointOutputStep out;
      out.group       = group;
      out.coordinates = read_doubles(file.get(), "coordinates", 2);
      Handle g(H5Gopen2(file.get(), group.c_str(), H5P_DEFAULT), H5Gclose, "no group " + group);
      out.time   = read_attribute<double>(g.get(), "time", H5T_NATIVE_DOUBLE);
      out.values = read_doubles(g.get(), name, 1);
      if (2 * out.values.size() != out.coordinates.size())
        throw std::runtime_error("group " + group + ": " + std::to_string(out.values.size()) +
                                 " values of " + name + " for " +
                                 std::to_string(out.coordinates.size() / 2) + " points");
      return out;
    }
  catch (const std::exception &e)
    {
      throw std::runtime_error("per-point output '" + path + "': " + e.what());
    }
}
} // namespace fem
