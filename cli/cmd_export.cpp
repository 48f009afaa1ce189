// hrisk export MODEL --to DIR: write a model as PRISM explicit files.
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "base/output_file.hpp"
#include "cli/commands.hpp"
#include "cli/model_input.hpp"
#include "models/prism_explicit.hpp"
#include "models/storm_drn.hpp"

namespace hrisk::cli {

namespace {

namespace fs = std::filesystem;

struct ExportOptions {
  ModelOptions model;
  std::string to;
  std::string name;
  bool json = false;
};

/// The files the model was read from: MODEL, its options' files and its siblings.
std::vector<fs::path> model_inputs(const ModelOptions& m) {
  const fs::path model(m.path);
  std::vector<fs::path> inputs{model, m.lab, m.sta};
  inputs.insert(inputs.end(), m.state_rewards.begin(), m.state_rewards.end());
  inputs.insert(inputs.end(), m.trans_rewards.begin(), m.trans_rewards.end());
  const fs::path stem = model.has_extension() ? fs::path(model).replace_extension() : model;
  for (const fs::path& f : base::sibling_files(stem, {".tra", ".lab", ".sta", ".srew", ".trew"}))
    inputs.push_back(f);
  return inputs;
}

/// `message` with the temporary's path replaced by the target's: the user knows the target.
std::string renamed(std::string message, const fs::path& temporary, const fs::path& target) {
  const std::string from = temporary.string(), to = target.string();
  for (std::size_t at = message.find(from); at != std::string::npos;
       at = message.find(from, at + to.size()))
    message.replace(at, from.size(), to);
  return message;
}

/// Writes the DRN file through a temporary beside it, renamed over it; false on an error
/// (printed).
bool export_drn(const models::Dtmc& model, const fs::path& to) {
  std::error_code ec;
  const fs::file_status status = fs::status(to, ec);
  const bool in_place = fs::exists(status) && !fs::is_regular_file(status);  // a device
  const fs::path temporary = in_place ? to : base::temporary_path(to);
  if (auto err = models::save_storm_drn(model, temporary)) {
    if (!in_place) fs::remove(temporary, ec);
    std::cerr << "hrisk export: error: " << renamed(*err, temporary, to) << "\n";
    return false;
  }
  if (in_place) return true;
  if (auto e = base::commit_temporary(temporary, to)) {
    std::cerr << *e << "\n";
    return false;
  }
  return true;
}

/// Writes the PRISM files into a temporary folder inside `to`, then renames each over its
/// target: a failed export leaves the old files as they were. False on an error (printed).
bool export_prism(const models::Dtmc& model, const ExportOptions& o, const std::string& stem) {
  const fs::path to(o.to);
  std::error_code ec;
  fs::create_directories(to, ec);
  if (ec || !fs::is_directory(to)) {
    std::cerr << fmt::format("{}: error: cannot create the directory: {}\n", o.to,
                             ec ? ec.message() : "a file is in the way");
    return false;
  }
  const fs::path temporary = base::temporary_path(to / ".hrisk-export");
  fs::remove_all(temporary, ec);
  auto fail = [&](const std::string& message) {
    fs::remove_all(temporary, ec);
    std::cerr << message << "\n";
    return false;
  };
  if (auto err = models::save_prism_explicit(model, temporary, stem)) {
    return fail("hrisk export: error: " + renamed(*err, temporary, to));
  }
  std::vector<fs::path> written;
  for (fs::directory_iterator it(temporary, ec), end; !ec && it != end; it.increment(ec))
    written.push_back(it->path().filename());
  if (ec) return fail(fmt::format("{}: error: cannot write: {}", o.to, ec.message()));
  const std::vector<fs::path> inputs = model_inputs(o.model);
  for (const fs::path& name : written)
    if (auto e = base::output_is_input(to / name, inputs)) return fail(*e);
  for (const fs::path& name : written)
    if (auto e = base::commit_temporary(temporary / name, to / name)) return fail(*e);
  fs::remove_all(temporary, ec);
  return true;
}

int run_export(const ExportOptions& o) {
  if (fs::path(o.to).extension() == ".drn")
    if (auto e = base::output_is_input(o.to, model_inputs(o.model))) {
      std::cerr << *e << "\n";
      return 1;
    }
  auto model = load_model(o.model);
  if (!model) return 1;
  std::vector<std::string> files;
  if (fs::path(o.to).extension() == ".drn") {
    if (!export_drn(*model, o.to)) return 1;
    files.push_back(o.to);
  } else {
    std::string stem = o.name.empty() ? fs::path(o.model.path).stem().string() : o.name;
    if (!export_prism(*model, o, stem)) return 1;
    for (const char* ext : {".tra", ".lab", ".sta"}) {
      auto p = fs::path(o.to) / (stem + ext);
      if (std::string(ext) == ".sta" && model->variables().empty()) continue;
      files.push_back(p.string());
    }
  }
  if (o.json) {
    nlohmann::ordered_json j;
    j["states"] = model->num_states();
    j["transitions"] = model->num_transitions();
    j["files"] = files;
    std::cout << j.dump(2) << "\n";
  } else {
    for (const auto& f : files) std::cout << "wrote " << f << "\n";
  }
  return 0;
}

}  // namespace

void register_export(CLI::App& app, int& exit_code) {
  auto* cmd =
      app.add_subcommand("export", "Write a DTMC as PRISM explicit files (.tra, .lab, .sta)");
  auto o = std::make_shared<ExportOptions>();
  add_model_options(*cmd, o->model);
  cmd->add_option("--to", o->to,
                  "output directory (created if missing), or a file ending in .drn for Storm's DRN")
      ->required();
  cmd->add_option("--name", o->name, "file stem (default: MODEL's)");
  cmd->add_flag("--json", o->json, "print one JSON document");
  cmd->callback([o, &exit_code] { exit_code = run_export(*o); });
}

}  // namespace hrisk::cli
