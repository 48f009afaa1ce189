#include "base/mapped_file.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>

namespace hrisk::base {

MappedFile::~MappedFile() { close(); }

void MappedFile::close() {
  if (mapped_ && data_ != nullptr) munmap(const_cast<char*>(data_), size_);
  data_ = nullptr;
  size_ = 0;
  mapped_ = false;
  std::string().swap(buffer_);
}

namespace {

/// What kind of file `mode` is, for the refusal of what is neither a regular file nor a pipe.
const char* kind_of(mode_t mode) {
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISDIR(mode)) return "a directory";
  return "an unknown kind of file";
}

std::string too_long(std::size_t limit, bool pipe) {
  return std::string("the ") + (pipe ? "pipe gives" : "file holds") + " more than " +
         byte_limit_text(limit) + ", the limit for this input; is it the right file?";
}

}  // namespace

std::string byte_limit_text(std::size_t bytes) {
  constexpr std::size_t mib = std::size_t{1} << 20, gib = std::size_t{1} << 30;
  if (bytes >= gib && bytes % gib == 0) return std::to_string(bytes / gib) + " GiB";
  if (bytes >= mib && bytes % mib == 0) return std::to_string(bytes / mib) + " MiB";
  return std::to_string(bytes) + " bytes";
}

std::optional<std::string> MappedFile::open(const std::filesystem::path& path, Access access,
                                            ReadLimits limits) {
  close();
  error_number_ = 0;
  std::error_code ec;
  auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    error_number_ = ec ? ec.value() : ENOENT;
    return "cannot open: no such file";
  }
  if (std::filesystem::is_directory(status)) {
    error_number_ = EISDIR;
    return "is a directory, expected a file";
  }
  // Decided before opening: opening a device may itself do something (a tape rewinds, a
  // watchdog arms), and reading /dev/zero never ends.
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode)) {
    error_number_ = EINVAL;
    return std::string("not a regular file or a pipe (") + kind_of(st.st_mode) + ")";
  }
  int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) {
    error_number_ = errno;
    return std::string("cannot open: ") + std::strerror(error_number_);
  }
  if (fstat(fd, &st) != 0) {
    error_number_ = errno;
    ::close(fd);
    return std::string("cannot read: ") + std::strerror(error_number_);
  }
  if (!S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode)) {  // replaced since the stat above
    error_number_ = EINVAL;
    ::close(fd);
    return std::string("not a regular file or a pipe (") + kind_of(st.st_mode) + ")";
  }
  const bool pipe = S_ISFIFO(st.st_mode);
  if (!pipe && limits.max_bytes > 0 && static_cast<std::size_t>(st.st_size) > limits.max_bytes) {
    error_number_ = EFBIG;
    ::close(fd);
    return too_long(limits.max_bytes, false);
  }
  if (S_ISREG(st.st_mode) && st.st_size > 0) {
    const auto size = static_cast<std::size_t>(st.st_size);
    const int flags = access == Access::in_place ? MAP_PRIVATE | MAP_POPULATE : MAP_PRIVATE;
    void* p = mmap(nullptr, size, PROT_READ, flags, fd, 0);
    if (p != MAP_FAILED) {
      if (access == Access::sequential) madvise(p, size, MADV_SEQUENTIAL);
      ::close(fd);
      data_ = static_cast<const char*>(p);
      size_ = size;
      mapped_ = true;
      return std::nullopt;
    }
  }
  // A pipe, a file whose size stat does not know (/proc), or a failed mmap: read it all, up
  // to the cap. The buffer grows geometrically (a pipe does not tell its length).
  std::size_t cap = limits.max_bytes;
  if (pipe && limits.max_stream_bytes > 0 && (cap == 0 || limits.max_stream_bytes < cap))
    cap = limits.max_stream_bytes;
  std::size_t used = 0;
  buffer_.resize(S_ISREG(st.st_mode) && st.st_size > 0 ? static_cast<std::size_t>(st.st_size) + 1
                                                       : std::size_t{1} << 16);
  while (true) {
    if (used == buffer_.size()) {
      std::size_t grown = buffer_.size() * 2;
      if (cap > 0) grown = std::min(grown, cap + 1);
      buffer_.resize(grown);
    }
    const ssize_t got = ::read(fd, buffer_.data() + used, buffer_.size() - used);
    if (got == 0) break;
    if (got < 0) {
      if (errno == EINTR) continue;
      error_number_ = errno;
      ::close(fd);
      std::string().swap(buffer_);
      return std::string("cannot read: ") + std::strerror(error_number_);
    }
    const bool first = used == 0;
    used += static_cast<std::size_t>(got);
    // A first byte that cannot start the format: the parser's error is on the first line,
    // which this block holds (or begins); the rest of the stream does not matter.
    if (first && limits.can_start != nullptr && !limits.can_start(buffer_[0])) break;
    if (cap > 0 && used > cap) {
      error_number_ = EFBIG;
      ::close(fd);
      std::string().swap(buffer_);
      return too_long(cap, pipe);
    }
  }
  ::close(fd);
  buffer_.resize(used);
  data_ = buffer_.data();
  size_ = used;
  return std::nullopt;
}

void advise_huge_pages(void* p, std::size_t bytes) {
  constexpr std::uintptr_t huge = std::uintptr_t{2} << 20;
  const auto begin = (reinterpret_cast<std::uintptr_t>(p) + huge - 1) / huge * huge;
  const auto end = (reinterpret_cast<std::uintptr_t>(p) + bytes) / huge * huge;
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

}  // namespace hrisk::base
