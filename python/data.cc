// vbc.Actor, vbc.Database, vbc.Query, vbc.Plan: what vbc's commands read, loaded and described.
#include <pybind11/stl.h>

#include "vbc/actor/actor_gltf.h"
#include "vbc/camera/calibration_io.h"
#include "vbc/retrieval/plan_io.h"
#include "vbc/retrieval/retrieve.h"
#include "vbc_python.h"

namespace vbc::python {
namespace fs = std::filesystem;
namespace {

PyActor LoadPyActor(py::handle path_arg) {
  const fs::path file = fs::absolute(PathArg(path_arg));
  py::gil_scoped_release release;
  return PyActor{std::make_shared<const Actor>(LoadActor(file)), file};
}

// A vertex or face array (N x 3) of the actor's rest mesh, as a numpy array.
template <typename T, typename Vec>
py::array_t<T> RowsOf3(const std::vector<Vec>& rows) {
  py::array_t<T> array({static_cast<py::ssize_t>(rows.size()), py::ssize_t{3}});
  T* out = array.mutable_data();
  for (size_t i = 0; i < rows.size(); ++i)
    for (int k = 0; k < 3; ++k) out[3 * i + k] = static_cast<T>(rows[i][k]);
  return array;
}

void BindActor(py::module_& m) {
  py::class_<PyActor>(m, "Actor",
                      "A rigged, textured actor (vbc actor build / import): its mesh and skeleton.")
      .def_static("load", &LoadPyActor, py::arg("path"),
                  "Loads an actor file (.glb, or a rigged asset vbc imports).")
      .def_property_readonly("path", [](const PyActor& a) { return a.file.string(); })
      .def_property_readonly("name", [](const PyActor& a) { return a.actor->name; })
      .def_property_readonly("joint_names",
                             [](const PyActor& a) { return a.actor->skeleton.joint_names; })
      .def_property_readonly("num_vertices",
                             [](const PyActor& a) { return a.actor->mesh.num_vertices(); })
      .def_property_readonly("num_faces",
                             [](const PyActor& a) { return a.actor->mesh.num_faces(); })
      .def_property_readonly(
          "vertices", [](const PyActor& a) { return RowsOf3<float>(a.actor->mesh.positions); },
          "Rest-pose vertex positions, N x 3 float32, metres (+Y up, facing +Z).")
      .def_property_readonly(
          "faces", [](const PyActor& a) { return RowsOf3<int32_t>(a.actor->mesh.faces); },
          "Triangles, M x 3 int32 vertex indices, counter-clockwise seen from outside.")
      .def("__repr__", [](const PyActor& a) {
        return fmt::format("vbc.Actor('{}', {} joints, {} faces)", a.file.string(),
                           a.actor->skeleton.num_joints(), a.actor->mesh.num_faces());
      });
}

PyDatabase OpenPyDatabase(py::handle path_arg) {
  const fs::path folder = fs::absolute(PathArg(path_arg));
  py::gil_scoped_release release;
  return PyDatabase{std::make_shared<const Database>(Database::Open(folder, /*read_only=*/true))};
}

py::list SequencesOf(const Database& database) {
  py::list sequences;
  for (const SequenceInfo& s : database.Sequences()) {
    py::dict d;
    d["id"] = s.id;
    d["name"] = s.name;
    d["motion_source"] = s.motion_source;
    d["direction_deg"] = s.direction_deg;
    d["num_frames"] = s.num_frames;
    d["stored_frames"] = database.FrameCount(s.id);
    d["fps"] = s.fps;
    d["complete"] = s.complete;
    sequences.append(d);
  }
  return sequences;
}

void BindDatabase(py::module_& m) {
  py::class_<PyDatabase>(
      m, "Database", "A multi-view database (vbc studio capture, vbc db import), opened read-only.")
      .def_static("open", &OpenPyDatabase, py::arg("path"),
                  "Opens the database folder (holding catalog.sqlite).")
      .def_property_readonly("folder",
                             [](const PyDatabase& d) { return d.database->folder().string(); })
      .def_property_readonly(
          "tracked", [](const PyDatabase& d) { return d.database->tracked(); },
          "Whether every sequence has tracked poses (retrieval needs them).")
      .def_property_readonly("actor_name",
                             [](const PyDatabase& d) { return d.database->actor_name(); })
      .def_property_readonly("num_facets",
                             [](const PyDatabase& d) { return d.database->num_facets(); })
      .def_property_readonly(
          "cameras",
          [](const PyDatabase& d) {
            py::list cameras;
            for (const Camera& c : d.database->Cameras()) cameras.append(ToPython(CameraToJson(c)));
            return cameras;
          },
          "The calibrated cameras, as dicts in the calibration format (docs/formats.md).")
      .def_property_readonly(
          "sequences", [](const PyDatabase& d) { return SequencesOf(*d.database); },
          "The sequences, as dicts: id, name, motion_source, direction_deg, num_frames, "
          "stored_frames, fps, "
          "complete.")
      .def(
          "actor",
          [](const PyDatabase& d) {
            const fs::path file = fs::absolute(d.database->folder() / kDatabaseActorFileName);
            py::gil_scoped_release release;
            return PyActor{std::make_shared<const Actor>(LoadDatabaseActor(*d.database, file)),
                           file};
          },
          "The actor the database was captured with (DB/actor.glb).")
      .def("__repr__", [](const PyDatabase& d) {
        return fmt::format("vbc.Database('{}', {} cameras, {} sequences)",
                           d.database->folder().string(), d.database->NumCameras(),
                           d.database->Sequences().size());
      });
}

PyQuery LoadPyQuery(py::handle path_arg) {
  const fs::path file = fs::absolute(PathArg(path_arg));
  py::gil_scoped_release release;
  return PyQuery{ReadQuery(file), file};
}

void BindQuery(py::module_& m) {
  py::class_<PyQuery>(
      m, "Query",
      "What to synthesize (vbc query create): a motion, a camera path, fps, size, frames.")
      .def_static("load", &LoadPyQuery, py::arg("path"), "Reads query.json.")
      .def_property_readonly("path", [](const PyQuery& q) { return q.file.string(); })
      .def_property_readonly("width", [](const PyQuery& q) { return q.query.width; })
      .def_property_readonly("height", [](const PyQuery& q) { return q.query.height; })
      .def_property_readonly("fps", [](const PyQuery& q) { return q.query.fps; })
      .def_property_readonly("motion_file",
                             [](const PyQuery& q) { return q.query.motion_file.string(); })
      .def_property_readonly(
          "frames", [](const PyQuery& q) { return q.query.frames; },
          "The motion's frames a:b:step after resampling ('' = all).")
      .def(
          "to_dict", [](const PyQuery& q) { return ToPython(q.query.ToJson()); },
          "query.json's content.")
      .def("__repr__", [](const PyQuery& q) {
        return fmt::format("vbc.Query('{}', {}x{} at {} fps)", q.file.string(), q.query.width,
                           q.query.height, q.query.fps);
      });
}

PyPlan LoadPyPlan(py::handle path_arg) {
  const fs::path file = PathArg(path_arg);
  py::gil_scoped_release release;
  return PyPlan{ReadPlan(file), file};
}

void BindPlan(py::module_& m) {
  py::class_<PyPlan>(m, "Plan",
                     "A retrieval plan (plan.json, docs/formats.md): per target frame the database "
                     "frames and cameras to synthesize it from.")
      .def_static("load", &LoadPyPlan, py::arg("path"), "Reads and checks plan.json.")
      .def_property_readonly(
          "path",
          [](const PyPlan& p) -> py::object {
            return p.file.empty() ? py::object(py::none()) : py::str(p.file.string());
          },
          "The file it was read from (None for a plan vbc.retrieve made).")
      .def_property_readonly("num_frames",
                             [](const PyPlan& p) { return p.plan.num_frames(); })
      .def_property_readonly("summary",
                             [](const PyPlan& p) { return ToPython(PlanToJson(p.plan).at("summary")); })
      .def(
          "to_dict", [](const PyPlan& p) { return ToPython(PlanToJson(p.plan)); },
          "The plan as a dict (plan.json's content).")
      .def(
          "to_json", [](const PyPlan& p) { return PlanToJson(p.plan).dump(2) + "\n"; },
          "The plan as the text `vbc retrieve -o` writes.")
      .def(
          "save", [](const PyPlan& p, py::handle path) { WritePlan(PathArg(path), p.plan); },
          py::arg("path"), "Writes plan.json (atomically) as `vbc retrieve -o` does.")
      .def("__repr__", [](const PyPlan& p) {
        return fmt::format("vbc.Plan({}, {} frames)",
                           p.file.empty() ? "in memory" : "'" + p.file.string() + "'",
                           p.plan.num_frames());
      });
}

}  // namespace

PyActor ActorArg(py::handle actor) {
  return py::isinstance<PyActor>(actor) ? actor.cast<PyActor>() : LoadPyActor(actor);
}
PyDatabase DatabaseArg(py::handle database) {
  return py::isinstance<PyDatabase>(database) ? database.cast<PyDatabase>()
                                              : OpenPyDatabase(database);
}
PyQuery QueryArg(py::handle query) {
  return py::isinstance<PyQuery>(query) ? query.cast<PyQuery>() : LoadPyQuery(query);
}
PyPlan PlanArg(py::handle plan) {
  return py::isinstance<PyPlan>(plan) ? plan.cast<PyPlan>() : LoadPyPlan(plan);
}

void BindData(py::module_& m) {
  BindActor(m);
  BindDatabase(m);
  BindQuery(m);
  BindPlan(m);
}

}  // namespace vbc::python
