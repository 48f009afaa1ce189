#pragma once

// A small valid .tra for the harnesses of the files that sit beside one (.lab, .sta, rewards).

#include <string_view>

namespace hrisk::fuzz {

/// Four states, a deadlock-free chain with a branch and self-loops.
inline constexpr std::string_view kSmallTra =
    "4 6\n"
    "0 1 0.5\n"
    "0 2 0.5\n"
    "1 1 1\n"
    "2 0 0.25\n"
    "2 3 0.75\n"
    "3 3 1\n";

}  // namespace hrisk::fuzz
