// hrisk: probabilistic model checking of DTMCs, and human-robot collision prediction.
#include <cstdio>
#include <exception>
#include <iostream>
#include <new>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/commands.hpp"
#include "hrisk/version.hpp"

namespace {

/// What was printed must have been written: a full device or a closed pipe on stdout is an
/// error, not a silent success (the numbers a caller reads would be missing, or the help
/// text a script captures). `code`: the exit code so far; the result is non-zero on failure.
int checked_stdout(int code) {
  std::cout.flush();
  if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::fprintf(stderr,
                 "hrisk: error: cannot write the output to stdout (a full device or a "
                 "closed pipe?)\n");
    return code != 0 ? code : 1;
  }
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hrisk: a probabilistic model checker for human-robot collision risk"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("hrisk ") + hrisk::version_string);
  int exit_code = 0;
  hrisk::cli::register_info(app, exit_code);
  hrisk::cli::register_export(app, exit_code);
  hrisk::cli::register_check(app, exit_code);
  hrisk::cli::register_fit(app, exit_code);
  hrisk::cli::register_simulate_trajectories(app, exit_code);
  hrisk::cli::register_abstract(app, exit_code);
  hrisk::cli::register_validate(app, exit_code);
  hrisk::cli::register_predict(app, exit_code);
  hrisk::cli::register_monitor(app, exit_code);
  hrisk::cli::register_simulate(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version print to stdout and "succeed": only if the text got there.
    return checked_stdout(app.exit(e));
  } catch (const std::bad_alloc&) {
    // Work sized from the input is estimated and refused before allocating where hrisk knows
    // how; this is the last line of defence, never a crash.
    std::fprintf(stderr, "hrisk: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hrisk: internal error: %s\n", e.what());
    return 1;
  } catch (...) {
    std::fprintf(stderr, "hrisk: internal error: an unknown exception\n");
    return 1;
  }
  return checked_stdout(exit_code);
}
