// Arrays across the boundary (bindings.hpp): what comes in is made a float64 C-contiguous
// aligned array by NumPy itself, after its dtype was checked to hold real numbers, so the C++
// side never reads memory of another layout; what goes out is made by pybind11, whose NumPy
// support is checked once at import (check_numpy_abi).
#include <cstring>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "bindings.hpp"

namespace flatquad::python {

namespace {

/// "an array", "a list", "a value of type 'str'": how a message names what came.
std::string what_came(py::handle value) {
  if (py::isinstance<py::array>(value)) return "an array";
  if (py::isinstance<py::list>(value)) return "a list";
  if (py::isinstance<py::tuple>(value)) return "a tuple";
  return "a value of type '" + std::string(py::str(py::type::handle_of(value).attr("__name__"))) +
         "'";
}

bool holds_real_numbers(const py::array& a) {
  const char kind = a.dtype().kind();
  return kind == 'b' || kind == 'i' || kind == 'u' || kind == 'f';
}

}  // namespace

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    if (i > 0) s += ", ";
    s += std::to_string(a.shape(i));
  }
  return s + (a.ndim() == 1 ? ",)" : ")");
}

void wrong_shape(py::handle value, const py::array& converted, const char* what,
                 const std::string& expected) {
  throw Error(std::string(what) + ": expected " + expected + ", got " + what_came(value) +
              " of shape " + shape_text(converted));
}

DoubleArray real_array(py::handle value, const char* what, const std::string& expected) {
  // NumPy's own conversion (np.asarray): a number, a nested list, any array as it is.
  const py::array any = py::array::ensure(value);
  if (!any) {
    throw Error(std::string(what) + ": expected " + expected + ", got " + what_came(value) +
                " that NumPy cannot make an array of");
  }
  if (!holds_real_numbers(any)) {
    throw Error(std::string(what) + ": expected " + expected + " (real numbers), got " +
                what_came(value) + " of dtype " + std::string(py::str(any.dtype())));
  }
  DoubleArray a = DoubleArray::ensure(any);  // float64, C order, native byte order
  if (!a) throw Error(std::string(what) + ": expected " + expected + ", got " + what_came(value));
  if ((a.flags() & py::detail::npy_api::NPY_ARRAY_ALIGNED_) == 0) {
    // C-contiguous but not aligned (a view into a packed buffer): an aligned copy
    std::vector<py::ssize_t> shape(a.shape(), a.shape() + a.ndim());
    DoubleArray aligned(shape);
    std::memcpy(aligned.mutable_data(), a.data(), static_cast<std::size_t>(a.nbytes()));
    return aligned;
  }
  return a;
}

DoubleArray real_vector(py::handle value, py::ssize_t n, const char* what,
                        const std::string& expected) {
  DoubleArray a = real_array(value, what, expected);
  if (a.ndim() != 1 || a.shape(0) != n) wrong_shape(value, a, what, expected);
  return a;
}

void check_numpy_abi() {
  // Arrays made as the bindings make them (array_t(n): strides from the dtype's item size, which
  // pybind11 reads from NumPy's dtype struct), written through the C++ pointer, read back by
  // NumPy. pybind11 2.10 under NumPy 2 reads an item size of 0: NumPy then sees strides (0,)
  // and every element as the first one.
  py::array_t<double> vector(3);
  py::array_t<double> matrix({py::ssize_t{2}, py::ssize_t{3}});
  for (int i = 0; i < 3; ++i) vector.mutable_data()[i] = 0.5 + i;
  for (int i = 0; i < 6; ++i) matrix.mutable_data()[i] = 0.5 + i;
  const py::array as_array = vector;
  bool same = as_array.itemsize() == 8 && as_array.strides(0) == 8 && matrix.strides(0) == 24 &&
              matrix.strides(1) == 8;
  const py::list v = vector.attr("tolist")();
  const py::list rows = matrix.attr("tolist")();
  for (std::size_t i = 0; same && i < 3; ++i) same = v[i].cast<double>() == 0.5 + i;
  for (std::size_t r = 0; same && r < 2; ++r) {
    const py::list row = rows[r];
    for (std::size_t c = 0; same && c < 3; ++c) same = row[c].cast<double>() == 0.5 + 3 * r + c;
  }
  if (!same) {
    const std::string version = py::str(py::module_::import("numpy").attr("__version__"));
    throw py::import_error("flatquad: this build of the extension (pybind11 " +
                           std::to_string(PYBIND11_VERSION_MAJOR) + "." +
                           std::to_string(PYBIND11_VERSION_MINOR) +
                           ") does not read the arrays of NumPy " + version +
                           " correctly; rebuild it against pybind11 >= 2.12 (pip install . does) "
                           "(docs/python.md)");
  }
}

}  // namespace flatquad::python
