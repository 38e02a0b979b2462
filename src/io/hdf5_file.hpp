// Small RAII helpers over the HDF5 C API. Every call is checked; a failure throws
// std::runtime_error naming the file and the operation. Nothing here knows about particles.
//
// Parallel I/O: files opened with a communicator use the MPI-IO driver; dataset writes and reads
// are collective (H5FD_MPIO_COLLECTIVE), so every rank of the communicator must call them, with
// its own row range (possibly empty).
#pragma once
#include <hdf5.h>
#include <mpi.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace caldera::h5 {

// Throws std::runtime_error("<file>: HDF5 <what> failed") when status < 0; returns status.
hid_t check(hid_t status, const std::string& file, const std::string& what);

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Id {
 public:
  using Closer = herr_t (*)(hid_t);
  Id() = default;
  Id(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Id() { reset(); }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  Id(Id&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = H5I_INVALID_HID; }
  Id& operator=(Id&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      closer_ = o.closer_;
      o.id_ = H5I_INVALID_HID;
    }
    return *this;
  }
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }  // NOLINT: passes straight into the C API
  bool valid() const { return id_ >= 0; }
  // Closes now and checks the result (a file's close is where buffered data reaches the disk).
  void close(const std::string& file, const std::string& what);
  void reset();  // closes, ignoring errors (destructor path)

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// Silences HDF5's automatic error-stack printing while alive: we check every call and throw
// our own message instead. Restores the previous handler on destruction.
class QuietErrors {
 public:
  QuietErrors();
  ~QuietErrors();
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// --- files -------------------------------------------------------------------------------------
// Collective over comm: creates (truncating) a file with the MPI-IO driver.
Id createFile(MPI_Comm comm, const std::string& path);
// Collective over comm: opens an existing file read-only with the MPI-IO driver.
Id openFile(MPI_Comm comm, const std::string& path);
// One process, no MPI-IO: opens read-only (tests, tools) or read-write.
Id openFileSerial(const std::string& path, bool writable = false);

Id createGroup(hid_t parent, const std::string& name, const std::string& file);
Id openGroup(hid_t parent, const std::string& name, const std::string& file);
Id openDataset(hid_t parent, const std::string& name, const std::string& file);
bool exists(hid_t parent, const std::string& name, const std::string& file);

// --- attributes (scalar; on a file, group or dataset) ------------------------------------------
void writeAttribute(hid_t obj, const std::string& name, double value, const std::string& file);
void writeAttribute(hid_t obj, const std::string& name, std::int64_t value, const std::string& file);
void writeAttribute(hid_t obj, const std::string& name, const std::string& value,
                    const std::string& file);
bool hasAttribute(hid_t obj, const std::string& name, const std::string& file);
double readDoubleAttribute(hid_t obj, const std::string& name, const std::string& file);
std::int64_t readIntAttribute(hid_t obj, const std::string& name, const std::string& file);
std::string readStringAttribute(hid_t obj, const std::string& name, const std::string& file);

// --- datasets ----------------------------------------------------------------------------------
// The dataset's shape (rank = size of the vector).
std::vector<hsize_t> shape(hid_t dataset, const std::string& file);

// Collective: creates dataset `name` of global shape `shape` (shape[0] = rows) in `parent`
// (contiguous layout, little-endian double or int64) and writes this rank's rows
// [first_row, first_row + rows) from `data` (row-major, rows * prod(shape[1:]) values).
// Returns the open dataset (for attributes).
Id writeRows(hid_t parent, const std::string& name, const std::vector<hsize_t>& shape,
               hsize_t first_row, hsize_t rows, const double* data, const std::string& file);
Id writeRows(hid_t parent, const std::string& name, const std::vector<hsize_t>& shape,
               hsize_t first_row, hsize_t rows, const std::int64_t* data, const std::string& file);
// Collective counterpart: reads rows [first_row, first_row + rows) of an open dataset.
void readRows(hid_t dataset, hsize_t first_row, hsize_t rows, double* data, const std::string& file);
void readRows(hid_t dataset, hsize_t first_row, hsize_t rows, std::int64_t* data,
              const std::string& file);
// Independent (non-collective) read of the whole dataset; for serial files.
std::vector<double> readAllDouble(hid_t dataset, const std::string& file);
std::vector<std::int64_t> readAllInt(hid_t dataset, const std::string& file);
// True when the dataset's stored type is an integer type.
bool isInteger(hid_t dataset, const std::string& file);

// --- collective error agreement ----------------------------------------------------------------
// core/collective.hpp's agreeOnFailure: runs body on every rank; if it throws on any rank, every
// rank throws the lowest failing rank's error (InputError and NumericalError keep their kind), so
// that a failure on one rank never leaves the others waiting in a collective call.
void agree(MPI_Comm comm, const std::function<void()>& body);

}  // namespace caldera::h5
