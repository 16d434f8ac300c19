// vbc's exceptions as Python exceptions carrying vbc's message.
#include <exception>

#include "vbc/util/exception.h"
#include "vbc_python.h"

namespace vbc::python {

void BindErrors(py::module_& m) {
  // vbc.Error: bad input (a file, an option, a frame); the module holds the type for good.
  static py::handle error_type;
  error_type = py::exception<InputError>(m, "Error", PyExc_RuntimeError).release();
  error_type.attr("__doc__") =
      "Bad input to vbc (a file, an option, a frame). str(e) is vbc's message, naming the file and "
      "the place in it; e.source is the file or option at fault ('' when none).";
  error_type.attr("source") = "";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object error = error_type(e.what());
      error.attr("source") = e.source();
      PyErr_SetObject(error_type.ptr(), error.ptr());
    } catch (const LogicError& e) {
      PyErr_SetString(PyExc_RuntimeError, (std::string("vbc internal error: ") + e.what()).c_str());
    }
  });
}

}  // namespace vbc::python
