#pragma once

// PRISM's reward files (.srew, .trew), as PRISM 4.10 writes them (see
// tests/checker/data/prism-rewards/README.md):
//
//   # Reward structure "coin_flips"      (just `# Reward structure` when unnamed)
//   # State rewards                      (or `# Transition rewards`)
//   13 7                                 states, entries that follow
//   0 1                                  .srew: STATE REWARD; .trew: SOURCE TARGET REWARD
//
// Zero rewards are not written. hrisk checks what PRISM skips (the header's counts,
// duplicates, transitions the model does not have) and reports each error by file and line.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "models/detail/text_input.hpp"
#include "models/dtmc.hpp"

namespace hrisk::models::detail {

/// One reward file: the structure's name and where it is written, and the rewards (one per
/// state, or one per stored transition of the model's CSR, zero where the file has none).
struct RewardFile {
  std::optional<std::string> name;  // none: an unnamed structure
  std::size_t name_line = 0;
  std::vector<double> values;
};

/// Reads a `.srew` for a model of `num_states` states; false (errors reported) if bad.
bool read_state_rewards(std::string_view text, std::size_t num_states, Reporter& r,
                        RewardFile& out);

/// Reads a `.trew` against the model's transitions: every entry must be one of them.
bool read_transition_rewards(std::string_view text, const TransitionMatrix& transitions,
                             Reporter& r, RewardFile& out);

/// Adds the reward structures of `state_files` and `transition_files` to `model`: the i-th
/// file of each list together make structure i (PRISM's -importstaterewards and
/// -importtransrewards), named by their headers. False (errors in `issues`) if any is bad.
/// Files among `found` (found beside the model, not given) are read only if regular files.
bool attach_reward_files(const std::vector<std::filesystem::path>& state_files,
                         const std::vector<std::filesystem::path>& transition_files, Dtmc& model,
                         std::vector<FileIssue>& issues,
                         const std::vector<std::filesystem::path>& found = {});

}  // namespace hrisk::models::detail
