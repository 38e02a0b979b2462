#include "io/hdf5_file.hpp"

#include "core/collective.hpp"

#include "core/error.hpp"

#include <climits>
#include <numeric>
#include <stdexcept>

namespace caldera::h5 {

namespace {

// The first description on HDF5's error stack walked from where the error began ("File too
// large", an MPI error string): it says why, where the outer entries only say what.
std::string innermostError() {
  std::string detail;
  const herr_t walked = H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* e, void* out) -> herr_t {
        if (n == 0 && e->desc) *static_cast<std::string*>(out) = e->desc;
        return 0;
      },
      &detail);
  return walked < 0 ? std::string() : detail;  // the message then says what failed, not why
}

}  // namespace

hid_t check(hid_t status, const std::string& file, const std::string& what) {
  if (status < 0) {
    const std::string why = innermostError();
    throw std::runtime_error(file + ": HDF5 " + what + " failed" + (why.empty() ? "" : " (" + why + ")"));
  }
  return status;
}

void Id::close(const std::string& file, const std::string& what) {
  if (id_ < 0) return;
  const hid_t id = id_;
  id_ = H5I_INVALID_HID;
  check(closer_(id), file, "close of " + what);
}

void Id::reset() {
  if (id_ >= 0 && closer_) closer_(id_);
  id_ = H5I_INVALID_HID;
}

QuietErrors::QuietErrors() {
  check(H5Eget_auto2(H5E_DEFAULT, &func_, &data_), "HDF5", "H5Eget_auto2");
  check(H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr), "HDF5", "H5Eset_auto2");
}
QuietErrors::~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

namespace {

Id plist(hid_t cls, const std::string& file) {
  return Id(check(H5Pcreate(cls), file, "H5Pcreate"), H5Pclose);
}

Id mpioAccess(MPI_Comm comm, const std::string& file) {
  Id fapl = plist(H5P_FILE_ACCESS, file);
  check(H5Pset_fapl_mpio(fapl, comm, MPI_INFO_NULL), file, "H5Pset_fapl_mpio");
  // Metadata reads and writes collective too: one rank reads, the others receive.
  check(H5Pset_all_coll_metadata_ops(fapl, true), file, "H5Pset_all_coll_metadata_ops");
  check(H5Pset_coll_metadata_write(fapl, true), file, "H5Pset_coll_metadata_write");
  return fapl;
}

Id collectiveTransfer(const std::string& file) {
  Id dxpl = plist(H5P_DATASET_XFER, file);
  check(H5Pset_dxpl_mpio(dxpl, H5FD_MPIO_COLLECTIVE), file, "H5Pset_dxpl_mpio");
  return dxpl;
}

hsize_t rowSize(const std::vector<hsize_t>& shape) {
  hsize_t n = 1;
  for (std::size_t i = 1; i < shape.size(); ++i) n *= shape[i];
  return n;
}

template <class T>
Id writeRowsT(hid_t parent, const std::string& name, const std::vector<hsize_t>& shape,
                hsize_t first_row, hsize_t rows, const T* data, hid_t file_type, hid_t mem_type,
                const std::string& file) {
  const std::string what = "dataset " + name;
  if (shape.empty()) throw std::runtime_error(file + ": " + what + " has no shape");
  const int rank = static_cast<int>(shape.size());
  Id filespace(check(H5Screate_simple(rank, shape.data(), nullptr), file, "H5Screate_simple " + what),
               H5Sclose);
  // Contiguous (no chunking: every rank writes one contiguous row range, nothing is compressed or
  // extended), and no fill values: parallel HDF5 allocates the space when the dataset is created,
  // and a fill there would write the whole dataset a second time.
  Id dcpl = plist(H5P_DATASET_CREATE, file);
  check(H5Pset_layout(dcpl, H5D_CONTIGUOUS), file, "H5Pset_layout " + what);
  check(H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER), file, "H5Pset_fill_time " + what);
  Id dset(check(H5Dcreate2(parent, name.c_str(), file_type, filespace, H5P_DEFAULT, dcpl, H5P_DEFAULT),
                file, "H5Dcreate2 " + what),
          H5Dclose);
  std::vector<hsize_t> start(rank, 0), count(shape);
  start[0] = first_row;
  count[0] = rows;
  const hsize_t mem_n = rows * rowSize(shape);
  Id memspace(check(H5Screate_simple(1, &mem_n, nullptr), file, "H5Screate_simple " + what),
              H5Sclose);
  if (rows == 0) {
    check(H5Sselect_none(filespace), file, "H5Sselect_none " + what);
    check(H5Sselect_none(memspace), file, "H5Sselect_none " + what);
  } else {
    if (first_row + rows > shape[0])
      throw std::runtime_error(file + ": " + what + ": rows beyond the dataset");
    check(H5Sselect_hyperslab(filespace, H5S_SELECT_SET, start.data(), nullptr, count.data(),
                              nullptr),
          file, "H5Sselect_hyperslab " + what);
  }
  Id dxpl = collectiveTransfer(file);
  check(H5Dwrite(dset, mem_type, memspace, filespace, dxpl, data), file, "H5Dwrite " + what);
  return dset;
}

template <class T>
void readRowsT(hid_t dset, hsize_t first_row, hsize_t rows, T* data, hid_t mem_type,
               const std::string& file) {
  const std::vector<hsize_t> sh = shape(dset, file);
  if (sh.empty() || first_row + rows > sh[0])
    throw std::runtime_error(file + ": dataset read beyond its rows");
  Id filespace(check(H5Dget_space(dset), file, "H5Dget_space"), H5Sclose);
  std::vector<hsize_t> start(sh.size(), 0), count(sh);
  start[0] = first_row;
  count[0] = rows;
  const hsize_t mem_n = rows * rowSize(sh);
  Id memspace(check(H5Screate_simple(1, &mem_n, nullptr), file, "H5Screate_simple"), H5Sclose);
  if (rows == 0) {
    check(H5Sselect_none(filespace), file, "H5Sselect_none");
    check(H5Sselect_none(memspace), file, "H5Sselect_none");
  } else {
    check(H5Sselect_hyperslab(filespace, H5S_SELECT_SET, start.data(), nullptr, count.data(),
                              nullptr),
          file, "H5Sselect_hyperslab");
  }
  Id dxpl = collectiveTransfer(file);
  check(H5Dread(dset, mem_type, memspace, filespace, dxpl, data), file, "H5Dread");
}

template <class T>
std::vector<T> readAllT(hid_t dset, hid_t mem_type, const std::string& file) {
  const std::vector<hsize_t> sh = shape(dset, file);
  hsize_t n = 1;
  for (hsize_t d : sh) n *= d;
  std::vector<T> out(n);
  if (n > 0) check(H5Dread(dset, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), file, "H5Dread");
  return out;
}

Id openAttribute(hid_t obj, const std::string& name, const std::string& file) {
  return Id(check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), file, "H5Aopen attribute " + name),
            H5Aclose);
}

template <class T>
void writeScalarAttribute(hid_t obj, const std::string& name, const T& value, hid_t file_type,
                          hid_t mem_type, const std::string& file) {
  Id space(check(H5Screate(H5S_SCALAR), file, "H5Screate"), H5Sclose);
  Id attr(check(H5Acreate2(obj, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT), file,
                "H5Acreate2 attribute " + name),
          H5Aclose);
  check(H5Awrite(attr, mem_type, &value), file, "H5Awrite attribute " + name);
  attr.close(file, "attribute " + name);
}

}  // namespace

Id createFile(MPI_Comm comm, const std::string& path) {
  Id fapl = mpioAccess(comm, path);
  return Id(check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), path, "H5Fcreate"),
            H5Fclose);
}

Id openFile(MPI_Comm comm, const std::string& path) {
  Id fapl = mpioAccess(comm, path);
  return Id(check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl), path, "H5Fopen"), H5Fclose);
}

Id openFileSerial(const std::string& path, bool writable) {
  return Id(check(H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, H5P_DEFAULT),
                  path, "H5Fopen"),
            H5Fclose);
}

Id createGroup(hid_t parent, const std::string& name, const std::string& file) {
  return Id(check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), file,
                  "H5Gcreate2 group " + name),
            H5Gclose);
}

Id openGroup(hid_t parent, const std::string& name, const std::string& file) {
  return Id(check(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), file, "H5Gopen2 group " + name),
            H5Gclose);
}

Id openDataset(hid_t parent, const std::string& name, const std::string& file) {
  return Id(check(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), file, "H5Dopen2 dataset " + name),
            H5Dclose);
}

bool exists(hid_t parent, const std::string& name, const std::string& file) {
  return check(H5Lexists(parent, name.c_str(), H5P_DEFAULT), file, "H5Lexists " + name) > 0;
}

void writeAttribute(hid_t obj, const std::string& name, double value, const std::string& file) {
  writeScalarAttribute(obj, name, value, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, file);
}

void writeAttribute(hid_t obj, const std::string& name, std::int64_t value,
                    const std::string& file) {
  writeScalarAttribute(obj, name, value, H5T_STD_I64LE, H5T_NATIVE_INT64, file);
}

void writeAttribute(hid_t obj, const std::string& name, const std::string& value,
                    const std::string& file) {
  // Variable-length UTF-8: h5py reads it as str, h5dump prints it plainly.
  Id type(check(H5Tcopy(H5T_C_S1), file, "H5Tcopy"), H5Tclose);
  check(H5Tset_size(type, H5T_VARIABLE), file, "H5Tset_size");
  check(H5Tset_cset(type, H5T_CSET_UTF8), file, "H5Tset_cset");
  Id space(check(H5Screate(H5S_SCALAR), file, "H5Screate"), H5Sclose);
  Id attr(check(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), file,
                "H5Acreate2 attribute " + name),
          H5Aclose);
  const char* s = value.c_str();
  check(H5Awrite(attr, type, &s), file, "H5Awrite attribute " + name);
  attr.close(file, "attribute " + name);
}

bool hasAttribute(hid_t obj, const std::string& name, const std::string& file) {
  return check(H5Aexists(obj, name.c_str()), file, "H5Aexists " + name) > 0;
}

double readDoubleAttribute(hid_t obj, const std::string& name, const std::string& file) {
  Id attr = openAttribute(obj, name, file);
  double v = 0;
  check(H5Aread(attr, H5T_NATIVE_DOUBLE, &v), file, "H5Aread attribute " + name);
  return v;
}

std::int64_t readIntAttribute(hid_t obj, const std::string& name, const std::string& file) {
  Id attr = openAttribute(obj, name, file);
  Id type(check(H5Aget_type(attr), file, "H5Aget_type " + name), H5Tclose);
  if (H5Tget_class(type) != H5T_INTEGER)
    throw std::runtime_error(file + ": attribute " + name + " is not an integer");
  std::int64_t v = 0;
  check(H5Aread(attr, H5T_NATIVE_INT64, &v), file, "H5Aread attribute " + name);
  return v;
}

std::string readStringAttribute(hid_t obj, const std::string& name, const std::string& file) {
  Id attr = openAttribute(obj, name, file);
  Id type(check(H5Aget_type(attr), file, "H5Aget_type " + name), H5Tclose);
  if (H5Tget_class(type) != H5T_STRING)
    throw std::runtime_error(file + ": attribute " + name + " is not a string");
  if (H5Tis_variable_str(type) > 0) {
    Id memtype(check(H5Tcopy(H5T_C_S1), file, "H5Tcopy"), H5Tclose);
    check(H5Tset_size(memtype, H5T_VARIABLE), file, "H5Tset_size");
    check(H5Tset_cset(memtype, H5Tget_cset(type)), file, "H5Tset_cset");
    char* s = nullptr;
    check(H5Aread(attr, memtype, &s), file, "H5Aread attribute " + name);
    std::string out = s ? s : "";
    H5free_memory(s);
    return out;
  }
  const std::size_t n = H5Tget_size(type);
  if (n == 0) throw std::runtime_error(file + ": attribute " + name + " has size 0");
  Id memtype(check(H5Tcopy(H5T_C_S1), file, "H5Tcopy"), H5Tclose);
  check(H5Tset_size(memtype, n + 1), file, "H5Tset_size");
  check(H5Tset_strpad(memtype, H5T_STR_NULLTERM), file, "H5Tset_strpad");
  check(H5Tset_cset(memtype, H5Tget_cset(type)), file, "H5Tset_cset");
  std::string buf(n + 1, '\0');
  check(H5Aread(attr, memtype, buf.data()), file, "H5Aread attribute " + name);
  buf.resize(buf.find('\0') == std::string::npos ? buf.size() : buf.find('\0'));
  return buf;
}

std::vector<hsize_t> shape(hid_t dataset, const std::string& file) {
  Id space(check(H5Dget_space(dataset), file, "H5Dget_space"), H5Sclose);
  const int rank = check(H5Sget_simple_extent_ndims(space), file, "H5Sget_simple_extent_ndims");
  std::vector<hsize_t> dims(rank);
  if (rank > 0)
    check(H5Sget_simple_extent_dims(space, dims.data(), nullptr), file, "H5Sget_simple_extent_dims");
  return dims;
}

Id writeRows(hid_t parent, const std::string& name, const std::vector<hsize_t>& shape,
               hsize_t first_row, hsize_t rows, const double* data, const std::string& file) {
  return writeRowsT(parent, name, shape, first_row, rows, data, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, file);
}

Id writeRows(hid_t parent, const std::string& name, const std::vector<hsize_t>& shape,
               hsize_t first_row, hsize_t rows, const std::int64_t* data, const std::string& file) {
  return writeRowsT(parent, name, shape, first_row, rows, data, H5T_STD_I64LE, H5T_NATIVE_INT64, file);
}

void readRows(hid_t dataset, hsize_t first_row, hsize_t rows, double* data, const std::string& file) {
  readRowsT(dataset, first_row, rows, data, H5T_NATIVE_DOUBLE, file);
}

void readRows(hid_t dataset, hsize_t first_row, hsize_t rows, std::int64_t* data,
              const std::string& file) {
  readRowsT(dataset, first_row, rows, data, H5T_NATIVE_INT64, file);
}

std::vector<double> readAllDouble(hid_t dataset, const std::string& file) {
  return readAllT<double>(dataset, H5T_NATIVE_DOUBLE, file);
}

std::vector<std::int64_t> readAllInt(hid_t dataset, const std::string& file) {
  return readAllT<std::int64_t>(dataset, H5T_NATIVE_INT64, file);
}

bool isInteger(hid_t dataset, const std::string& file) {
  Id type(check(H5Dget_type(dataset), file, "H5Dget_type"), H5Tclose);
  return H5Tget_class(type) == H5T_INTEGER;
}

void agree(MPI_Comm comm, const std::function<void()>& body) { agreeOnFailure(comm, body); }

}  // namespace caldera::h5
