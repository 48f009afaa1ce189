#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "models/prism_explicit.hpp"

namespace hrisk::models {

/// Loads a DTMC in Storm's explicit DRN format (`storm --exportbuild model.drn`):
///   @type: DTMC / @parameters / @reward_models / @nr_states N / @nr_choices N / @model,
///   then per state `state i [r1, r2] label…` with one `action 0 [r1, r2]` and
///   `target : probability` lines. Initial states are those labelled `init`. The reward
///   models (named by the line after @reward_models; unnamed past its names) become reward
///   structures: a state's `[...]` its state rewards, its action's `[...]` a transition reward
///   on each of its transitions (Storm's state-action reward; the same in every DTMC
///   semantics). Valuations are skipped; parametric models (non-empty @parameters) are
///   refused. Never throws on bad input.
LoadResult load_storm_drn(const std::filesystem::path& path, const BuildOptions& options = {});

/// Writes `model` as DRN (labels on the state lines, `init` included; probabilities in the
/// shortest round-trip form), with its reward structures as Storm writes reward models
/// (unnamed ones as `rew0`, `rew1`, ... unless none is named). Returns the error message on
/// I/O failure, or when a structure gives the transitions of one state different rewards
/// (DRN has one reward per state and action).
std::optional<std::string> save_storm_drn(const Dtmc& model, const std::filesystem::path& path);

}  // namespace hrisk::models
