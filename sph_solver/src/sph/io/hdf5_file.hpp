#pragma once
// A thin RAII wrapper over the HDF5 C API: files, groups, 1-D and 2-D datasets and attributes.
#include <hdf5.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace sph {

struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class H5Group {
 public:
  H5Group(hid_t id, std::string path) : id_(id), path_(std::move(path)) {}
  H5Group(const H5Group&) = delete;
  H5Group(H5Group&& o) noexcept : id_(o.id_), path_(std::move(o.path_)) { o.id_ = -1; }
  ~H5Group();

  H5Group group(const std::string& name);       // create
  H5Group open_group(const std::string& name) const;
  bool has(const std::string& name) const;

  // columns > 0: a 2-D dataset of rows of that many values (data row by row); read() returns any dataset flat.
  template <class T> void write(const std::string& name, const std::vector<T>& data, std::size_t columns = 0);
  template <class T> std::vector<T> read(const std::string& name) const;
  void attr(const std::string& name, const std::string& value);
  void attr(const std::string& name, double value);
  void attr(const std::string& name, const std::vector<double>& value);
  double attr_double(const std::string& name) const;
  std::string attr_string(const std::string& name) const;
  hid_t id() const { return id_; }

 protected:
  hid_t id_;
  std::string path_;
};

class H5File : public H5Group {
 public:
  static H5File create(const std::string& path);
  static H5File open(const std::string& path);
  H5File(H5File&&) noexcept = default;
  ~H5File();

 private:
  H5File(hid_t id, std::string path) : H5Group(id, std::move(path)) {}
};

}  // namespace sph
