#include "abstraction/motion_model_file.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "abstraction/detail/json_file.hpp"

namespace hrisk::abstraction {

using detail::fail;
using detail::field;
using detail::number;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "hrisk-motion-model";

json number_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json metrics_json(const FitMetrics& m) {
  return {{"ks", number_or_null(m.ks)},
          {"ks_binned", number_or_null(m.ks_binned)},
          {"kl", number_or_null(m.kl)},
          {"train_loglik", number_or_null(m.train_loglik)},
          {"heldout_loglik", number_or_null(m.heldout_loglik)}};
}

json fit_json(const MixtureFit& f, const FitMetrics& m) {
  json kernels = json::array();
  for (const models::Kernel& k : f.pdf.kernels())
    kernels.push_back({{"weight", k.weight}, {"centre", k.centre}, {"width", k.width}});
  return {{"kernels", kernels},
          {"log_likelihood", number_or_null(f.log_likelihood)},
          {"iterations", f.iterations},
          {"converged", f.converged},
          {"widths_at_floor", f.widths_at_floor},
          {"metrics", metrics_json(m)}};
}

json component_json(const ComponentFit& c) {
  return {{"selected", c.kernels_selected ? "three_kernels" : "gaussian"},
          {"selection", c.selection},
          {"gaussian", fit_json(c.gaussian, c.gaussian_metrics)},
          {"three_kernels", fit_json(c.kernels, c.kernels_metrics)},
          {"pmf", {{"lower", c.pmf.lower}, {"width", c.pmf.width}, {"counts", c.pmf.counts}}}};
}

// --- reading -------------------------------------------------------------------------------

double number_field(const json& obj, const std::string& path, const char* key) {
  return number(field(obj, path, key), path + "." + key);
}

// A number or null (a metric that could not be computed).
double metric_field(const json& obj, const std::string& path, const char* key) {
  const json& j = field(obj, path, key);
  if (j.is_null()) return std::numeric_limits<double>::quiet_NaN();
  return number(j, path + "." + key);
}

std::size_t count_field(const json& obj, const std::string& path, const char* key) {
  const json& j = field(obj, path, key);
  if (!j.is_number_integer() || j.get<long long>() < 0)
    fail(path + "." + key, fmt::format("expected a non-negative integer, found {}", j.dump()));
  return j.get<std::size_t>();
}

std::string string_field(const json& obj, const std::string& path, const char* key) {
  const json& j = field(obj, path, key);
  if (!j.is_string()) fail(path + "." + key, fmt::format("expected a string, found {}", j.dump()));
  return j.get<std::string>();
}

bool bool_field(const json& obj, const std::string& path, const char* key) {
  const json& j = field(obj, path, key);
  if (!j.is_boolean())
    fail(path + "." + key, fmt::format("expected true or false, found {}", j.dump()));
  return j.get<bool>();
}

const json& array_field(const json& obj, const std::string& path, const char* key) {
  const json& j = field(obj, path, key);
  if (!j.is_array()) fail(path + "." + key, "expected an array");
  return j;
}

std::string at(const std::string& path, std::size_t i) { return fmt::format("{}[{}]", path, i); }

std::vector<double> edges_field(const json& obj, const std::string& path, const char* key) {
  const json& a = array_field(obj, path, key);
  const std::string p = path + "." + key;
  std::vector<double> v;
  for (std::size_t i = 0; i < a.size(); ++i) {
    v.push_back(number(a[i], at(p, i)));
    if (i > 0 && !(v[i] > v[i - 1])) fail(at(p, i), "bin edges must be strictly increasing");
  }
  return v;
}

FitMetrics read_metrics(const json& obj, const std::string& path) {
  const json& m = field(obj, path, "metrics");
  const std::string p = path + ".metrics";
  FitMetrics r;
  r.ks = metric_field(m, p, "ks");
  r.ks_binned = metric_field(m, p, "ks_binned");
  r.kl = metric_field(m, p, "kl");
  r.train_loglik = metric_field(m, p, "train_loglik");
  r.heldout_loglik = metric_field(m, p, "heldout_loglik");
  return r;
}

MixtureFit read_fit(const json& obj, const std::string& path, double lower, double upper,
                    std::size_t expected_kernels, FitMetrics& metrics) {
  const json& ks = array_field(obj, path, "kernels");
  const std::string kp = path + ".kernels";
  if (ks.empty()) fail(kp, "at least one kernel is needed");
  if (expected_kernels == 1 && ks.size() != 1)
    fail(kp, fmt::format("a Gaussian has exactly one kernel, found {}", ks.size()));
  std::vector<models::Kernel> kernels;
  double sum = 0.0;
  for (std::size_t i = 0; i < ks.size(); ++i) {
    const std::string p = at(kp, i);
    models::Kernel k{number_field(ks[i], p, "weight"), number_field(ks[i], p, "centre"),
                     number_field(ks[i], p, "width")};
    if (k.weight < 0.0) fail(p + ".weight", fmt::format("must be >= 0 (found {})", k.weight));
    if (!(k.width > 0.0)) fail(p + ".width", fmt::format("must be > 0 (found {})", k.width));
    sum += k.weight;
    kernels.push_back(k);
  }
  if (std::abs(sum - 1.0) > 1e-6) fail(kp, fmt::format("the weights sum to {}, not 1", sum));
  // Files written by hrisk sum to 1 within rounding and are kept bit for bit; hand-edited
  // ones within the tolerance are renormalised.
  if (std::abs(sum - 1.0) > 1e-12)
    for (auto& k : kernels) k.weight /= sum;
  MixtureFit f;
  try {
    f.pdf = models::KernelSumPdf(std::move(kernels), lower, upper);
  } catch (const std::invalid_argument& e) {
    fail(kp, e.what());
  }
  f.log_likelihood = metric_field(obj, path, "log_likelihood");
  f.iterations = count_field(obj, path, "iterations");
  f.converged = bool_field(obj, path, "converged");
  f.widths_at_floor = count_field(obj, path, "widths_at_floor");
  metrics = read_metrics(obj, path);
  return f;
}

ComponentFit read_component(const json& obj, const std::string& path, double lower, double upper) {
  ComponentFit c;
  const std::string sel = string_field(obj, path, "selected");
  if (sel != "gaussian" && sel != "three_kernels")
    fail(path + ".selected",
         fmt::format("expected \"gaussian\" or \"three_kernels\", found \"{}\"", sel));
  c.kernels_selected = sel == "three_kernels";
  c.selection = string_field(obj, path, "selection");
  c.gaussian = read_fit(field(obj, path, "gaussian"), path + ".gaussian", lower, upper, 1,
                        c.gaussian_metrics);
  c.kernels = read_fit(field(obj, path, "three_kernels"), path + ".three_kernels", lower, upper, 3,
                       c.kernels_metrics);
  const json& pmf = field(obj, path, "pmf");
  const std::string pp = path + ".pmf";
  c.pmf.lower = number_field(pmf, pp, "lower");
  c.pmf.width = number_field(pmf, pp, "width");
  if (!(c.pmf.width > 0.0)) fail(pp + ".width", "must be > 0");
  const json& counts = array_field(pmf, pp, "counts");
  for (std::size_t i = 0; i < counts.size(); ++i) {
    const double n = number(counts[i], at(pp + ".counts", i));
    if (n < 0.0) fail(at(pp + ".counts", i), "must be >= 0");
    c.pmf.counts.push_back(n);
  }
  return c;
}

MotionModelFile read_model(const json& j) {
  const std::string root = "$";
  if (!j.is_object()) fail(root, "expected an object");
  const std::string format = string_field(j, root, "format");
  if (format != kFormat)
    fail("$.format", fmt::format("expected \"{}\", found \"{}\"", kFormat, format));
  const json& version = field(j, root, "version");
  if (!version.is_number_integer() || version.get<long long>() != kMotionModelVersion)
    fail("$.version", fmt::format("unsupported version {} (this hrisk reads version {})",
                                  version.dump(), kMotionModelVersion));
  MotionModelFile m;
  MotionModelFit& f = m.fit;
  m.generator = string_field(j, root, "generator");
  f.dt = number_field(j, root, "dt");
  if (!(f.dt > 0.0)) fail("$.dt", fmt::format("must be > 0 (found {:.12g})", f.dt));
  f.standing_speed = number_field(j, root, "standing_speed");
  if (f.standing_speed < 0.0) fail("$.standing_speed", "must be >= 0");
  const json& support = array_field(j, root, "support");
  if (support.size() != 2) fail("$.support", "expected [lower, upper]");
  f.lower = number(support[0], "$.support[0]");
  f.upper = number(support[1], "$.support[1]");
  if (!(f.lower < f.upper)) fail("$.support", "needs lower < upper");
  f.histogram_width = number_field(j, root, "histogram_width");
  f.min_width = number_field(j, root, "min_width");
  if (!(f.histogram_width > 0.0)) fail("$.histogram_width", "must be > 0");
  if (!(f.min_width > 0.0)) fail("$.min_width", "must be > 0");
  f.holdout = number_field(j, root, "holdout");
  f.min_samples = count_field(j, root, "min_samples");
  const json& bins = field(j, root, "bins");
  f.edges.speed = edges_field(bins, "$.bins", "speed");
  f.edges.a_par = edges_field(bins, "$.bins", "a_par");
  f.edges.a_perp = edges_field(bins, "$.bins", "a_perp");
  if (!f.edges.speed.empty() && !(f.edges.speed.front() > f.standing_speed))
    fail("$.bins.speed[0]", "speed edges must lie above standing_speed");
  const json& tr = field(j, root, "transitions");
  f.transitions = count_field(tr, "$.transitions", "used");
  f.outside_support = count_field(tr, "$.transitions", "outside_support");

  const json& pdfs = array_field(j, root, "pdfs");
  if (pdfs.empty()) fail("$.pdfs", "at least one pdf is needed");
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < pdfs.size(); ++i) {
    const std::string p = at("$.pdfs", i);
    PdfFit pf;
    pf.id = string_field(pdfs[i], p, "id");
    if (!index.emplace(pf.id, i).second)
      fail(p + ".id", fmt::format("duplicate pdf id \"{}\"", pf.id));
    pf.samples = count_field(pdfs[i], p, "samples");
    pf.train = count_field(pdfs[i], p, "train");
    pf.test = count_field(pdfs[i], p, "test");
    pf.a_par = read_component(field(pdfs[i], p, "a_par"), p + ".a_par", f.lower, f.upper);
    pf.a_perp = read_component(field(pdfs[i], p, "a_perp"), p + ".a_perp", f.lower, f.upper);
    f.pdfs.push_back(std::move(pf));
  }
  auto pdf_ref = [&](const json& obj, const std::string& path) {
    const std::string id = string_field(obj, path, "pdf");
    auto it = index.find(id);
    if (it == index.end()) fail(path + ".pdf", fmt::format("no pdf with id \"{}\"", id));
    return it->second;
  };
  const json& standing = field(j, root, "standing");
  f.standing_samples = count_field(standing, "$.standing", "samples");
  f.standing_pdf = pdf_ref(standing, "$.standing");
  const json& cells = array_field(j, root, "cells");
  if (cells.size() != f.edges.num_cells())
    fail("$.cells",
         fmt::format("the bins make {} cells, found {}", f.edges.num_cells(), cells.size()));
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const std::string p = at("$.cells", i);
    CellAssignment c;
    c.bin = f.edges.cell_bin(i);
    const json& bin = array_field(cells[i], p, "bin");
    if (bin != json(c.bin))
      fail(p + ".bin", fmt::format("expected {} (cells are listed in index order), found {}",
                                   json(c.bin).dump(), bin.dump()));
    c.samples = count_field(cells[i], p, "samples");
    c.pdf = pdf_ref(cells[i], p);
    f.cells.push_back(c);
  }
  const json& inputs = array_field(j, root, "inputs");
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const std::string p = at("$.inputs", i);
    LoadedFile in;
    in.path = string_field(inputs[i], p, "path");
    const std::string fm = string_field(inputs[i], p, "format");
    if (fm != "csv" && fm != "ethucy")
      fail(p + ".format", fmt::format("expected \"csv\" or \"ethucy\", found \"{}\"", fm));
    in.format = fm == "csv" ? TrajectoryFormat::csv : TrajectoryFormat::ethucy;
    in.sha256 = string_field(inputs[i], p, "sha256");
    in.rows = count_field(inputs[i], p, "rows");
    in.tracks = count_field(inputs[i], p, "tracks");
    m.inputs.push_back(in);
  }
  return m;
}

}  // namespace

std::string motion_model_json(const MotionModelFile& model) {
  const MotionModelFit& f = model.fit;
  json cells = json::array();
  for (const CellAssignment& c : f.cells)
    cells.push_back({{"bin", c.bin}, {"samples", c.samples}, {"pdf", f.pdfs.at(c.pdf).id}});
  json pdfs = json::array();
  for (const PdfFit& p : f.pdfs)
    pdfs.push_back({{"id", p.id},
                    {"samples", p.samples},
                    {"train", p.train},
                    {"test", p.test},
                    {"a_par", component_json(p.a_par)},
                    {"a_perp", component_json(p.a_perp)}});
  json inputs = json::array();
  for (const LoadedFile& in : model.inputs)
    inputs.push_back({{"path", in.path},
                      {"format", format_name(in.format)},
                      {"sha256", in.sha256},
                      {"rows", in.rows},
                      {"tracks", in.tracks}});
  json j = json::object();
  j["format"] = kFormat;
  j["version"] = kMotionModelVersion;
  j["generator"] = model.generator;
  j["dt"] = f.dt;
  j["standing_speed"] = f.standing_speed;
  j["support"] = {f.lower, f.upper};
  j["histogram_width"] = f.histogram_width;
  j["min_width"] = f.min_width;
  j["holdout"] = f.holdout;
  j["min_samples"] = f.min_samples;
  j["bins"] = {{"speed", f.edges.speed}, {"a_par", f.edges.a_par}, {"a_perp", f.edges.a_perp}};
  j["transitions"] = {{"used", f.transitions}, {"outside_support", f.outside_support}};
  j["standing"] = {{"samples", f.standing_samples}, {"pdf", f.pdfs.at(f.standing_pdf).id}};
  j["cells"] = cells;
  j["pdfs"] = pdfs;
  j["inputs"] = inputs;
  return j.dump(1) + "\n";
}

namespace {

/// The shared reader's result as this file's.
MotionModelLoad as_load(detail::JsonRead<MotionModelFile> read) {
  return {std::move(read.value), std::move(read.diagnostic), std::move(read.error)};
}

}  // namespace

MotionModelLoad parse_motion_model(const std::string& name, const std::string& text) {
  return as_load(detail::parse_json<MotionModelFile>(name, text, read_model));
}

MotionModelLoad load_motion_model(const std::string& path) {
  // A fitted model is ~100 KB; the cap bounds the JSON tree (about ten times the text).
  constexpr std::size_t kMaxMotionModelBytes = std::size_t{256} << 20;
  return as_load(detail::load_json<MotionModelFile>(path, kMaxMotionModelBytes, read_model));
}

}  // namespace hrisk::abstraction
