#include "sph/io/hdf5_file.hpp"

namespace sph {

namespace {

template <class T> hid_t h5_type();
template <> hid_t h5_type<double>() { return H5T_NATIVE_DOUBLE; }
template <> hid_t h5_type<float>() { return H5T_NATIVE_FLOAT; }
template <> hid_t h5_type<std::uint8_t>() { return H5T_NATIVE_UINT8; }
template <> hid_t h5_type<std::uint16_t>() { return H5T_NATIVE_UINT16; }
template <> hid_t h5_type<std::uint32_t>() { return H5T_NATIVE_UINT32; }
template <> hid_t h5_type<std::int64_t>() { return H5T_NATIVE_INT64; }

void check(herr_t status, const std::string& what) {
  if (status < 0) throw IoError("HDF5: " + what);
}

// What a stored value is, for messages: "a string", "a number", ...
std::string class_name(hid_t type) {
  switch (H5Tget_class(type)) {
    case H5T_INTEGER: return "an integer";
    case H5T_FLOAT: return "a number";
    case H5T_STRING: return "a string";
    case H5T_COMPOUND: return "a compound value";
    case H5T_ARRAY: return "an array type";
    default: return "a value of another type";
  }
}
bool numeric(hid_t type) { return H5Tget_class(type) == H5T_INTEGER || H5Tget_class(type) == H5T_FLOAT; }

}  // namespace

H5Group::~H5Group() {
  if (id_ >= 0 && H5Iget_type(id_) == H5I_GROUP) H5Gclose(id_);
}

H5File::~H5File() {
  if (id_ >= 0) H5Fclose(id_);
  id_ = -1;
}

H5File H5File::create(const std::string& path) {
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) throw IoError(path + ": cannot create HDF5 file");
  return H5File(id, path);
}

H5File H5File::open(const std::string& path) {
  hid_t id;
  H5E_BEGIN_TRY { id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT); } H5E_END_TRY;
  if (id < 0) throw IoError(path + ": cannot open HDF5 file (missing or not HDF5)");
  return H5File(id, path);
}

H5Group H5Group::group(const std::string& name) {
  const hid_t g = H5Gcreate2(id_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0) throw IoError(path_ + ": cannot create group " + name);
  return H5Group(g, path_ + "/" + name);
}

H5Group H5Group::open_group(const std::string& name) const {
  hid_t g;
  H5E_BEGIN_TRY { g = H5Gopen2(id_, name.c_str(), H5P_DEFAULT); } H5E_END_TRY;
  if (g < 0) throw IoError(path_ + ": no group " + name);
  return H5Group(g, path_ + "/" + name);
}

bool H5Group::has(const std::string& name) const { return H5Lexists(id_, name.c_str(), H5P_DEFAULT) > 0; }

template <class T>
void H5Group::write(const std::string& name, const std::vector<T>& data, std::size_t columns) {
  const hsize_t n = data.size();
  if (columns > 0 && n % columns != 0) throw IoError(path_ + ": " + name + " is not rows of " + std::to_string(columns));
  const hsize_t table[2] = {columns > 0 ? n / columns : 0, columns};
  const hid_t space = columns > 0 ? H5Screate_simple(2, table, nullptr) : H5Screate_simple(1, &n, nullptr);
  const hid_t set = H5Dcreate2(id_, name.c_str(), h5_type<T>(), space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (set < 0) { H5Sclose(space); throw IoError(path_ + ": cannot create dataset " + name); }
  const herr_t st = n ? H5Dwrite(set, h5_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) : 0;
  H5Dclose(set);
  H5Sclose(space);
  check(st, path_ + ": writing " + name);
}

template <class T>
std::vector<T> H5Group::read(const std::string& name) const {
  hid_t set;
  H5E_BEGIN_TRY { set = H5Dopen2(id_, name.c_str(), H5P_DEFAULT); } H5E_END_TRY;
  if (set < 0) throw IoError(path_ + ": no dataset " + name);
  // Errors are reported as one IoError, not as HDF5's error stack on stderr.
  const hid_t type = H5Dget_type(set);
  const bool is_number = type >= 0 && numeric(type);
  const std::string got = type >= 0 ? class_name(type) : "unreadable";
  if (type >= 0) H5Tclose(type);
  if (!is_number) {
    H5Dclose(set);
    throw IoError(path_ + ": dataset " + name + " holds " + got + ", expected numbers");
  }
  const hid_t space = H5Dget_space(set);
  const hssize_t n = space >= 0 ? H5Sget_simple_extent_npoints(space) : -1;
  if (n < 0) {
    if (space >= 0) H5Sclose(space);
    H5Dclose(set);
    throw IoError(path_ + ": dataset " + name + " cannot be read (damaged file?)");
  }
  std::vector<T> out(static_cast<std::size_t>(n));
  herr_t st = 0;
  if (n) H5E_BEGIN_TRY { st = H5Dread(set, h5_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()); } H5E_END_TRY;
  H5Sclose(space);
  H5Dclose(set);
  check(st, path_ + ": reading dataset " + name + " failed (damaged file?)");
  return out;
}

void H5Group::attr(const std::string& name, const std::string& value) {
  // Variable-length UTF-8: what h5py and other readers return as a text string.
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(id_, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
  const char* text = value.c_str();
  const herr_t st = H5Awrite(a, type, &text);
  H5Aclose(a); H5Sclose(space); H5Tclose(type);
  check(st, path_ + ": attribute " + name);
}

void H5Group::attr(const std::string& name, double value) { attr(name, std::vector<double>{value}); }

void H5Group::attr(const std::string& name, const std::vector<double>& value) {
  const hsize_t n = value.size();
  const hid_t space = n == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr);
  const hid_t a = H5Acreate2(id_, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
  const herr_t st = H5Awrite(a, H5T_NATIVE_DOUBLE, value.data());
  H5Aclose(a); H5Sclose(space);
  check(st, path_ + ": attribute " + name);
}

double H5Group::attr_double(const std::string& name) const {
  hid_t a;
  H5E_BEGIN_TRY { a = H5Aopen(id_, name.c_str(), H5P_DEFAULT); } H5E_END_TRY;
  if (a < 0) throw IoError(path_ + ": no attribute " + name);
  const hid_t type = H5Aget_type(a), space = H5Aget_space(a);
  const bool ok = type >= 0 && numeric(type) && space >= 0 && H5Sget_simple_extent_npoints(space) == 1;
  const std::string got = type >= 0 ? class_name(type) : "unreadable";
  if (type >= 0) H5Tclose(type);
  if (space >= 0) H5Sclose(space);
  if (!ok) {
    H5Aclose(a);
    throw IoError(path_ + ": attribute " + name + " is " + got + " (or several values), expected one number");
  }
  double v = 0;
  herr_t st = -1;
  H5E_BEGIN_TRY { st = H5Aread(a, H5T_NATIVE_DOUBLE, &v); } H5E_END_TRY;
  H5Aclose(a);
  check(st, path_ + ": attribute " + name + " cannot be read (damaged file?)");
  return v;
}

std::string H5Group::attr_string(const std::string& name) const {
  hid_t a;
  H5E_BEGIN_TRY { a = H5Aopen(id_, name.c_str(), H5P_DEFAULT); } H5E_END_TRY;
  if (a < 0) throw IoError(path_ + ": no attribute " + name);
  const hid_t type = H5Aget_type(a);
  if (type < 0 || H5Tget_class(type) != H5T_STRING) {
    const std::string got = type >= 0 ? class_name(type) : "unreadable";
    if (type >= 0) H5Tclose(type);
    H5Aclose(a);
    throw IoError(path_ + ": attribute " + name + " is " + got + ", expected a string");
  }
  std::string s;
  herr_t st = -1;
  H5E_BEGIN_TRY {
  if (H5Tget_class(type) == H5T_STRING && H5Tis_variable_str(type) > 0) {
    char* text = nullptr;
    st = H5Aread(a, type, &text);
    if (st >= 0 && text) s = text;
    H5free_memory(text);
  } else if (H5Tget_class(type) == H5T_STRING) {
    s.assign(H5Tget_size(type), '\0');
    st = H5Aread(a, type, s.data());
  }
  } H5E_END_TRY;
  H5Tclose(type); H5Aclose(a);
  check(st, path_ + ": attribute " + name + " cannot be read (damaged file?)");
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

template void H5Group::write(const std::string&, const std::vector<double>&, std::size_t);
template void H5Group::write(const std::string&, const std::vector<float>&, std::size_t);
template void H5Group::write(const std::string&, const std::vector<std::uint8_t>&, std::size_t);
template void H5Group::write(const std::string&, const std::vector<std::uint16_t>&, std::size_t);
template void H5Group::write(const std::string&, const std::vector<std::uint32_t>&, std::size_t);
template void H5Group::write(const std::string&, const std::vector<std::int64_t>&, std::size_t);
template std::vector<double> H5Group::read(const std::string&) const;
template std::vector<float> H5Group::read(const std::string&) const;
template std::vector<std::uint8_t> H5Group::read(const std::string&) const;
template std::vector<std::uint16_t> H5Group::read(const std::string&) const;
template std::vector<std::uint32_t> H5Group::read(const std::string&) const;
template std::vector<std::int64_t> H5Group::read(const std::string&) const;

}  // namespace sph
