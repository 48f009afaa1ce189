#include "cli/scripts.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "base/output_file.hpp"

namespace hrisk::cli {

namespace fs = std::filesystem;

std::string find_script(const std::string& name) {
  std::vector<fs::path> candidates;
  if (const char* dir = std::getenv("HRISK_SCRIPTS_DIR")) candidates.emplace_back(dir);
#ifdef HRISK_SCRIPTS_DIR
  candidates.emplace_back(HRISK_SCRIPTS_DIR);
#endif
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    candidates.push_back(exe.parent_path() / "../scripts");
    candidates.push_back(exe.parent_path() / "../../scripts");
    candidates.push_back(exe.parent_path() / "../share/hrisk/scripts");  // installed
  }
  for (const fs::path& d : candidates)
    if (fs::exists(d / name)) return (d / name).string();
  return {};
}

std::string python_interpreter() {
  if (const char* p = std::getenv("HRISK_PYTHON")) return p;
  if (fs::exists("/usr/bin/python3")) return "/usr/bin/python3";
  return "python3";
}

int run_program(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return 127;
  if (pid == 0) {
    execvp(args[0], args.data());
    _exit(127);
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return 127;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

std::optional<std::string> draw_plot(const std::string& script_name, const fs::path& target,
                                     const std::vector<std::string>& before,
                                     const std::vector<std::string>& after) {
  const std::string where = target.string() + ": error: ";
  const std::string script = find_script(script_name);
  if (script.empty()) return "error: scripts/" + script_name + " not found (set HRISK_SCRIPTS_DIR)";
  // The target is replaced by a rename: a folder or a device (/dev/full) there is not a plot.
  std::error_code ec;
  const auto status = fs::status(target, ec);
  if (fs::is_directory(status)) return where + "cannot write the plot: it is a folder";
  if (fs::exists(status) && !fs::is_regular_file(status))
    return where + "cannot write the plot: not a regular file";
  // Whether the temporary can be made at all, before the script runs: the reason from the
  // system, not a Python traceback.
  const fs::path temporary = base::temporary_path(target, target.extension().string());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) return where + "cannot write the plot: " + std::strerror(errno);
  ::close(fd);
  std::vector<std::string> argv{python_interpreter(), script};
  argv.insert(argv.end(), before.begin(), before.end());
  argv.push_back(temporary.string());
  argv.insert(argv.end(), after.begin(), after.end());
  const int rc = run_program(argv);
  if (rc != 0) {
    fs::remove(temporary, ec);
    switch (rc) {
      case 3:
        return "error: the plot needs Python 3 with matplotlib, which " + argv[0] +
               " cannot import (Debian: python3-matplotlib; or set HRISK_PYTHON)";
      case 4: return "error: the plot could not be written to " + target.string();
      case 5:
        return where + "the plot's format is its extension, and " +
               (target.extension().empty() ? std::string("it has none")
                                           : "'" + target.extension().string() + "' is none") +
               " (use .png, .svg or .pdf)";
      case 127: return "error: cannot run " + argv[0] + " (set HRISK_PYTHON)";
      default:
        return "error: the plot script " + script_name + " failed (exit " + std::to_string(rc) +
               ")";
    }
  }
  if (auto e = base::commit_temporary(temporary, target)) return *e;
  return std::nullopt;
}

}  // namespace hrisk::cli
