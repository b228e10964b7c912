// Arrays across the boundary of the extension module (arrays.cpp): the one way an array argument
// enters the C++ side, for the translation units that take arrays (plan_binding.cpp,
// controller_binding.cpp).
#pragma once

#include <pybind11/numpy.h>

#include <string>

#include "bindings.hpp"

namespace flatquad::python {

/// A float64, C-contiguous, aligned array in native byte order: what the C++ side reads.
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// Every array that enters the module goes through real_array (arrays.cpp): `value` (a number,
/// a list, a tuple, an array of any real dtype, any strides or byte order) as a DoubleArray, a
/// copy unless it already is one. Complex numbers, strings, objects, None and ragged lists
/// raise flatquad.Error "<what>: expected <expected>, got ..."; nothing is ever read as the
/// memory of another layout. The caller checks the shape (shape_text for its message).
DoubleArray real_array(py::handle value, const char* what, const std::string& expected);

/// real_array of exactly n numbers in one dimension (a list of n, an array of shape (n,)).
DoubleArray real_vector(py::handle value, py::ssize_t n, const char* what,
                        const std::string& expected);

/// "(3, 7)", "(10,)", "()": a shape as NumPy prints it.
std::string shape_text(const py::array& a);

/// "<what>: expected <expected>, got an array of shape (3, 5)" (or "a list of shape ...").
[[noreturn]] void wrong_shape(py::handle value, const py::array& converted, const char* what,
                              const std::string& expected);

}  // namespace flatquad::python
