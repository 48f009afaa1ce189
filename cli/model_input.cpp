#include "cli/model_input.hpp"

#include <cmath>

#include <filesystem>
#include <iostream>

#include "cli/cli_options.hpp"
#include "models/storm_drn.hpp"

namespace hrisk::cli {

void add_model_options(CLI::App& cmd, ModelOptions& options) {
  cmd.add_option("MODEL", options.path,
                 "PRISM explicit model: model.tra (model.lab, model.sta and the reward files "
                 "model.srew/model.trew, or model1.srew, model2.srew, ..., beside it are read "
                 "too), or Storm's model.drn")
      ->required();
  cmd.add_option("--lab", options.lab, "labels file (default: MODEL's .lab sibling, if any)");
  cmd.add_option("--sta", options.sta,
                 "state variables file (default: MODEL's .sta sibling, if any)");
  cmd.add_option("--state-rewards", options.state_rewards,
                 "PRISM state rewards file (.srew); repeatable: the i-th --state-rewards and the "
                 "i-th --trans-rewards form reward structure i, as in PRISM (default: MODEL's "
                 ".srew/.trew siblings; giving either option reads no sibling reward file)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd.add_option("--trans-rewards", options.trans_rewards,
                 "PRISM transition rewards file (.trew); repeatable, see --state-rewards")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd.add_flag("--sum-duplicates", options.sum_duplicates,
               "add up duplicate (i, j) transitions, as PRISM does, instead of refusing them");
  cmd.add_option("--row-tolerance", options.row_tolerance, "allowed |row sum - 1| (default 1e-9)")
      ->check(real_in(0, 1));
}

namespace {

/// The model of a load, its errors printed (and its warnings too, unless `warnings` takes them).
std::optional<models::Dtmc> reported(models::LoadResult result,
                                     std::vector<models::FileIssue>* warnings) {
  for (const auto& issue : result.issues) {
    if (issue.severity == models::FileIssue::Severity::warning && warnings != nullptr)
      warnings->push_back(issue);
    else
      std::cerr << models::format(issue);
  }
  return std::move(result.model);
}

}  // namespace

std::optional<models::Dtmc> load_model(const ModelOptions& options,
                                       std::vector<models::FileIssue>* warnings) {
  std::filesystem::path tra = options.path;
  models::BuildOptions build;
  build.sum_duplicates = options.sum_duplicates;
  build.row_sum_tolerance = options.row_tolerance;
  if (tra.extension() == ".drn") {
    // Storm's DRN holds the labels and rewards itself: the PRISM side files do not apply.
    if (!options.lab.empty() || !options.sta.empty() || !options.state_rewards.empty() ||
        !options.trans_rewards.empty()) {
      std::cerr << options.path
                << ": error: a DRN model holds its labels and rewards; --lab, --sta, "
                   "--state-rewards and --trans-rewards apply to PRISM's .tra only\n";
      return std::nullopt;
    }
    return reported(models::load_storm_drn(tra, build), warnings);
  }
  if (!tra.has_extension() && !std::filesystem::exists(tra)) tra += ".tra";
  auto paths = models::sibling_paths(tra);
  if (!options.lab.empty()) paths.lab = options.lab;
  if (!options.sta.empty()) paths.sta = options.sta;
  if (!options.state_rewards.empty() || !options.trans_rewards.empty()) {
    paths.state_rewards.assign(options.state_rewards.begin(), options.state_rewards.end());
    paths.transition_rewards.assign(options.trans_rewards.begin(), options.trans_rewards.end());
  }
  // A file given by an option is read as given (a pipe too), even where it is a sibling's name.
  for (const auto& given : {options.lab, options.sta})
    std::erase(paths.found, std::filesystem::path(given));
  for (const auto* list : {&options.state_rewards, &options.trans_rewards})
    for (const auto& given : *list) std::erase(paths.found, std::filesystem::path(given));
  return reported(models::load_prism_explicit(paths, build), warnings);
}

}  // namespace hrisk::cli
