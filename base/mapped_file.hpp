#pragma once

// A read-only view of a whole input file, shared by the model file readers and the
// abstraction file loader (abstraction/abstraction_file.cpp): the one mmap wrapper.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace hrisk::base {

/// What may be read: caps on the size, and a check of a pipe's first byte.
struct ReadLimits {
  /// A file or pipe longer than this is refused (0: no cap). For inputs that are copied
  /// into memory whole (YAML, JSON, trajectories).
  std::size_t max_bytes = 0;
  /// A pipe is read into memory; one longer than this is refused (0: no cap). The model
  /// readers pass the model's memory limit: a buffer beyond it could not hold the model.
  std::size_t max_stream_bytes = 0;
  /// Whether `c` can be the first byte of the format: a pipe whose first byte cannot is read
  /// no further than its first block, so that the parser reports the bad first line at once
  /// instead of after gigabytes (`cat /dev/zero |`). Null: no check.
  bool (*can_start)(char c) = nullptr;
  /// Only a regular file is read (a file found rather than given: a model's siblings). It is
  /// opened without blocking, so that a FIFO named like one (no writer) is refused at once
  /// instead of waiting forever.
  bool regular_only = false;
};

/// The bytes of a file: mmap for regular files (no copy, and no read of bytes nobody looks
/// at, so a 2 GB garbage file costs nothing beyond its first bad line); read into a buffer
/// for pipes (and where stat knows no size, /proc files, or mmap fails). Anything else (a
/// character device such as /dev/zero, a socket, a block device) is refused at once.
///
/// A mapped file truncated by another process while it is read would raise SIGBUS where the
/// reader touches a page that is gone: the first mapping installs a SIGBUS handler that, for an
/// address inside a live mapping, writes "PATH: error: the file changed (was truncated) while
/// it was read" to stderr and exits with status 1; any other SIGBUS keeps the action it had
/// before (the default: a crash). docs/reliability.md, "A file truncated while it is read".
class MappedFile {
 public:
  MappedFile() = default;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile();

  /// How the bytes will be read: once from front to back (the text readers: the kernel reads
  /// ahead further and drops pages behind sooner), or in place, anywhere, for as long as the
  /// file is open (an abstraction file's tables: pre-faulted, since touching fresh memory
  /// costs far more than reading the page cache).
  enum class Access { sequential, in_place };

  /// Opens `path`; on failure returns the message ("cannot open: no such file", "not a
  /// regular file or a pipe (a character device)", ...).
  std::optional<std::string> open(const std::filesystem::path& path,
                                  Access access = Access::sequential, ReadLimits limits = {});
  std::string_view text() const { return {data_ == nullptr ? "" : data_, size_}; }
  /// Whether text() is a mapping (page-aligned, lives until close) rather than a read buffer.
  bool mapped() const { return mapped_; }
  /// The errno of the last failed open (ENOENT for a missing file, EISDIR for a directory).
  int error_number() const { return error_number_; }

  /// Unmaps (or frees) early, before destruction.
  void close();

 private:
  const char* data_ = nullptr;
  std::size_t size_ = 0;
  bool mapped_ = false;
  int slot_ = -1;  ///< the mapping's entry in the SIGBUS handler's registry
  int error_number_ = 0;
  std::string buffer_;
};

/// Hints that [p, p + bytes) of freshly allocated anonymous memory will all be written:
/// transparent huge pages where the kernel allows them (a 120 MB CSR then costs ~60 page
/// faults instead of ~30,000; in a VM each fault is several microseconds of system time).
void advise_huge_pages(void* p, std::size_t bytes);

/// A byte count for messages: "64 MiB", "4 GiB", else "N bytes".
std::string byte_limit_text(std::size_t bytes);

}  // namespace hrisk::base
