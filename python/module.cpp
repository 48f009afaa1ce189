// The Python module `hrisk` (docs/python.md): the library's façade (api/hrisk.hpp: load,
// parse, check, export), the motion-model fit and the abstraction build, with errors raised as
// hrisk.Error subclasses that carry the library's located diagnostics. The robot cell is in
// python/cell.cpp. Every long call releases the GIL.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "abstraction/abstraction_file.hpp"
#include "abstraction/fit_report.hpp"
#include "abstraction/from_motion_model.hpp"
#include "abstraction/grid.hpp"
#include "abstraction/kinematics.hpp"
#include "abstraction/load_trajectories.hpp"
#include "abstraction/motion_model_file.hpp"
#include "abstraction/motion_model_fit.hpp"
#include "abstraction/resample.hpp"
#include "api/hrisk.hpp"
#include "base/output_file.hpp"
#include "python/bindings.hpp"

namespace hrisk::python {

namespace {

namespace fs = std::filesystem;

Errors* g_errors = nullptr;

/// A loaded DTMC as Python holds it (the model is immutable and shared with its results).
struct Model {
  std::shared_ptr<const Dtmc> dtmc;
  std::string path;
  std::vector<std::string> warnings;
};

/// A checked property: the library's Result, and which property it answers.
struct CheckResult {
  std::shared_ptr<const Result> result;
  std::string name, text;
};

/// A property file's text, or property text given directly, and the name diagnostics use.
struct PropertySource {
  std::string name, text;
};

/// The file's contents when `arg` names one (a path-like, or a str naming an existing file),
/// else `arg` itself as property text.
PropertySource property_source(const py::handle& arg) {
  const bool path_like = py::hasattr(arg, "__fspath__");
  if (!path_like && !py::isinstance<py::str>(arg))
    throw py::type_error(
        "properties: expected property text, a path, a Property or a list of them");
  const std::string s = path_text(arg);
  std::error_code ec;
  const bool file = path_like || (s.find('\n') == std::string::npos && s.size() < 4096 &&
                                  fs::is_regular_file(s, ec));
  if (!file) return {"<properties>", s};
  std::ifstream in(s, std::ios::binary);
  std::stringstream text;
  if (in) text << in.rdbuf();
  if (!in || in.bad()) raise(errors().load, {s + ": error: cannot read the property file"});
  return {s, text.str()};
}

std::vector<Property> parse(const Model& model, const PropertySource& source,
                            const std::string& constants) {
  PropertyList list = parse_properties(source.text, *model.dtmc, nullptr, constants, source.name);
  if (!list) {
    std::vector<std::string> messages;
    for (auto& e : list.errors) {
      if (!e.empty() && e.back() == '\n') e.pop_back();
      messages.push_back(e);
    }
    raise(errors().property, messages, list.diagnostics);
  }
  if (list.properties.empty())
    raise(errors().property, {source.name + ": error: no property in the text"});
  return list.properties;
}

/// A check's failure, located at the property's text in its source when it is found there.
[[noreturn]] void raise_check_error(const Property& p, const std::string& error,
                                    const PropertySource* source) {
  Diagnostic d{.message = fmt::format("cannot check {}: {}", p.text, error)};
  if (source != nullptr) {
    d.file = source->name;
    const auto at = source->text.find(p.text);
    if (at != std::string::npos) {
      const LineColumn lc = line_column(source->text, at);
      d.line = lc.line;
      d.column = lc.column;
      const auto begin = source->text.rfind('\n', at);
      const auto from = begin == std::string::npos ? 0 : begin + 1;
      d.source_line = source->text.substr(from, source->text.find('\n', at) - from);
    }
  }
  std::string text = format(d);
  if (!text.empty() && text.back() == '\n') text.pop_back();
  raise(errors().check, {text}, {d});
}

CheckOptions check_options(const std::string& method, double epsilon, bool forward) {
  CheckOptions o;
  using Method = checker::SolverOptions::Method;
  if (method == "auto")
    o.solver.method = Method::automatic;
  else if (method == "umfpack")
    o.solver.method = Method::umfpack;
  else if (method == "gauss-seidel")
    o.solver.method = Method::gauss_seidel;
  else if (method == "jacobi")
    o.solver.method = Method::jacobi;
  else
    throw py::value_error("method: expected 'auto', 'umfpack', 'gauss-seidel' or 'jacobi', got '" +
                          method + "'");
  if (!(epsilon > 0 && epsilon <= 1)) throw py::value_error("epsilon: expected a number in (0, 1]");
  o.solver.epsilon = epsilon;
  o.allow_forward = forward;
  return o;
}

std::vector<CheckResult> check_all(const Model& model, const py::handle& properties,
                                   const std::string& constants, const std::string& method,
                                   double epsilon, bool forward) {
  const CheckOptions options = check_options(method, epsilon, forward);
  std::vector<Property> props;
  std::optional<PropertySource> source;
  if (py::isinstance<Property>(properties)) {
    props.push_back(properties.cast<Property>());
  } else if (py::isinstance<py::list>(properties) || py::isinstance<py::tuple>(properties)) {
    for (const auto& p : properties) {
      if (!py::isinstance<Property>(p))
        throw py::type_error("properties: a list must hold hrisk.Property objects");
      props.push_back(p.cast<Property>());
    }
  } else {
    source = property_source(properties);
    props = parse(model, *source, constants);
  }
  std::vector<CheckResult> out;
  for (const auto& p : props) {
    Result r;
    {
      py::gil_scoped_release release;
      r = check(*model.dtmc, p, nullptr, options);
    }
    if (!r.error.empty()) raise_check_error(p, r.error, source ? &*source : nullptr);
    out.push_back({std::make_shared<const Result>(std::move(r)), p.name, p.text});
  }
  return out;
}

/// A read-only NumPy view of `values`, owned by `owner` (no copy).
py::array view(const std::vector<double>& values, const py::handle& owner) {
  py::array a(py::dtype::of<double>(), {values.size()}, {sizeof(double)}, values.data(), owner);
  a.attr("flags").attr("writeable") = false;
  return a;
}

py::array_t<bool> state_set(const models::StateSet& set) {
  py::array_t<bool> a(static_cast<py::ssize_t>(set.size()));
  auto m = a.mutable_unchecked<1>();
  for (std::size_t i = 0; i < set.size(); ++i) m(static_cast<py::ssize_t>(i)) = set[i];
  return a;
}

Model load_model(const py::handle& path) {
  const std::string p = path_text(path);
  LoadedDtmc loaded;
  {
    py::gil_scoped_release release;
    loaded = load_dtmc(p);
  }
  if (!loaded) {
    std::vector<Diagnostic> errs;
    for (const auto& d : loaded.diagnostics)
      if (d.severity == Severity::error) errs.push_back(d);
    raise(errors().load, loaded.errors, errs);
  }
  return {loaded.dtmc, p, loaded.warnings};
}

// ---- the motion model and the abstraction

using MotionModel = std::shared_ptr<abstraction::MotionModelFile>;
using AbstractionPtr = std::shared_ptr<abstraction::Abstraction>;

MotionModel load_motion_model(const py::handle& path) {
  const std::string p = path_text(path);
  abstraction::MotionModelLoad loaded;
  {
    py::gil_scoped_release release;
    loaded = abstraction::load_motion_model(p);
  }
  if (!loaded.model) raise(errors().load, {loaded.error}, {loaded.diagnostic});
  return std::make_shared<abstraction::MotionModelFile>(std::move(*loaded.model));
}

MotionModel fit(const py::handle& trajectories, const std::string& format, std::optional<double> dt,
                std::optional<double> resample_dt, double standing_speed, std::size_t min_samples,
                double holdout, double histogram_width, double min_width, double max_bins,
                std::optional<std::pair<double, double>> support) {
  std::vector<std::string> paths;
  if (py::isinstance<py::str>(trajectories) || py::hasattr(trajectories, "__fspath__"))
    paths.push_back(path_text(trajectories));
  else
    for (const auto& p : trajectories) paths.push_back(path_text(p));
  if (paths.empty()) throw py::value_error("trajectories: no file given");
  abstraction::LoadOptions lo;
  if (format == "csv")
    lo.format = abstraction::TrajectoryFormat::csv;
  else if (format == "ethucy")
    lo.format = abstraction::TrajectoryFormat::ethucy;
  else if (format != "auto")
    throw py::value_error("format: expected 'auto', 'ethucy' or 'csv', got '" + format + "'");
  // hrisk fit's ranges (cli/cmd_fit.cpp).
  constexpr double min_step = 1e-3, max_step = 3600, max_speed = 100, max_accel = 1000;
  constexpr double min_width_ = 1e-6;
  if (dt) real_in("dt", *dt, min_step, max_step);
  if (resample_dt) real_in("resample", *resample_dt, min_step, max_step);
  real_in("standing_speed", standing_speed, 0, max_speed);
  if (min_samples < 1 || min_samples > 1'000'000'000)
    throw py::value_error(
        fmt::format("min_samples: expected an integer in [1, 1000000000], got {}", min_samples));
  real_in("holdout", holdout, 0, 1, true);
  zero_or_real_in("histogram_width", histogram_width, min_width_, max_accel);
  zero_or_real_in("min_width", min_width, min_width_, max_accel);
  real_in("max_bins", max_bins, 1, 1e9);
  lo.dt = dt;
  abstraction::MotionModelFitOptions o;
  o.standing_speed = standing_speed;
  o.min_samples = min_samples;
  o.histogram_width = histogram_width;
  o.min_width = min_width;
  o.holdout = holdout;
  std::optional<std::vector<double>> support_edges;
  if (support) {
    real_in("support", support->first, -max_accel, max_accel);
    real_in("support", support->second, -max_accel, max_accel);
    if (!(support->first < support->second))
      throw py::value_error("support: expected (lower, upper) with lower < upper");
    o.support = *support;
    support_edges = std::vector<double>{support->first, support->second};
  }
  abstraction::MotionModelFile model;
  std::string error;
  std::vector<abstraction::InputError> input_errors;
  {
    py::gil_scoped_release release;
    abstraction::LoadResult loaded = abstraction::load_trajectories(paths, lo);
    input_errors = std::move(loaded.errors);
    if (input_errors.empty()) {
      abstraction::TrajectorySet set = std::move(loaded.set);
      if (resample_dt) set = abstraction::resample(set, *resample_dt);
      const auto transitions =
          abstraction::extract_transitions(set.tracks, set.dt, o.standing_speed);
      // As `hrisk fit` does: the histograms' size is checked before the fit allocates them.
      const double width = histogram_width > 0 ? histogram_width : 0.01 / (set.dt * set.dt);
      const double bins =
          transitions.empty() ? 0 : abstraction::histogram_bins(transitions, width, support_edges);
      if (transitions.empty()) {
        error = "error: no transitions: every track has fewer than 4 samples";
      } else if (!(bins <= max_bins)) {
        error = fmt::format(
            "error: the histograms would have about {:.3g} bins per pdf (the acceleration "
            "support over the width {:g} m/s^2); the limit is {:g} (max_bins): use a wider "
            "histogram_width",
            bins, width, max_bins);
      } else {
        try {
          model.fit = abstraction::fit_motion_model(transitions, set.dt, o);
          model.inputs = set.files;
          model.generator = fmt::format("hrisk {} (Python): fit", version_string);
        } catch (const std::invalid_argument& e) {
          error = std::string("error: ") + e.what();
        }
      }
    }
  }
  if (!input_errors.empty()) {
    std::vector<std::string> messages;
    for (const auto& e : input_errors) messages.push_back(abstraction::format_error(e));
    raise(errors().load, messages, input_errors);
  }
  if (!error.empty()) raise(errors().error, {error});
  return std::make_shared<abstraction::MotionModelFile>(std::move(model));
}

AbstractionPtr load_abstraction(const py::handle& path) {
  const std::string p = path_text(path);
  abstraction::AbstractionLoad loaded;
  {
    py::gil_scoped_release release;
    loaded = abstraction::load_abstraction(p);
  }
  if (!loaded.abstraction) raise(errors().load, {loaded.error}, {loaded.diagnostic});
  return std::make_shared<abstraction::Abstraction>(std::move(*loaded.abstraction));
}

AbstractionPtr abstract(const py::handle& model_arg, double dx, double dt, double max_speed,
                        double max_accel, int dv_factor, int da_factor, double cut,
                        const std::string& pdf, unsigned threads, double memory_limit) {
  // hrisk abstract's ranges (cli/cmd_abstract.cpp); dx and dt are Grid::make's.
  real_in("max_speed", max_speed, 0, 100);
  zero_or_real_in("max_accel", max_accel, 1e-3, 1e3);
  real_in("cut", cut, 0, 1, true);
  for (const auto& [name, k] :
       {std::pair{"dv_factor", dv_factor}, std::pair{"da_factor", da_factor}})
    if (k < 1 || k > abstraction::kMaxGridFactor)
      throw py::value_error(fmt::format("{}: expected an integer in [1, {}], got {}", name,
                                        abstraction::kMaxGridFactor, k));
  if (threads > max_threads)
    throw py::value_error(fmt::format(
        "threads: expected an integer in [0, {}] (0: all cores), got {}", max_threads, threads));
  real_in("memory_limit", memory_limit, 0, 1e18);
  MotionModel model = py::isinstance<abstraction::MotionModelFile>(model_arg)
                          ? model_arg.cast<MotionModel>()
                          : load_motion_model(model_arg);
  abstraction::AbstractionRequest request;
  request.dx = dx;
  request.dt = dt;
  request.max_speed = max_speed;
  request.max_accel = max_accel;
  request.dv_factor = dv_factor;
  request.da_factor = da_factor;
  request.cut = cut;
  if (pdf == "gaussian")
    request.pdf = abstraction::PdfChoice::gaussian;
  else if (pdf == "kernels")
    request.pdf = abstraction::PdfChoice::kernels;
  else if (pdf == "selected")
    request.pdf = abstraction::PdfChoice::selected;
  else
    throw py::value_error("pdf: expected 'selected', 'gaussian' or 'kernels', got '" + pdf + "'");
  request.threads = threads;
  request.memory_limit = memory_limit;
  abstraction::AbstractionBuild built;
  {
    py::gil_scoped_release release;
    built = abstraction::build_abstraction(*model, "<motion model>", request);
  }
  if (!built.abstraction) raise(errors().error, {"error: " + built.error});
  return std::make_shared<abstraction::Abstraction>(std::move(*built.abstraction));
}

void bind_errors(py::module_& m) {
  // Never destroyed: the types must outlive every exception, and a static's destructor would
  // run after the interpreter is finalised.
  Errors& e = *new Errors;
  auto make = [&](const char* name, const py::object& base, const char* doc) {
    py::object type = py::reinterpret_steal<py::object>(PyErr_NewExceptionWithDoc(
        (std::string("hrisk.") + name).c_str(), doc, base.ptr(), nullptr));
    if (!type) throw py::error_already_set();
    m.add_object(name, type);
    return type;
  };
  e.error = make("Error", py::reinterpret_borrow<py::object>(PyExc_Exception),
                 "An error of hrisk. str(e) is the library's formatted message (file:line:col: "
                 "error: ..., with caret lines where located); e.errors holds one string per "
                 "error and e.diagnostics the same as hrisk.Diagnostic objects.");
  e.load = make("LoadError", e.error,
                "A model, scenario, abstraction, motion model, trajectory or property file that "
                "cannot be read.");
  e.property = make("PropertyError", e.error,
                    "Property text that does not parse or does not resolve against the model.");
  e.check = make("CheckError", e.error, "A property that cannot be checked on the model.");
  g_errors = &e;
}

}  // namespace

const Errors& errors() { return *g_errors; }

void raise(const py::object& type, const std::vector<std::string>& messages,
           const std::vector<Diagnostic>& diagnostics) {
  std::string text;
  for (const auto& s : messages) text += (text.empty() ? "" : "\n") + s;
  py::object e = type(text);
  e.attr("errors") = py::cast(messages);
  e.attr("diagnostics") = py::cast(diagnostics);
  PyErr_SetObject(type.ptr(), e.ptr());
  throw py::error_already_set();
}

double real_in(const char* name, double value, double lo, double hi, bool open_high) {
  const bool inside = std::isfinite(value) && value >= lo && (open_high ? value < hi : value <= hi);
  if (!inside)
    throw py::value_error(fmt::format("{}: expected a finite number in [{:g}, {:g}{}, got {}", name,
                                      lo, hi, open_high ? ")" : "]", value));
  return value;
}

double zero_or_real_in(const char* name, double value, double lo, double hi) {
  if (value != 0 && !(std::isfinite(value) && value >= lo && value <= hi))
    throw py::value_error(fmt::format("{}: expected 0 or a finite number in [{:g}, {:g}], got {}",
                                      name, lo, hi, value));
  return value;
}

std::string path_text(const py::handle& path) {
  return py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>();
}

}  // namespace hrisk::python

PYBIND11_MODULE(_hrisk, m) {
  using namespace hrisk;
  using namespace hrisk::python;
  m.doc() =
      "hrisk: a probabilistic model checker for DTMCs and a real-time human-robot "
      "collision predictor (docs/python.md).";
  m.attr("__version__") = version_string;
  bind_errors(m);

  py::class_<Diagnostic>(m, "Diagnostic", "One located error or warning of the library.")
      .def_property_readonly("severity",
                             [](const Diagnostic& d) {
                               return d.severity == Severity::error     ? "error"
                                      : d.severity == Severity::warning ? "warning"
                                                                        : "note";
                             })
      .def_readonly("message", &Diagnostic::message)
      .def_readonly("file", &Diagnostic::file, "as shown to the user")
      .def_readonly("line", &Diagnostic::line, "1-based; 0: the whole file")
      .def_readonly("column", &Diagnostic::column, "1-based, in code points; 0: none")
      .def_readonly("source_line", &Diagnostic::source_line)
      .def_readonly("state", &Diagnostic::state, "a model's state, when located there")
      .def_readonly("suggestion", &Diagnostic::suggestion, "the name probably meant")
      .def_readonly("notes", &Diagnostic::notes)
      .def("__str__", [](const Diagnostic& d) { return format(d); })
      .def("__repr__",
           [](const Diagnostic& d) { return "<hrisk.Diagnostic " + headline(d) + ">"; });

  py::class_<Model>(m, "Model", "A DTMC loaded by hrisk.load_model (immutable).")
      .def_property_readonly("num_states", [](const Model& x) { return x.dtmc->num_states(); })
      .def_property_readonly("num_transitions",
                             [](const Model& x) { return x.dtmc->num_transitions(); })
      .def_property_readonly("initial_states",
                             [](const Model& x) { return x.dtmc->initial_states(); })
      .def_property_readonly(
          "labels",
          [](const Model& x) {
            std::vector<std::string> names;
            for (const auto& [name, set] : x.dtmc->labels()) names.push_back(name);
            return names;
          },
          "the label names, in the file's order")
      .def(
          "label",
          [](const Model& x, const std::string& name) {
            if (const auto* set = x.dtmc->find_label(name)) return state_set(*set);
            std::vector<std::string> names;
            for (const auto& [n, s] : x.dtmc->labels()) names.push_back(n);
            const auto near = nearest_name(name, names);
            throw py::key_error("no label '" + name + "' in " + x.path +
                                (near ? "; did you mean '" + *near + "'?" : ""));
          },
          py::arg("name"), "the states of a label, as a boolean NumPy array")
      .def_property_readonly(
          "variables",
          [](const Model& x) {
            py::dict d;
            for (const auto& v : x.dtmc->variables())
              d[py::str(v.name)] =
                  py::array_t<double>(static_cast<py::ssize_t>(v.values.size()), v.values.data());
            return d;
          },
          "the state variables (.sta), name -> NumPy array of one value per state")
      .def_readonly("path", &Model::path)
      .def_readonly("warnings", &Model::warnings, "e.g. deadlocks fixed with self-loops")
      .def(
          "export",
          [](const Model& x, const py::handle& path) {
            const std::string p = path_text(path);
            std::string e;
            {
              py::gil_scoped_release release;
              e = export_dtmc(*x.dtmc, p);
            }
            if (!e.empty()) raise(errors().error, {e});
          },
          py::arg("path"),
          "writes PRISM explicit files dir/stem.{tra,lab,sta}, or Storm DRN for a .drn path")
      .def("__repr__", [](const Model& x) {
        return fmt::format("<hrisk.Model {}: {} states, {} transitions>", x.path,
                           x.dtmc->num_states(), x.dtmc->num_transitions());
      });

  m.def("load_model", &load_model, py::arg("path"),
        "Loads a DTMC: PRISM explicit (model.tra with its .lab and .sta beside it) or Storm DRN "
        "(.drn). Raises hrisk.LoadError with the located diagnostics.");

  py::class_<Property>(m, "Property", "One property, resolved against a model.")
      .def_readonly("name", &Property::name, "empty when unnamed")
      .def_readonly("text", &Property::text)
      .def_readonly("time_varying", &Property::time_varying)
      .def("__repr__", [](const Property& p) { return "<hrisk.Property " + p.text + ">"; });

  m.def(
      "parse_properties",
      [](const Model& model, const py::handle& text, const std::string& constants) {
        return parse(model, property_source(text), constants);
      },
      py::arg("model"), py::arg("properties"), py::arg("constants") = "",
      "Parses property text (or the file a path names) against the model's labels and "
      "variables. Raises hrisk.PropertyError with the located diagnostics.");

  py::class_<CheckResult>(m, "Result", "The outcome of checking one property.")
      .def_property_readonly(
          "value",
          [](const CheckResult& r) -> py::object {
            if (r.result->boolean) return py::bool_(r.result->value != 0);
            return py::float_(r.result->value);
          },
          "at the initial state (bool for a P~p, R~r, S~p or a state formula)")
      .def_property_readonly(
          "values",
          [](const py::object& self) {
            return view(self.cast<const CheckResult&>().result->values, self);
          },
          "the per-state values (a read-only NumPy view, no copy); empty when the forward path "
          "ran or for filters")
      .def_property_readonly(
          "error_bound", [](const CheckResult& r) { return r.result->error_bound; },
          "a guaranteed |value - exact| from an unbounded solver, or None")
      .def_property_readonly(
          "probability", [](const CheckResult& r) { return r.result->probability; },
          "for P~p: the probability that decided the verdict")
      .def_property_readonly(
          "range", [](const CheckResult& r) { return r.result->range; },
          "[min, max] over several initial states, or None")
      .def_property_readonly("boolean", [](const CheckResult& r) { return r.result->boolean; })
      .def_property_readonly("method", [](const CheckResult& r) { return r.result->method; })
      .def_property_readonly("iterations",
                             [](const CheckResult& r) { return r.result->iterations; })
      .def_property_readonly("stopped_early",
                             [](const CheckResult& r) { return r.result->stopped_early; })
      .def_property_readonly("verdict_unproved",
                             [](const CheckResult& r) { return r.result->verdict_unproved; })
      .def_property_readonly("printed", [](const CheckResult& r) { return r.result->printed; })
      .def_readonly("name", &CheckResult::name)
      .def_readonly("property", &CheckResult::text)
      .def("__repr__", [](const CheckResult& r) {
        return fmt::format("<hrisk.Result {} = {} ({})>", r.text,
                           r.result->boolean ? (r.result->value != 0 ? "true" : "false")
                                             : fmt::format("{}", r.result->value),
                           r.result->method);
      });

  m.def(
      "check",
      [](const Model& model, const py::handle& properties, const std::string& constants,
         const std::string& method, double epsilon, bool forward) -> py::object {
        auto results = check_all(model, properties, constants, method, epsilon, forward);
        if (results.size() == 1 && !py::isinstance<py::list>(properties) &&
            !py::isinstance<py::tuple>(properties))
          return py::cast(std::move(results.front()));
        return py::cast(std::move(results));
      },
      py::arg("model"), py::arg("properties"), py::kw_only(), py::arg("constants") = "",
      py::arg("method") = "auto", py::arg("epsilon") = 1e-10, py::arg("forward") = true,
      "Checks property text, a property file (a path, or a str naming an existing file), a "
      "Property or a list of them on the model: one Result for one property, a list for "
      "several (or for a list). Raises hrisk.PropertyError (parse) or hrisk.CheckError.");
  m.def("check_all", &check_all, py::arg("model"), py::arg("properties"), py::kw_only(),
        py::arg("constants") = "", py::arg("method") = "auto", py::arg("epsilon") = 1e-10,
        py::arg("forward") = true, "hrisk.check, always returning a list of Results.");

  py::class_<abstraction::MotionModelFile, MotionModel>(
      m, "MotionModel", "A human motion model (acceleration pdfs), as hrisk fit writes it.")
      .def_property_readonly("dt", [](const abstraction::MotionModelFile& x) { return x.fit.dt; })
      .def_property_readonly(
          "standing_speed",
          [](const abstraction::MotionModelFile& x) { return x.fit.standing_speed; })
      .def_property_readonly(
          "num_pdfs", [](const abstraction::MotionModelFile& x) { return x.fit.pdfs.size(); })
      .def_property_readonly(
          "transitions", [](const abstraction::MotionModelFile& x) { return x.fit.transitions; })
      .def_property_readonly("support",
                             [](const abstraction::MotionModelFile& x) {
                               return std::pair{x.fit.lower, x.fit.upper};
                             })
      .def(
          "json", [](const abstraction::MotionModelFile& x) { return motion_model_json(x); },
          "the motion-model.json text")
      .def(
          "save",
          [](const abstraction::MotionModelFile& x, const py::handle& path) {
            if (auto e = base::write_file(path_text(path), motion_model_json(x)))
              raise(errors().error, {*e});
          },
          py::arg("path"), "writes motion-model.json (atomically)")
      .def("__repr__", [](const abstraction::MotionModelFile& x) {
        return fmt::format("<hrisk.MotionModel dt = {} s, {} pdfs, {} transitions>", x.fit.dt,
                           x.fit.pdfs.size(), x.fit.transitions);
      });
  m.def("load_motion_model", &load_motion_model, py::arg("path"),
        "Reads a motion-model.json. Raises hrisk.LoadError.");
  m.def("fit", &fit, py::arg("trajectories"), py::kw_only(), py::arg("format") = "auto",
        py::arg("dt") = py::none(), py::arg("resample") = py::none(),
        py::arg("standing_speed") = 0.1, py::arg("min_samples") = 200, py::arg("holdout") = 0.2,
        py::arg("histogram_width") = 0.0, py::arg("min_width") = 0.0, py::arg("max_bins") = 1e6,
        py::arg("support") = py::none(),
        "Identifies the motion model from trajectory files (ETH/UCY 'frame id x y' or CSV "
        "'t,id,x,y'), as hrisk fit does; resample: the tracks' new dt (s); support: the "
        "accelerations' (lower, upper) in m/s^2 (default: the data's). Raises "
        "hrisk.LoadError for a file that cannot be read, hrisk.Error otherwise.");

  py::class_<abstraction::Abstraction, AbstractionPtr>(
      m, "Abstraction", "The discrete abstraction's transition kernels (an .hra file).")
      .def_property_readonly("dx", [](const abstraction::Abstraction& a) { return a.grid().dx(); })
      .def_property_readonly("dt", [](const abstraction::Abstraction& a) { return a.grid().dt(); })
      .def_property_readonly("dv", [](const abstraction::Abstraction& a) { return a.grid().dv(); })
      .def_property_readonly("da", [](const abstraction::Abstraction& a) { return a.grid().da(); })
      .def_property_readonly(
          "velocity_radius",
          [](const abstraction::Abstraction& a) { return a.grid().velocity_radius(); },
          "velocity cells per axis on each side of 0")
      .def_property_readonly("motion_model_checksum",
                             &abstraction::Abstraction::motion_model_checksum)
      .def(
          "save",
          [](const abstraction::Abstraction& a, const py::handle& path) {
            std::optional<std::string> e;
            const std::string p = path_text(path);
            {
              py::gil_scoped_release release;
              e = abstraction::save_abstraction(a, p);
            }
            if (e) raise(errors().error, {*e});
          },
          py::arg("path"), "writes the .hra file (atomically)")
      .def("__repr__", [](const abstraction::Abstraction& a) {
        return fmt::format("<hrisk.Abstraction dx = {} m, dt = {} s, dv = {} m/s>", a.grid().dx(),
                           a.grid().dt(), a.grid().dv());
      });
  m.def("load_abstraction", &load_abstraction, py::arg("path"),
        "Reads an .hra file. Raises hrisk.LoadError.");
  m.def("abstract", &abstract, py::arg("model"), py::kw_only(), py::arg("dx") = 0.05,
        py::arg("dt") = 0.33, py::arg("max_speed") = 2.5, py::arg("max_accel") = 0.0,
        py::arg("dv_factor") = 1, py::arg("da_factor") = 1, py::arg("cut") = 1e-12,
        py::arg("pdf") = "selected", py::arg("threads") = 0, py::arg("memory_limit") = 0.0,
        "Builds the abstraction of a motion model (a MotionModel or a path), as hrisk abstract "
        "does. Raises hrisk.Error (e.g. over the memory limit).");

  bind_cell(m);
}
