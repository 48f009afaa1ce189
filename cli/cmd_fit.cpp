// hrisk fit: identify the human motion model from recorded trajectories (paper Sec. III).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "abstraction/fit_report.hpp"
#include "abstraction/kinematics.hpp"
#include "abstraction/load_trajectories.hpp"
#include "abstraction/motion_model_file.hpp"
#include "abstraction/motion_model_fit.hpp"
#include "abstraction/resample.hpp"
#include "base/output_file.hpp"
#include "cli/cli_options.hpp"
#include "cli/commands.hpp"
#include "cli/scripts.hpp"
#include "hrisk/version.hpp"

namespace hrisk::cli {

namespace {

namespace fs = std::filesystem;
using namespace hrisk::abstraction;

// Bounds of the options (docs: hrisk fit --help).
constexpr double kMinStep = 1e-3, kMaxStep = 3600;  // s: sampling and resampling steps
constexpr double kMaxSpeed = 100;                   // m/s
constexpr double kMaxAccel = 1000;                  // m/s^2: supports, edges, widths
constexpr double kMinWidth = 1e-6;                  // m/s^2: histogram and kernel widths
constexpr std::size_t kMaxBinsPerAxis = 100;

struct FitArgs {
  std::vector<std::string> inputs;
  std::string format = "auto";
  std::optional<double> dt;
  std::optional<double> resample_dt;
  std::vector<std::size_t> bins;
  std::optional<std::vector<double>> speed_edges, a_par_edges, a_perp_edges;
  std::optional<std::vector<double>> support;
  std::size_t min_samples = 200;
  double standing_speed = 0.1;
  double histogram_width = 0.0;
  double min_width = 0.0;
  double holdout = 0.2;
  std::string out;
  std::string plot;
  std::size_t plot_pdfs = 4;
  double max_bins = 1e5;
  std::string command_line;
  bool json = false;
};

std::string fmt_metric(double x) {
  return std::isfinite(x) ? fmt::format("{:7.4f}", x) : "      -";
}

void print_table(const MotionModelFit& f, std::ostream& os) {
  os << fmt::format("{:<10} {:>6} {:>6} {:<6} | {:^31} | {:^31} | {}\n", "pdf", "train", "test",
                    "comp", "Gaussian", "3 kernels", "better");
  os << fmt::format(
      "{:<10} {:>6} {:>6} {:<6} | {:>7} {:>7} {:>7} {:>7} | {:>7} {:>7} {:>7} {:>7} |\n", "", "",
      "", "", "KS", "KSbin", "KL", "LLho", "KS", "KSbin", "KL", "LLho");
  os << std::string(108, '-') << "\n";
  for (const PdfFit& p : f.pdfs) {
    for (int c = 0; c < 2; ++c) {
      const ComponentFit& cf = c == 0 ? p.a_par : p.a_perp;
      const FitMetrics& g = cf.gaussian_metrics;
      const FitMetrics& k = cf.kernels_metrics;
      os << fmt::format(
          "{:<10} {:>6} {:>6} {:<6} | {} {} {} {} | {} {} {} {} | {}{}\n", c == 0 ? p.id : "",
          c == 0 ? std::to_string(p.train) : "", c == 0 ? std::to_string(p.test) : "",
          c == 0 ? "a_par" : "a_perp", fmt_metric(g.ks), fmt_metric(g.ks_binned), fmt_metric(g.kl),
          fmt_metric(g.heldout_loglik), fmt_metric(k.ks), fmt_metric(k.ks_binned), fmt_metric(k.kl),
          fmt_metric(k.heldout_loglik), cf.kernels_selected ? "3 kernels" : "Gaussian",
          cf.selection == "bic" ? " (BIC)" : "");
    }
  }
}

using Json = nlohmann::ordered_json;

/// A fit metric for --json: null where the text prints '-' (not finite, e.g. no held-out data).
Json metric_json(double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); }

Json metrics_json(const FitMetrics& m) {
  return {{"ks", metric_json(m.ks)},
          {"ks_binned", metric_json(m.ks_binned)},
          {"kl", metric_json(m.kl)},
          {"heldout_loglik", metric_json(m.heldout_loglik)}};
}

/// The fit summary for --json (docs/json-output.md, "hrisk fit"): what the text prints.
Json fit_json(const FitArgs& a, const TrajectorySet& set, const MotionModelFit& f,
              const FitSummary& summary) {
  const HeldOutOutcome& out = summary.held_out;
  Json j;
  j["model"] = a.out;
  auto& inputs = j["inputs"] = Json::array();
  for (const LoadedFile& in : set.files)
    inputs.push_back({{"path", in.path},
                      {"format", in.format == TrajectoryFormat::csv ? "csv" : "ethucy"},
                      {"sha256", in.sha256},
                      {"rows", in.rows},
                      {"tracks", in.tracks}});
  j["tracks"] = set.tracks.size();
  j["dt_s"] = set.dt;
  j["resampled"] = a.resample_dt.has_value();
  j["transitions"] = f.transitions;
  j["standing_samples"] = f.standing_samples;
  j["outside_support"] = f.outside_support;
  j["support_m_s2"] = {f.lower, f.upper};
  j["bins"] = {{"speed_edges_m_s", f.edges.speed},
               {"standing_speed_m_s", f.standing_speed},
               {"a_par_edges_m_s2", f.edges.a_par},
               {"a_perp_edges_m_s2", f.edges.a_perp},
               {"min_samples", f.min_samples},
               {"histogram_width_m_s2", f.histogram_width},
               {"holdout", f.holdout}};
  auto& pdfs = j["pdfs"] = Json::array();
  for (const PdfFit& p : f.pdfs) {
    Json pj{{"id", p.id}, {"samples", p.samples}, {"train", p.train}, {"test", p.test}};
    for (int c = 0; c < 2; ++c) {
      const ComponentFit& cf = c == 0 ? p.a_par : p.a_perp;
      pj[c == 0 ? "a_par" : "a_perp"] = {{"gaussian", metrics_json(cf.gaussian_metrics)},
                                         {"kernels", metrics_json(cf.kernels_metrics)},
                                         {"selected", cf.kernels_selected ? "kernels" : "gaussian"},
                                         {"selection", cf.selection}};
    }
    pdfs.push_back(std::move(pj));
  }
  j["cells"] = f.cells.size();
  j["pooled_cells"] = summary.pooled_cells;
  j["held_out"] = {{"components", out.components},
                   {"kernel_wins", out.kernel_wins},
                   {"pdfs", out.pdfs},
                   {"pdf_wins", out.pdf_wins}};
  j["plot"] = a.plot.empty() ? Json(nullptr) : Json(a.plot);
  return j;
}

/// The trajectories, resampled if asked; null on an error (printed).
std::optional<TrajectorySet> load_set(const FitArgs& a) {
  LoadOptions lo;
  if (a.format == "csv")
    lo.format = TrajectoryFormat::csv;
  else if (a.format == "ethucy")
    lo.format = TrajectoryFormat::ethucy;
  lo.dt = a.dt;
  LoadResult loaded = load_trajectories(a.inputs, lo);
  if (!loaded.errors.empty()) {
    for (const InputError& e : loaded.errors) std::cerr << format_error(e) << "\n";
    return std::nullopt;
  }
  TrajectorySet set = std::move(loaded.set);
  if (a.resample_dt) set = resample(set, *a.resample_dt);
  return set;
}

/// The fit's options from the command line, checked (with the histograms' size) before the
/// fit allocates; null on an error (printed).
std::optional<MotionModelFitOptions> fit_options(const FitArgs& a,
                                                 const std::vector<Transition>& transitions,
                                                 double dt) {
  MotionModelFitOptions o;
  o.standing_speed = a.standing_speed;
  o.min_samples = a.min_samples;
  o.histogram_width = a.histogram_width;
  o.min_width = a.min_width;
  o.holdout = a.holdout;
  if (!a.bins.empty()) {
    if (a.bins.size() != 3) {
      std::cerr << "--bins: error: expected three counts, speed,a_par,a_perp (e.g. 3,3,3)\n";
      return std::nullopt;
    }
    o.counts = {a.bins[0], a.bins[1], a.bins[2]};
  }
  if (a.speed_edges || a.a_par_edges || a.a_perp_edges) {
    BinEdges e = default_bin_edges(transitions, o.counts);
    if (a.speed_edges) e.speed = *a.speed_edges;
    if (a.a_par_edges) e.a_par = *a.a_par_edges;
    if (a.a_perp_edges) e.a_perp = *a.a_perp_edges;
    switch (check_bin_edges(e, a.standing_speed)) {
      case BinEdgesProblem::speed:
        std::cerr << "--speed-edges: error: edges must increase and lie above the standing "
                     "speed\n";
        return std::nullopt;
      case BinEdgesProblem::accel:
        std::cerr << "--apar-edges/--aperp-edges: error: edges must increase\n";
        return std::nullopt;
      case BinEdgesProblem::none: break;
    }
    o.edges = e;
  }
  if (a.support) {
    if (a.support->size() != 2 || !((*a.support)[0] < (*a.support)[1])) {
      std::cerr << "--support: error: expected LOWER,UPPER with LOWER < UPPER\n";
      return std::nullopt;
    }
    o.support = std::pair{(*a.support)[0], (*a.support)[1]};
  }
  const double width = a.histogram_width > 0 ? a.histogram_width : 0.01 / (dt * dt);
  const double bins = histogram_bins(transitions, width, a.support);
  if (!(bins <= a.max_bins)) {
    std::cerr << fmt::format(
        "error: the histograms would have about {:.3g} bins per pdf (the acceleration "
        "support over the width {:g} m/s^2); the limit is {:g} (--max-bins): use a wider "
        "--hist-width{}\n",
        bins, width, a.max_bins, a.support ? " or a narrower --support" : "");
    return std::nullopt;
  }
  return o;
}

/// The fit summary as text.
void print_fit(const FitArgs& a, const TrajectorySet& set, const MotionModelFit& f,
               const FitSummary& summary) {
  std::cout << fmt::format(
      "{} tracks from {} file(s), dt = {} s{}; {} transitions ({} standing), {} with |U| "
      "outside the support [{:.4f}, {:.4f}] m/s^2 dropped\n",
      set.tracks.size(), set.files.size(), set.dt, a.resample_dt ? " (resampled)" : "",
      f.transitions, f.standing_samples, f.outside_support, f.lower, f.upper);
  std::cout << fmt::format(
      "bins: speed edges [{:g}] m/s above standing < {} m/s; a_par edges [{:g}], a_perp edges "
      "[{:g}] m/s^2; min {} samples; histogram width {:.4f} m/s^2; {}% of tracks held out\n\n",
      fmt::join(f.edges.speed, ", "), f.standing_speed, fmt::join(f.edges.a_par, ", "),
      fmt::join(f.edges.a_perp, ", "), f.min_samples, f.histogram_width, 100 * f.holdout);
  print_table(f, std::cout);
  const HeldOutOutcome& out = summary.held_out;
  std::cout << fmt::format(
      "\nKS: sup |F_n - F| over the training samples (KSbin: at the histogram edges only); KL: "
      "D(data pmf || fit), nats; LLho: mean held-out log-likelihood. Smaller KS/KL, larger LLho "
      "is better.\n{} of {} cells fall back to a pool. Held-out log-likelihood: 3 kernels "
      "better in {} of {} components, in both components of {} of {} pdfs.\n",
      summary.pooled_cells, f.cells.size(), out.kernel_wins, out.components, out.pdf_wins,
      out.pdfs);
}

/// Writes the model file, atomically; false on an error (printed).
bool write_model(const std::string& path, const MotionModelFile& model) {
  if (auto e = base::write_file(path, motion_model_json(model))) {
    std::cerr << *e << "\n";
    return false;
  }
  return true;
}

/// Draws --plot; false on an error (printed).
bool plot(const FitArgs& a) {
  if (auto e = draw_plot("plot_fit.py", a.plot, {a.out}, {"--pdfs", std::to_string(a.plot_pdfs)})) {
    std::cerr << *e << "\n";
    return false;
  }
  if (!a.json) std::cout << "wrote " << a.plot << "\n";
  return true;
}

/// Refuses a --out or --plot that is one of the inputs (or --out and --plot the same file);
/// false on an error (printed).
bool check_outputs(const FitArgs& a) {
  std::vector<fs::path> inputs(a.inputs.begin(), a.inputs.end());
  std::optional<std::string> e = base::output_is_input(a.out, inputs);
  if (!e && !a.plot.empty()) {
    inputs.emplace_back(a.out);
    e = base::output_is_input(a.plot, inputs);
  }
  if (e) std::cerr << *e << "\n";
  return !e;
}

int run_fit(const FitArgs& a) {
  if (!check_outputs(a)) return 1;
  const std::optional<TrajectorySet> set = load_set(a);
  if (!set) return 1;
  const std::vector<Transition> transitions =
      extract_transitions(set->tracks, set->dt, a.standing_speed);
  if (transitions.empty()) {
    std::cerr << "error: no transitions: every track has fewer than 4 samples\n";
    return 1;
  }
  const std::optional<MotionModelFitOptions> o = fit_options(a, transitions, set->dt);
  if (!o) return 1;
  MotionModelFile model;
  try {
    model.fit = fit_motion_model(transitions, set->dt, *o);
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  model.inputs = set->files;
  model.generator = fmt::format("hrisk {}: {}", hrisk::version_string, a.command_line);
  const MotionModelFit& f = model.fit;
  const FitSummary summary = summarize_fit(f);
  if (!a.json) print_fit(a, *set, f, summary);
  if (!write_model(a.out, model)) return 1;
  if (!a.json) std::cout << "wrote " << a.out << "\n";
  if (!a.plot.empty() && !plot(a)) return 1;
  if (a.json) std::cout << fit_json(a, *set, f, summary).dump(2) << "\n";
  return 0;
}

}  // namespace

void register_fit(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<FitArgs>();
  CLI::App* cmd = app.add_subcommand(
      "fit", "Identify the human motion model (acceleration pdfs) from recorded trajectories");
  cmd->add_option("trajectories", args->inputs,
                  "Trajectory files: ETH/UCY 'frame id x y' or CSV 't,id,x,y'")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--format", args->format, "Input format")
      ->check(CLI::IsMember({"auto", "ethucy", "csv"}))
      ->capture_default_str();
  cmd->add_option("--dt", args->dt,
                  "Sampling time, s (ETH/UCY: one annotation step, default 0.4; CSV: must "
                  "match the data)")
      ->check(real_in(kMinStep, kMaxStep));
  cmd->add_option("--resample", args->resample_dt,
                  "Resample the tracks to this step, s (linear interpolation)")
      ->check(real_in(kMinStep, kMaxStep));
  cmd->add_option("--bins", args->bins,
                  "Number of speed,a_par,a_perp bins for the data-derived default edges (speed: "
                  "quantiles; accelerations: symmetric about 0), e.g. 3,3,3")
      ->delimiter(',')
      ->check(integer_in(1, kMaxBinsPerAxis));
  cmd->add_option("--speed-edges", args->speed_edges, "Speed bin edges, m/s (comma list)")
      ->delimiter(',')
      ->check(real_in(0, kMaxSpeed));
  cmd->add_option("--apar-edges", args->a_par_edges,
                  "Tangential acceleration bin edges, m/s^2 (comma list)")
      ->delimiter(',')
      ->check(real_in(-kMaxAccel, kMaxAccel));
  cmd->add_option("--aperp-edges", args->a_perp_edges,
                  "Normal acceleration bin edges, m/s^2 (comma list)")
      ->delimiter(',')
      ->check(real_in(-kMaxAccel, kMaxAccel));
  cmd->add_option("--min-samples", args->min_samples,
                  "Cells with fewer transitions use a pooled bin")
      ->check(integer_in(1, 1'000'000'000))
      ->capture_default_str();
  cmd->add_option("--standing-speed", args->standing_speed,
                  "Below this speed (m/s) the heading is undefined: the standing class")
      ->check(real_in(0, kMaxSpeed))
      ->capture_default_str();
  cmd->add_option("--support", args->support,
                  "Acceleration support LOWER,UPPER, m/s^2 (default: from the data)")
      ->delimiter(',')
      ->check(real_in(-kMaxAccel, kMaxAccel));
  cmd->add_option("--hist-width", args->histogram_width,
                  "Histogram bin width, m/s^2 (default 0: 0.01 m / dt^2)")
      ->check(zero_or_real_in(kMinWidth, kMaxAccel));
  cmd->add_option("--min-width", args->min_width,
                  "Floor on kernel widths c, m/s^2 (default 0: the histogram width)")
      ->check(zero_or_real_in(kMinWidth, kMaxAccel));
  cmd->add_option("--holdout", args->holdout, "Fraction of the tracks held out")
      ->check(real_in(0, 1, Ends::open_high))
      ->capture_default_str();
  cmd->add_option("--out", args->out, "The motion model file to write")->required();
  cmd->add_option("--plot", args->plot,
                  "Draw data pmfs and both fits of the most populated bins (PNG or SVG)");
  cmd->add_option("--plot-pdfs", args->plot_pdfs, "Number of bins to plot")
      ->check(integer_in(1, 100))
      ->capture_default_str();
  cmd->add_option("--max-bins", args->max_bins,
                  "Refuse histograms of more bins per pdf than this (the support over "
                  "--hist-width), estimated before the fit")
      ->check(real_in(1, 1e9))
      ->capture_default_str();
  cmd->add_flag(
      "--json", args->json,
      "print the fit summary as one JSON document instead of the table (docs/json-output.md)");
  cmd->callback([args, &exit_code] {
    std::ostringstream cl;
    cl << "fit";
    for (const auto& i : args->inputs) cl << " " << fs::path(i).filename().string();
    args->command_line = cl.str();
    exit_code = run_fit(*args);
  });
}

}  // namespace hrisk::cli
