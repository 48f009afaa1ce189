#pragma once

// Shared pieces of the libFuzzer harnesses (docs/reliability.md).

#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

namespace hrisk::fuzz {

/// An in-memory file (memfd) that a reader taking a path opens as /proc/self/fd/N: one per
/// harness, rewritten for each input, so that no input costs a file system round trip.
class MemFile {
 public:
  explicit MemFile(const char* name) {
    fd_ = ::memfd_create(name, MFD_CLOEXEC);
    if (fd_ < 0) {
      std::perror("memfd_create");
      std::abort();
    }
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  MemFile(const MemFile&) = delete;
  MemFile& operator=(const MemFile&) = delete;
  ~MemFile() { ::close(fd_); }

  /// Replaces the contents with `bytes`; returns the path to open.
  const std::string& write(std::string_view bytes) {
    if (::ftruncate(fd_, 0) != 0) fail("ftruncate");
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n =
          ::pwrite(fd_, bytes.data() + done, bytes.size() - done, static_cast<off_t>(done));
      if (n <= 0) fail("pwrite");
      done += static_cast<std::size_t>(n);
    }
    return path_;
  }
  const std::string& path() const { return path_; }

 private:
  [[noreturn]] static void fail(const char* what) {
    std::perror(what);
    std::abort();
  }
  int fd_ = -1;
  std::string path_;
};

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Model readers refuse a header whose model would need more than this (BuildOptions::
/// memory_limit), well below the -rss_limit_mb=2048 that scripts/fuzz.sh gives libFuzzer.
inline constexpr std::size_t kModelMemoryLimit = std::size_t{256} << 20;

}  // namespace hrisk::fuzz
