// vbc.retrieve: database + query -> Plan (paper §5), as `vbc retrieve` makes it, without files.
#include <fmt/ranges.h>
#include <pybind11/stl.h>

#include <variant>

#include "vbc/retrieval/retrieve.h"
#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"
#include "vbc_python.h"

namespace vbc::python {
namespace fs = std::filesystem;
namespace {

// A retrieval option by its name in plan.json's "options" (RetrievalOptions::ToJson).
using OptionField = std::variant<double RetrievalOptions::*, int RetrievalOptions::*,
                                 bool RetrievalOptions::*, uint64_t RetrievalOptions::*>;
const std::map<std::string, OptionField>& RetrievalOptionFields() {
  static const std::map<std::string, OptionField> fields = {
      {"lambda", &RetrievalOptions::lambda},
      {"num_candidates", &RetrievalOptions::num_candidates},
      {"min_sequence_length", &RetrievalOptions::min_sequence_length},
      {"alpha_rank", &RetrievalOptions::alpha_rank},
      {"alpha_mot_divisor", &RetrievalOptions::alpha_mot_divisor},
      {"theta_vis_factor", &RetrievalOptions::theta_vis_factor},
      {"transition_window", &RetrievalOptions::transition_window},
      {"blend_holds", &RetrievalOptions::blend_holds},
      {"head_match_factor", &RetrievalOptions::head_match_factor},
      {"best_frame_cameras", &RetrievalOptions::best_frame_cameras},
      {"alternates", &RetrievalOptions::alternates},
      {"alternate_min_gap", &RetrievalOptions::alternate_min_gap},
      {"normalization_pairs", &RetrievalOptions::normalization_pairs},
      {"facing_weight", &RetrievalOptions::facing_weight},
      {"seed", &RetrievalOptions::seed}};
  return fields;
}

// The defaults with the keyword arguments applied; vbc.Error naming an unknown option (and
// listing the known ones) or a value of the wrong type.
RetrievalOptions OptionsFromKwargs(const py::kwargs& kwargs) {
  RetrievalOptions options;
  const auto& fields = RetrievalOptionFields();
  for (const auto& [key_handle, value] : kwargs) {
    const std::string key = py::str(key_handle);
    const auto it = fields.find(key);
    if (it == fields.end()) {
      std::vector<std::string> names;
      for (const auto& [name, field] : fields) names.push_back(name);
      VBC_THROW_INPUT("retrieve: unknown option '{}' (options: {})", key, fmt::join(names, ", "));
    }
    try {
      std::visit(
          [&](auto field) {
            options.*field = value.cast<std::remove_reference_t<decltype(options.*field)>>();
          },
          it->second);
    } catch (const py::cast_error&) {
      VBC_THROW_INPUT("retrieve: option '{}' = {}: wrong type", key,
                      py::repr(value).cast<std::string>());
    }
  }
  return options;
}

PyPlan Retrieve(const py::object& database_arg, const py::object& query_arg,
                const py::object& actor_arg, int threads, const py::kwargs& kwargs) {
  const RetrievalOptions options = OptionsFromKwargs(kwargs);
  const PyDatabase database = DatabaseArg(database_arg);
  const PyQuery query = QueryArg(query_arg);
  const std::optional<PyActor> given_actor =
      actor_arg.is_none() ? std::nullopt : std::optional<PyActor>(ActorArg(actor_arg));
  py::gil_scoped_release release;
  ThreadLimit limit(threads);
  const Database& db = *database.database;
  RetrievalInputs inputs;
  inputs.database = &db;
  std::shared_ptr<const Actor> actor;
  if (given_actor) {
    CheckDatabaseActor(db, *given_actor->actor, given_actor->file);
    actor = given_actor->actor;
    inputs.actor_file = given_actor->file;
  } else {
    inputs.actor_file = db.folder() / kDatabaseActorFileName;
    actor = std::make_shared<const Actor>(LoadDatabaseActor(db, inputs.actor_file));
  }
  inputs.actor = actor.get();
  inputs.query = &query.query;
  inputs.query_file = query.file;
  return PyPlan{RetrievePlan(options, inputs, threads), {}};
}

}  // namespace

void BindRetrieval(py::module_& m) {
  m.def("retrieve", &Retrieve, py::arg("database"), py::arg("query"), py::kw_only(),
        py::arg("actor") = py::none(), py::arg("threads") = 0,
        "Retrieval (paper §5): for every target frame of the query, the database frames and "
        "cameras to synthesize it from (`database`, `query`, `actor`: the objects or their paths; "
        "`actor` defaults to DB/actor.glb). The same plan as `vbc retrieve --db DB --query QUERY "
        "-o plan.json`, its timings aside. `threads`: 0 = all cores. Further keyword arguments set "
        "retrieval options by their names in plan.json's 'options' "
        "(e.g. num_candidates=100, min_sequence_length=10, **{'lambda': 2.0}).");
}

}  // namespace vbc::python
