#include "base/mapped_file.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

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

std::optional<std::string> MappedFile::open(const std::filesystem::path& path, Access access) {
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
  int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) {
    error_number_ = errno;
    return std::string("cannot open: ") + std::strerror(error_number_);
  }
  struct stat st {};
  if (fstat(fd, &st) != 0) {
    error_number_ = errno;
    ::close(fd);
    return std::string("cannot read: ") + std::strerror(error_number_);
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
  // A pipe, a device, a file whose size stat does not know (/proc), or a failed mmap: read
  // it all. The buffer grows geometrically (a pipe does not tell its length).
  std::size_t used = 0;
  buffer_.resize(S_ISREG(st.st_mode) && st.st_size > 0 ? static_cast<std::size_t>(st.st_size) + 1
                                                       : std::size_t{1} << 16);
  while (true) {
    if (used == buffer_.size()) buffer_.resize(buffer_.size() * 2);
    const ssize_t got = ::read(fd, buffer_.data() + used, buffer_.size() - used);
    if (got == 0) break;
    if (got < 0) {
      if (errno == EINTR) continue;
      error_number_ = errno;
      ::close(fd);
      std::string().swap(buffer_);
      return std::string("cannot read: ") + std::strerror(error_number_);
    }
    used += static_cast<std::size_t>(got);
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
