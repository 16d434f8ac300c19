// The Python module `vbc` (pybind11; docs/python.md): what its files share. Each Bind* function
// (one file each) adds its part of the API to the module; module.cc calls them.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "vbc/retrieval/plan.h"
#include "vbc/body/actor.h"
#include "vbc/database/catalog.h"
#include "vbc/query/query.h"
#include "vbc/util/json_io.h"

namespace vbc::python {
namespace py = pybind11;

// An actor loaded from its file (vbc.Actor).
struct PyActor {
  std::shared_ptr<const Actor> actor;
  std::filesystem::path file;  // absolute
};

// A database opened read-only (vbc.Database).
struct PyDatabase {
  std::shared_ptr<const Database> database;
};

// A query read from its file (vbc.Query).
struct PyQuery {
  Query query;
  std::filesystem::path file;  // absolute
};

// A retrieval plan (vbc.Plan): read from a file, or made by vbc.retrieve (then `file` is empty
// and the paths it names are absolute).
struct PyPlan {
  Plan plan;
  std::filesystem::path file;
};

// Errors: vbc.Error (a RuntimeError) for vbc's InputError, with the message and `source` (the file
// or option at fault); internal errors as RuntimeError.
void BindErrors(py::module_& m);
void BindData(py::module_& m);       // Actor, Database, Query, Plan
void BindRetrieval(py::module_& m);  // retrieve
void BindSynthesis(py::module_& m);  // Synthesizer, synthesize
void BindImages(py::module_& m);     // read_image
void BindMetrics(py::module_& m);    // read_metrics

// An argument that is the object or the path to load it from (str or os.PathLike).
PyActor ActorArg(py::handle actor);
PyDatabase DatabaseArg(py::handle database);
PyQuery QueryArg(py::handle query);
PyPlan PlanArg(py::handle plan);

// A path argument: str or os.PathLike.
std::filesystem::path PathArg(py::handle path);
// A Python object (dict, list, ...) of a JSON value, and back.
py::object ToPython(const Json& json);
Json ToJson(py::handle object);

// An 8-bit image as a numpy array: H x W (one channel) or H x W x C, channels turned from
// OpenCV's BGR(A) order to RGB(A).
py::array_t<uint8_t> ImageToNumpy(const cv::Mat& bgr_or_bgra);
// Writes a BGRA image into `rgba`, an H x W x 4 buffer of the same size, as RGBA.
void BgraToRgba(const cv::Mat& bgra, uint8_t* rgba);

}  // namespace vbc::python
