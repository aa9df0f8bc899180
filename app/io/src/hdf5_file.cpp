#include "hdf5_file.hpp"

#include <algorithm>

namespace vbc::app::h5 {

namespace fs = std::filesystem;

namespace {

hid_t check(hid_t id, const std::string& what) {
  if (id < 0) throw H5Error(what);
  return id;
}

void check_status(herr_t status, const std::string& what) {
  if (status < 0) throw H5Error(what);
}

Handle space(const std::vector<hsize_t>& dims) {
  return {check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), "cannot make a dataspace"),
          H5Sclose};
}

// The selection of rows [row, row + rows) in `dataset`'s file space, and the memory space of
// that many rows.
struct RowSelection {
  Handle file_space, mem_space;
};

RowSelection select_rows(hid_t dataset, hsize_t row, hsize_t rows) {
  const std::string where = path_of(dataset);
  Handle file_space(check(H5Dget_space(dataset), "'" + where + "': no dataspace"), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(file_space);
  if (rank < 1) throw H5Error("'" + where + "' is not an array");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(file_space, dims.data(), nullptr);
  if (row + rows > dims[0]) {
    throw H5Error("'" + where + "': rows " + std::to_string(row) + ".." + std::to_string(row + rows) +
                  " are past its " + std::to_string(dims[0]));
  }
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = row;
  count[0] = rows;
  check_status(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
               "'" + where + "': cannot select rows");
  return {std::move(file_space), space(count)};
}

template <typename T>
void write_whole(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims, const std::vector<T>& data,
                 hid_t mem_type, hid_t file_type) {
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  if (n != data.size()) throw H5Error("'" + path_of(parent, name) + "': data size does not match its shape");
  Handle d = create_dataset(parent, name, dims, file_type);
  if (n > 0) {
    check_status(H5Dwrite(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
                 "cannot write '" + path_of(parent, name) + "'");
  }
}

template <typename T>
std::vector<T> read_whole(hid_t parent, const std::string& name, hid_t mem_type) {
  const Shape s = shape_of(parent, name);
  if (s.type_class != H5T_INTEGER && s.type_class != H5T_FLOAT) {
    throw H5Error("'" + path_of(parent, name) + "' is not numeric");
  }
  hsize_t n = 1;
  for (hsize_t d : s.dims) n *= d;
  std::vector<T> out(n);
  Handle d = open_dataset(parent, name);
  if (n > 0) {
    check_status(H5Dread(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
                 "cannot read '" + path_of(parent, name) + "'");
  }
  return out;
}

Handle scalar_attr(hid_t object, const std::string& name, hid_t type) {
  if (H5Aexists(object, name.c_str()) > 0) H5Adelete(object, name.c_str());
  Handle s(check(H5Screate(H5S_SCALAR), "cannot make a scalar dataspace"), H5Sclose);
  return {check(H5Acreate2(object, name.c_str(), type, s, H5P_DEFAULT, H5P_DEFAULT),
                "cannot create attribute '" + name + "' of '" + path_of(object) + "'"),
          H5Aclose};
}

}  // namespace

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = H5I_INVALID_HID;
  }
  return *this;
}

void Handle::reset() {
  if (id_ >= 0 && close_ != nullptr) close_(id_);
  id_ = H5I_INVALID_HID;
}

void quiet() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

Handle create_file(const fs::path& file) {
  quiet();
  return {check(H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "cannot create the file"),
          H5Fclose};
}

Handle open_file(const fs::path& file) {
  quiet();
  if (!fs::is_regular_file(file)) throw H5Error("no such file");
#if H5_VERSION_GE(1, 12, 0)
  const htri_t is_hdf5 = H5Fis_accessible(file.c_str(), H5P_DEFAULT);
#else
  const htri_t is_hdf5 = H5Fis_hdf5(file.c_str());
#endif
  if (is_hdf5 <= 0) throw H5Error("not an HDF5 file");
  return {check(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "cannot open it as HDF5"), H5Fclose};
}

std::string path_of(hid_t object) {
  const ssize_t n = H5Iget_name(object, nullptr, 0);
  if (n <= 0) return "?";
  std::string name(static_cast<std::size_t>(n) + 1, '\0');
  H5Iget_name(object, name.data(), name.size());
  name.resize(static_cast<std::size_t>(n));
  return name;
}

std::string path_of(hid_t parent, const std::string& name) {
  const std::string p = path_of(parent);
  return p == "/" ? "/" + name : p + "/" + name;
}

Handle create_group(hid_t parent, const std::string& name) {
  return {check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                "cannot create group '" + path_of(parent, name) + "'"),
          H5Gclose};
}

Handle open_group(hid_t parent, const std::string& name) {
  if (!is_group(parent, name)) throw H5Error("no group '" + path_of(parent, name) + "'");
  return {check(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), "cannot open group '" + path_of(parent, name) + "'"),
          H5Gclose};
}

Handle open_dataset(hid_t parent, const std::string& name) {
  if (!is_dataset(parent, name)) throw H5Error("no dataset '" + path_of(parent, name) + "'");
  return {check(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), "cannot open '" + path_of(parent, name) + "'"),
          H5Dclose};
}

bool has_link(hid_t parent, const std::string& name) { return H5Lexists(parent, name.c_str(), H5P_DEFAULT) > 0; }

namespace {
// Opening the object and asking its id's type works alike in HDF5 1.10, 1.12 and 1.14 (the
// H5Oget_info signatures differ between them).
H5I_type_t object_type(hid_t parent, const std::string& name) {
  if (!has_link(parent, name)) return H5I_BADID;
  Handle o(H5Oopen(parent, name.c_str(), H5P_DEFAULT), H5Oclose);
  return o.get() < 0 ? H5I_BADID : H5Iget_type(o);
}
}  // namespace

bool is_group(hid_t parent, const std::string& name) { return object_type(parent, name) == H5I_GROUP; }
bool is_dataset(hid_t parent, const std::string& name) { return object_type(parent, name) == H5I_DATASET; }

std::vector<std::string> link_names(hid_t group) {
  std::vector<std::string> names;
#if H5_VERSION_GE(1, 12, 0)
  using LinkInfo = H5L_info2_t;
#else
  using LinkInfo = H5L_info_t;
#endif
  auto add = [](hid_t, const char* name, const LinkInfo*, void* out) -> herr_t {
    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
    return 0;
  };
  check_status(H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, nullptr, add, &names),
               "cannot list '" + path_of(group) + "'");
  return names;
}

Handle create_dataset(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims, hid_t file_type,
                      int deflate) {
  Handle s = space(dims);
  Handle props(check(H5Pcreate(H5P_DATASET_CREATE), "cannot make dataset properties"), H5Pclose);
  if (deflate > 0 && !dims.empty() && dims[0] > 0) {
    std::vector<hsize_t> chunk = dims;
    chunk[0] = 1;
    check_status(H5Pset_chunk(props, static_cast<int>(chunk.size()), chunk.data()), "cannot set chunks");
    check_status(H5Pset_deflate(props, static_cast<unsigned>(std::min(deflate, 9))), "cannot set deflate");
  }
  return {check(H5Dcreate2(parent, name.c_str(), file_type, s, H5P_DEFAULT, props, H5P_DEFAULT),
                "cannot create dataset '" + path_of(parent, name) + "'"),
          H5Dclose};
}

void write_rows(hid_t dataset, hsize_t row, hsize_t rows, hid_t mem_type, const void* data) {
  RowSelection sel = select_rows(dataset, row, rows);
  check_status(H5Dwrite(dataset, mem_type, sel.mem_space, sel.file_space, H5P_DEFAULT, data),
               "cannot write '" + path_of(dataset) + "'");
}

void read_rows(hid_t dataset, hsize_t row, hsize_t rows, hid_t mem_type, void* data) {
  RowSelection sel = select_rows(dataset, row, rows);
  check_status(H5Dread(dataset, mem_type, sel.mem_space, sel.file_space, H5P_DEFAULT, data),
               "cannot read '" + path_of(dataset) + "'");
}

void write_f64(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims,
               const std::vector<double>& data) {
  write_whole(parent, name, dims, data, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE);
}

void write_i32(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims,
               const std::vector<std::int32_t>& data) {
  write_whole(parent, name, dims, data, H5T_NATIVE_INT32, H5T_STD_I32LE);
}

void write_i64(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims,
               const std::vector<std::int64_t>& data) {
  write_whole(parent, name, dims, data, H5T_NATIVE_INT64, H5T_STD_I64LE);
}

void write_fixed_strings(hid_t parent, const std::string& name, const std::vector<std::string>& values) {
  std::size_t width = 1;
  for (const auto& v : values) width = std::max(width, v.size());
  Handle type(check(H5Tcopy(H5T_C_S1), "cannot make a string type"), H5Tclose);
  check_status(H5Tset_size(type, width), "cannot size a string type");
  check_status(H5Tset_strpad(type, H5T_STR_NULLPAD), "cannot pad a string type");
  std::vector<char> buffer(width * values.size(), '\0');
  for (std::size_t i = 0; i < values.size(); ++i) std::copy(values[i].begin(), values[i].end(), &buffer[i * width]);
  Handle d = create_dataset(parent, name, {values.size()}, type);
  if (!values.empty()) {
    check_status(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()),
                 "cannot write '" + path_of(parent, name) + "'");
  }
}

Shape shape_of(hid_t parent, const std::string& name) {
  Handle d = open_dataset(parent, name);
  Handle s(check(H5Dget_space(d), "'" + path_of(parent, name) + "': no dataspace"), H5Sclose);
  Handle t(check(H5Dget_type(d), "'" + path_of(parent, name) + "': no type"), H5Tclose);
  Shape out;
  const int rank = H5Sget_simple_extent_ndims(s);
  out.dims.resize(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(s, out.dims.data(), nullptr);
  out.type_class = H5Tget_class(t);
  out.type_size = H5Tget_size(t);
  out.is_signed = out.type_class == H5T_INTEGER && H5Tget_sign(t) == H5T_SGN_2;
  return out;
}

std::vector<double> read_f64(hid_t parent, const std::string& name) {
  return read_whole<double>(parent, name, H5T_NATIVE_DOUBLE);
}

std::vector<std::int64_t> read_i64(hid_t parent, const std::string& name) {
  return read_whole<std::int64_t>(parent, name, H5T_NATIVE_INT64);
}

void write_attr(hid_t object, const std::string& name, const std::string& value) {
  Handle type(check(H5Tcopy(H5T_C_S1), "cannot make a string type"), H5Tclose);
  check_status(H5Tset_size(type, H5T_VARIABLE), "cannot make a variable-length string type");
  check_status(H5Tset_cset(type, H5T_CSET_UTF8), "cannot make a UTF-8 string type");
  Handle a = scalar_attr(object, name, type);
  const char* text = value.c_str();
  check_status(H5Awrite(a, type, &text), "cannot write attribute '" + name + "' of '" + path_of(object) + "'");
}

void write_attr(hid_t object, const std::string& name, std::int64_t value) {
  Handle a = scalar_attr(object, name, H5T_STD_I64LE);
  check_status(H5Awrite(a, H5T_NATIVE_INT64, &value),
               "cannot write attribute '" + name + "' of '" + path_of(object) + "'");
}

std::optional<std::string> read_string_attr(hid_t object, const std::string& name) {
  if (H5Aexists(object, name.c_str()) <= 0) return std::nullopt;
  const std::string what = "attribute '" + name + "' of '" + path_of(object) + "'";
  Handle a(check(H5Aopen(object, name.c_str(), H5P_DEFAULT), "cannot open " + what), H5Aclose);
  Handle t(check(H5Aget_type(a), "cannot type " + what), H5Tclose);
  if (H5Tget_class(t) != H5T_STRING) throw H5Error(what + " is not a string");
  Handle s(check(H5Aget_space(a), "no dataspace for " + what), H5Sclose);
  if (H5Sget_simple_extent_npoints(s) != 1) throw H5Error(what + " is not a single string");
  if (H5Tis_variable_str(t) > 0) {
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem, H5T_VARIABLE);
    H5Tset_cset(mem, H5Tget_cset(t));
    char* text = nullptr;
    check_status(H5Aread(a, mem, &text), "cannot read " + what);
    std::string out = text ? text : "";
    H5free_memory(text);
    return out;
  }
  std::string out(H5Tget_size(t), '\0');
  check_status(H5Aread(a, t, out.data()), "cannot read " + what);
  out.erase(std::find(out.begin(), out.end(), '\0'), out.end());
  return out;
}

void write_uint_attr(hid_t object, const std::string& name, std::uint64_t value) {
  Handle a = scalar_attr(object, name, H5T_STD_U64LE);
  check_status(H5Awrite(a, H5T_NATIVE_UINT64, &value),
               "cannot write attribute '" + name + "' of '" + path_of(object) + "'");
}

namespace {
// A scalar numeric attribute read as `mem_type`.
template <typename T>
std::optional<T> read_number_attr(hid_t object, const std::string& name, hid_t mem_type) {
  if (H5Aexists(object, name.c_str()) <= 0) return std::nullopt;
  const std::string what = "attribute '" + name + "' of '" + path_of(object) + "'";
  Handle a(check(H5Aopen(object, name.c_str(), H5P_DEFAULT), "cannot open " + what), H5Aclose);
  Handle t(check(H5Aget_type(a), "cannot type " + what), H5Tclose);
  const H5T_class_t c = H5Tget_class(t);
  if (c != H5T_INTEGER && c != H5T_FLOAT) throw H5Error(what + " is not a number");
  Handle s(check(H5Aget_space(a), "no dataspace for " + what), H5Sclose);
  if (H5Sget_simple_extent_npoints(s) != 1) throw H5Error(what + " is not a single number");
  T value = 0;
  check_status(H5Aread(a, mem_type, &value), "cannot read " + what);
  return value;
}
}  // namespace

std::optional<std::int64_t> read_int_attr(hid_t object, const std::string& name) {
  return read_number_attr<std::int64_t>(object, name, H5T_NATIVE_INT64);
}

std::optional<std::uint64_t> read_uint_attr(hid_t object, const std::string& name) {
  return read_number_attr<std::uint64_t>(object, name, H5T_NATIVE_UINT64);
}

}  // namespace vbc::app::h5
