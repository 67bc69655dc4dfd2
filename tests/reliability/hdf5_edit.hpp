#pragma once
// Direct edits of HDF5 files with the C API, for building the bad-input corpus in the tests: replace a
// dataset by one of another type or shape, delete objects and attributes, rewrite values in place, and
// read datasets back as doubles. Test support only: failures throw std::runtime_error.

#include <hdf5.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace declash::reliability {

// Owns an hid_t and closes it with the given function.
class H5Id {
 public:
  H5Id(hid_t id, herr_t (*close)(hid_t), const std::string& what) : id_(id), close_(close) {
    if (id_ < 0) throw std::runtime_error("HDF5 call failed: " + what);
  }
  ~H5Id() {
    if (id_ >= 0) close_(id_);
  }
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  hid_t get() const { return id_; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

inline void h5_ok(herr_t status, const std::string& what) {
  if (status < 0) throw std::runtime_error("HDF5 call failed: " + what);
}

// An HDF5 file opened for editing (read-write), or read-only with writable = false.
class H5Edit {
 public:
  explicit H5Edit(const std::string& path, bool writable = true)
      : file_(H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "open " + path) {}

  hid_t file() const { return file_.get(); }

  bool exists(const std::string& name) const { return H5Lexists(file_.get(), name.c_str(), H5P_DEFAULT) > 0; }

  void remove(const std::string& name) { h5_ok(H5Ldelete(file_.get(), name.c_str(), H5P_DEFAULT), "delete " + name); }

  // dims of a dataset
  std::vector<hsize_t> dims(const std::string& name) const {
    const H5Id dataset(H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT), H5Dclose, "open " + name);
    const H5Id space(H5Dget_space(dataset.get()), H5Sclose, "space " + name);
    std::vector<hsize_t> d(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space.get())));
    if (!d.empty()) H5Sget_simple_extent_dims(space.get(), d.data(), nullptr);
    return d;
  }

  // every element as double, row-major
  std::vector<double> read_doubles(const std::string& name) const {
    const H5Id dataset(H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT), H5Dclose, "open " + name);
    std::size_t n = 1;
    for (const hsize_t d : dims(name)) n *= static_cast<std::size_t>(d);
    std::vector<double> values(n);
    if (n > 0)
      h5_ok(H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "read " + name);
    return values;
  }

  // every element as float32 bytes (the raw file values converted to native float, exact for float32 files)
  std::vector<float> read_floats(const std::string& name) const {
    const H5Id dataset(H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT), H5Dclose, "open " + name);
    std::size_t n = 1;
    for (const hsize_t d : dims(name)) n *= static_cast<std::size_t>(d);
    std::vector<float> values(n);
    if (n > 0)
      h5_ok(H5Dread(dataset.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "read " + name);
    return values;
  }

  // overwrites every element of an existing dataset (same shape) from native values
  void write_doubles(const std::string& name, const std::vector<double>& values) {
    const H5Id dataset(H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT), H5Dclose, "open " + name);
    h5_ok(H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "write " + name);
  }
  void write_floats(const std::string& name, const std::vector<float>& values) {
    const H5Id dataset(H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT), H5Dclose, "open " + name);
    h5_ok(H5Dwrite(dataset.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "write " + name);
  }

  // deletes name (if present) and creates it anew with file type `type`, shape dims, from native doubles
  // (values.size() must equal the element count; converted to the file type by HDF5)
  void replace_numeric(const std::string& name, hid_t type, const std::vector<hsize_t>& shape,
                       const std::vector<double>& values) {
    if (exists(name)) remove(name);
    const H5Id space(H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr), H5Sclose, "space");
    const H5Id dataset(H5Dcreate2(file_.get(), name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                       H5Dclose, "create " + name);
    if (!values.empty())
      h5_ok(H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "write " + name);
  }

  // deletes name (if present) and creates it with file type `type` and shape dims but writes nothing:
  // a header that claims an extent (10^12 clips) without the bytes behind it. Chunked (chunk_rows rows
  // along dims[0], deflated when gzip), so that libhdf5 allocates nothing for the claim either.
  void replace_unwritten(const std::string& name, hid_t type, const std::vector<hsize_t>& shape,
                         hsize_t chunk_rows = 1, bool gzip = false) {
    if (exists(name)) remove(name);
    const H5Id space(H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr), H5Sclose, "space");
    const H5Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "dcpl");
    std::vector<hsize_t> chunk = shape;
    chunk[0] = chunk_rows;
    h5_ok(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), "chunk " + name);
    if (gzip) h5_ok(H5Pset_deflate(dcpl.get(), 6), "deflate " + name);
    const H5Id dataset(H5Dcreate2(file_.get(), name.c_str(), type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                       H5Dclose, "create " + name);
  }

  // deletes name (if present) and creates it as a 1-D variable-length UTF-8 string dataset
  void replace_strings(const std::string& name, const std::vector<std::string>& values) {
    if (exists(name)) remove(name);
    const H5Id type(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
    h5_ok(H5Tset_size(type.get(), H5T_VARIABLE), "set size");
    h5_ok(H5Tset_cset(type.get(), H5T_CSET_UTF8), "set cset");
    const hsize_t n = values.size();
    const H5Id space(H5Screate_simple(1, &n, nullptr), H5Sclose, "space");
    const H5Id dataset(H5Dcreate2(file_.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT,
                                  H5P_DEFAULT),
                       H5Dclose, "create " + name);
    std::vector<const char*> pointers;
    for (const std::string& v : values) pointers.push_back(v.c_str());
    if (n > 0) h5_ok(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()), "write " + name);
  }

  // a group at name (no-op when it exists)
  void make_group(const std::string& name) {
    if (exists(name)) return;
    const H5Id group(H5Gcreate2(file_.get(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                     "group " + name);
  }

  void remove_root_attribute(const std::string& name) {
    h5_ok(H5Adelete(file_.get(), name.c_str()), "delete attribute " + name);
  }

  // replaces a root attribute by a scalar variable-length UTF-8 string
  void set_root_string(const std::string& name, const std::string& value) {
    if (H5Aexists(file_.get(), name.c_str()) > 0) remove_root_attribute(name);
    const H5Id type(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
    h5_ok(H5Tset_size(type.get(), H5T_VARIABLE), "set size");
    h5_ok(H5Tset_cset(type.get(), H5T_CSET_UTF8), "set cset");
    const H5Id space(H5Screate(H5S_SCALAR), H5Sclose, "scalar space");
    const H5Id attribute(H5Acreate2(file_.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                         H5Aclose, "create attribute " + name);
    const char* text = value.c_str();
    h5_ok(H5Awrite(attribute.get(), type.get(), &text), "write attribute " + name);
  }

  // replaces a root attribute by a scalar of file type `type` holding value
  void set_root_number(const std::string& name, hid_t type, double value) {
    if (H5Aexists(file_.get(), name.c_str()) > 0) remove_root_attribute(name);
    const H5Id space(H5Screate(H5S_SCALAR), H5Sclose, "scalar space");
    const H5Id attribute(H5Acreate2(file_.get(), name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                         "create attribute " + name);
    h5_ok(H5Awrite(attribute.get(), H5T_NATIVE_DOUBLE, &value), "write attribute " + name);
  }

 private:
  H5Id file_;
};

}  // namespace declash::reliability
