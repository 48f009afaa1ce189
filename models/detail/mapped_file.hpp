#pragma once

// A read-only view of a whole input file, shared by the model file readers.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace hrisk::models::detail {

/// The bytes of a file: mmap for regular files (no copy, and no read of bytes nobody looks
/// at, so a 2 GB garbage file costs nothing beyond its first bad line); read into a buffer
/// where mapping is impossible (pipes, character devices, /proc files, a failed mmap).
class MappedFile {
 public:
  MappedFile() = default;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile();

  /// Opens `path`; on failure returns the message ("cannot open: no such file", ...).
  std::optional<std::string> open(const std::filesystem::path& path);
  std::string_view text() const { return {data_ == nullptr ? "" : data_, size_}; }

  /// Unmaps (or frees) early, before destruction.
  void close();

 private:
  const char* data_ = nullptr;
  std::size_t size_ = 0;
  bool mapped_ = false;
  std::string buffer_;
};

/// Hints that [p, p + bytes) of freshly allocated anonymous memory will all be written:
/// transparent huge pages where the kernel allows them (a 120 MB CSR then costs ~60 page
/// faults instead of ~30,000; in a VM each fault is several microseconds of system time).
void advise_huge_pages(void* p, std::size_t bytes);

}  // namespace hrisk::models::detail
