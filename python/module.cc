// PYBIND11_MODULE(vbc): the module's parts, one file each (vbc_python.h).
#include "vbc_python.h"

PYBIND11_MODULE(vbc, m) {
  m.doc() =
      "vbc: video-based characters. Load actors, databases, queries and plans; run retrieval; "
      "synthesize frames into numpy arrays (H x W x 4 uint8, RGBA); read per-frame metrics. "
      "Errors raise vbc.Error with vbc's message. See docs/python.md.";
  vbc::python::BindErrors(m);
  vbc::python::BindData(m);
  vbc::python::BindRetrieval(m);
  vbc::python::BindSynthesis(m);
  vbc::python::BindImages(m);
  vbc::python::BindMetrics(m);
}
