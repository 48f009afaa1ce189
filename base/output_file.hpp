#pragma once

// Every file hrisk writes goes through here: into a temporary beside the target, flushed,
// synced, closed and renamed over it, every step checked. A failed write leaves the old file
// as it was and is an error naming the path; it never leaves a truncated file behind.

#include <array>
#include <filesystem>
#include <optional>
#include <ostream>
#include <streambuf>
#include <string>
#include <string_view>
#include <vector>

namespace hrisk::base {

/// A file being written: an output stream into `<path>.tmp.<pid>` in the target's folder.
/// commit() makes it the target; destroyed without a commit, the temporary is removed and the
/// target is untouched. A target that exists and is not a regular file (a device such as
/// /dev/null or /dev/full, a pipe) is written in place; a symbolic link is followed.
class OutputFile : public std::ostream {
 public:
  explicit OutputFile(std::filesystem::path path);
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile() override;

  /// Flushes, syncs, closes and renames the temporary over the target. On any failure (of the
  /// open, a write, the sync, the close or the rename) the temporary is removed and the message
  /// is returned: "PATH: error: cannot write: <strerror>".
  [[nodiscard]] std::optional<std::string> commit();

  /// The target, as given.
  const std::filesystem::path& path() const { return path_; }

 private:
  /// The stream's buffer over a POSIX descriptor; the first failed write's errno is kept.
  class Buffer : public std::streambuf {
   public:
    Buffer();
    int fd = -1;
    int error = 0;
    bool drain();

   protected:
    int_type overflow(int_type c) override;
    int sync() override;

   private:
    std::array<char, 1 << 16> bytes_{};
  };

  void discard();
  std::string message(int error_number) const;

  std::filesystem::path path_;       ///< as given (messages)
  std::filesystem::path target_;     ///< symbolic links followed
  std::filesystem::path temporary_;  ///< empty: writing the target in place
  Buffer buffer_;
  bool done_ = false;
};

/// Writes `text` to `path` as OutputFile does; the error message, or null.
[[nodiscard]] std::optional<std::string> write_file(const std::filesystem::path& path,
                                                    std::string_view text);

/// `<target>.tmp.<pid><suffix>`, beside `target`: for a file another program writes (a plot:
/// `suffix` keeps the extension it reads the format from), then commit_temporary().
std::filesystem::path temporary_path(const std::filesystem::path& target,
                                     std::string_view suffix = "");

/// Syncs the finished file `temporary` and renames it over `target`; on failure removes it
/// and returns "TARGET: error: cannot write: <strerror>".
[[nodiscard]] std::optional<std::string> commit_temporary(const std::filesystem::path& temporary,
                                                          const std::filesystem::path& target);

/// Whether `a` and `b` name the same file: std::filesystem::equivalent when both exist, else
/// their absolute, lexically normal forms are equal.
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

/// Refuses an output that is one of the inputs (a device or a pipe may be both):
/// "OUTPUT: error: the output is the input INPUT; write to another path", or null.
[[nodiscard]] std::optional<std::string> output_is_input(
    const std::filesystem::path& output, const std::vector<std::filesystem::path>& inputs);

/// The files beside `stem` (a path without its extension) named the stem, optional digits and
/// one of `extensions`: a model's siblings, which its readers open (die with .lab, .srew:
/// die.lab, die1.srew). Empty when the folder cannot be read.
std::vector<std::filesystem::path> sibling_files(const std::filesystem::path& stem,
                                                 const std::vector<std::string>& extensions);

}  // namespace hrisk::base
