#pragma once
// A thin C++ layer over the HDF5 C API for the robomimic reader and writer: owned handles,
// and the few dataset and attribute shapes they use. Every failure throws H5Error naming the
// object's path inside the file ("/data/demo_0/actions"); callers add the file name.

#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace vbc::app::h5 {

struct H5Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// An hid_t closed by its own close function (H5Fclose, H5Gclose, ...) when it goes.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }  // NOLINT: handles stand where the C API wants an id
  void reset();

 private:
  hid_t id_ = H5I_INVALID_HID;
  herr_t (*close_)(hid_t) = nullptr;
};

/// Turns off the library's own error printing (our exceptions say what failed).
void quiet();

/// Creates (truncates) an HDF5 file. Opens one read-only, refusing a file that is not HDF5.
Handle create_file(const std::filesystem::path& file);
Handle open_file(const std::filesystem::path& file);

/// Path of an object inside its file, e.g. "/data/demo_0".
std::string path_of(hid_t object);
/// `parent`'s path joined with `name`.
std::string path_of(hid_t parent, const std::string& name);

Handle create_group(hid_t parent, const std::string& name);
Handle open_group(hid_t parent, const std::string& name);
Handle open_dataset(hid_t parent, const std::string& name);
/// Whether `name` (one link, no slashes) exists under `parent`.
bool has_link(hid_t parent, const std::string& name);
/// Whether `name` under `parent` is a group, and a dataset.
bool is_group(hid_t parent, const std::string& name);
bool is_dataset(hid_t parent, const std::string& name);
/// The names of `group`'s links, in the library's (alphabetical) order.
std::vector<std::string> link_names(hid_t group);

/// A new dataset of `dims` and `file_type`; chunked one row of the first dimension at a time
/// and deflated at `deflate` (1-9) when deflate > 0.
Handle create_dataset(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims,
                      hid_t file_type, int deflate = 0);
/// Writes rows [row, row + rows) of the first dimension from `data` (memory type `mem_type`).
void write_rows(hid_t dataset, hsize_t row, hsize_t rows, hid_t mem_type, const void* data);
/// Reads rows [row, row + rows) of the first dimension into `data`.
void read_rows(hid_t dataset, hsize_t row, hsize_t rows, hid_t mem_type, void* data);

/// A whole dataset in one call: doubles as 64-bit floats, ints as 32-bit or 64-bit integers.
void write_f64(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims,
               const std::vector<double>& data);
void write_i32(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims,
               const std::vector<std::int32_t>& data);
void write_i64(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims,
               const std::vector<std::int64_t>& data);
/// A 1-D array of fixed-length, NUL-padded strings (numpy's dtype 'S', as h5py writes it),
/// each as long as the longest (at least 1).
void write_fixed_strings(hid_t parent, const std::string& name, const std::vector<std::string>& values);

/// The shape of a dataset, and its element class (H5T_INTEGER, H5T_FLOAT, ...), size in bytes
/// and signedness.
struct Shape {
  std::vector<hsize_t> dims;
  H5T_class_t type_class = H5T_NO_CLASS;
  std::size_t type_size = 0;
  bool is_signed = false;
};
Shape shape_of(hid_t parent, const std::string& name);
/// A whole numeric dataset converted to double, and to int64 (HDF5 converts the element type).
std::vector<double> read_f64(hid_t parent, const std::string& name);
std::vector<std::int64_t> read_i64(hid_t parent, const std::string& name);

/// A scalar attribute: a variable-length UTF-8 string (what h5py writes for a str), a 64-bit
/// integer.
void write_attr(hid_t object, const std::string& name, const std::string& value);
void write_attr(hid_t object, const std::string& name, std::int64_t value);
/// A scalar unsigned 64-bit attribute (seeds).
void write_uint_attr(hid_t object, const std::string& name, std::uint64_t value);
/// A string attribute, fixed or variable length; nullopt when absent.
std::optional<std::string> read_string_attr(hid_t object, const std::string& name);
/// An integer attribute (any integer or float type, converted); nullopt when absent.
std::optional<std::int64_t> read_int_attr(hid_t object, const std::string& name);
std::optional<std::uint64_t> read_uint_attr(hid_t object, const std::string& name);

}  // namespace vbc::app::h5
