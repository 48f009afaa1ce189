// hrisk check MODEL --props FILE: the property's path from text to verdict,
// lang::parse -> lang::check -> checker::check.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/output_file.hpp"
#include "checker/check.hpp"
#include "checker/signature.hpp"
#include "cli/check_report.hpp"
#include "cli/cli_options.hpp"
#include "cli/commands.hpp"
#include "cli/model_input.hpp"

namespace hrisk::cli {

namespace {

namespace fs = std::filesystem;

struct CheckCommand {
  ModelOptions model;
  std::string props;
  std::string prop;
  std::string constants;
  std::string export_results;
  std::string method = "auto";
  std::uint64_t max_work = checker::CheckOptions{}.max_work;
  double epsilon = checker::SolverOptions{}.epsilon;
  bool no_forward = false;
  bool json = false;
};

std::string verdict_text(const checker::Result& r) { return r.value != 0 ? "true" : "false"; }

/// Refuses an --export-results file that is the property file or one of the model's files;
/// false on an error (printed).
bool check_output(const CheckCommand& o) {
  if (o.export_results.empty()) return true;
  const ModelOptions& m = o.model;
  const fs::path model(m.path);
  std::vector<fs::path> inputs{o.props, model, m.lab, m.sta};
  inputs.insert(inputs.end(), m.state_rewards.begin(), m.state_rewards.end());
  inputs.insert(inputs.end(), m.trans_rewards.begin(), m.trans_rewards.end());
  for (const fs::path& f : base::sibling_files(
           model.extension() == ".tra" ? fs::path(model).replace_extension() : model,
           {".tra", ".lab", ".sta", ".srew", ".trew"}))
    inputs.push_back(f);
  if (auto e = base::output_is_input(o.export_results, inputs)) {
    std::cerr << *e << "\n";
    return false;
  }
  return true;
}

int run_check(const CheckCommand& o) {
  if (!check_output(o)) return 1;
  std::string error;
  auto text = read_property_file(o.props, error);
  if (!text) {
    std::cerr << error << "\n";
    return 1;
  }
  auto input = parse_property_input(*text, o.props, o.constants, &std::cerr);
  if (!input) return 1;
  auto model = load_model(o.model);
  if (!model) return 1;
  auto props =
      select_properties(*input, *text, o.props, checker::signature_of(*model), o.prop, &std::cerr);
  if (!props) return 1;
  const auto& checked = props->checked;
  const auto& selected = props->selected;

  checker::CheckOptions options;
  options.allow_forward = !o.no_forward;
  options.max_work = o.max_work;
  using Method = checker::SolverOptions::Method;
  options.solver.method = o.method == "umfpack"        ? Method::umfpack
                          : o.method == "gauss-seidel" ? Method::gauss_seidel
                          : o.method == "jacobi"       ? Method::jacobi
                                                       : Method::automatic;
  options.solver.epsilon = o.epsilon;
  std::vector<CheckedResult> results;
  bool failed = false;
  for (auto i : selected) {
    const auto& p = checked.properties[i];
    auto start = std::chrono::steady_clock::now();
    auto r = checker::check(*model, *p.expr, nullptr, options);
    double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    failed = failed || !r.error.empty();
    results.push_back({&p, i + 1, std::move(r), ms});
  }

  const ModelSummary summary{o.model.path, model->num_states(), model->num_transitions(),
                             model->initial_states().size(), ""};
  const nlohmann::ordered_json doc = report_json(summary, o.props, results);
  if (o.json)
    std::cout << doc.dump(2) << "\n";
  else
    print_report(std::cout, summary, results);
  if (!o.export_results.empty()) {
    std::ostringstream out;
    if (o.export_results.size() > 4 &&
        o.export_results.compare(o.export_results.size() - 4, 4, ".csv") == 0) {
      out << "index,name,property,value,method,iterations,time_ms\n";
      for (const auto& c : results) {
        std::string prop = c.property->text;
        std::string quoted = "\"";
        for (char ch : prop) quoted += ch == '"' ? std::string("\"\"") : std::string(1, ch);
        quoted += "\"";
        out << c.index << "," << (c.property->name ? *c.property->name : "") << "," << quoted << ","
            << (c.result.error.empty()
                    ? (c.result.boolean ? verdict_text(c.result) : format_number(c.result.value))
                    : "error")
            << "," << c.result.method << "," << c.result.iterations << "," << c.milliseconds
            << "\n";
      }
    } else {
      out << doc.dump(2) << "\n";
    }
    // Atomic: a failed write leaves an old results file as it was.
    if (auto e = base::write_file(o.export_results, out.str())) {
      std::cerr << *e << "\n";
      return 1;
    }
  }
  return failed ? 1 : 0;
}

}  // namespace

void register_check(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("check", "Check PCTL properties from a file on a DTMC");
  auto o = std::make_shared<CheckCommand>();
  add_model_options(*cmd, o->model);
  cmd->add_option("--props", o->props, "property file (.pctl)")->required();
  cmd->add_option("--prop", o->prop, "check only this property (its name, or its 1-based index)");
  cmd->add_option("--const", o->constants,
                  "values of constants left undefined, e.g. m=3,theta=0.05");
  cmd->add_option("--export-results", o->export_results,
                  "also write the results to FILE (.json or .csv)");
  cmd->add_option("--method", o->method,
                  "linear solver for unbounded properties: auto (per strongly connected "
                  "component: closed form, UMFPACK where its estimated cost is small, "
                  "Gauss-Seidel otherwise), or one forced for every component")
      ->check(CLI::IsMember({"auto", "umfpack", "gauss-seidel", "jacobi"}));
  cmd->add_option("--epsilon", o->epsilon,
                  "guaranteed absolute error of unbounded results: iterative solvers run until "
                  "their certified interval is this tight (default 1e-10)")
      ->check(positive_up_to(1.0));
  cmd->add_flag("--no-forward", o->no_forward, "never use the forward early-exit path");
  cmd->add_option("--max-work", o->max_work,
                  "refuse step bounds whose products would visit more matrix entries than this "
                  "(default 2e10, some 10-30 s)")
      ->check(integer_in(1, 1'000'000'000'000'000'000ULL));
  cmd->add_flag("--json", o->json, "print one JSON document");
  cmd->callback([o, &exit_code] { exit_code = run_check(*o); });
}

}  // namespace hrisk::cli
