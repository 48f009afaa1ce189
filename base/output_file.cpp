#include "base/output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

namespace hrisk::base {

namespace fs = std::filesystem;

namespace {

std::string cannot_write(const fs::path& path, int error_number) {
  return path.string() + ": error: cannot write: " + std::strerror(error_number);
}

/// Best effort: the rename is durable once the folder's entry is on disk. A folder that cannot
/// be synced (some network file systems) does not make the written file wrong.
void sync_folder(const fs::path& file) {
  const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace

OutputFile::Buffer::Buffer() { setp(bytes_.data(), bytes_.data() + bytes_.size()); }

bool OutputFile::Buffer::drain() {
  const char* p = pbase();
  std::size_t left = static_cast<std::size_t>(pptr() - pbase());
  setp(bytes_.data(), bytes_.data() + bytes_.size());
  if (error != 0) return false;
  if (fd < 0) {
    error = EBADF;
    return false;
  }
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error = n < 0 ? errno : EIO;
      return false;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return true;
}

OutputFile::Buffer::int_type OutputFile::Buffer::overflow(int_type c) {
  if (!drain()) return traits_type::eof();
  if (!traits_type::eq_int_type(c, traits_type::eof())) {
    *pptr() = traits_type::to_char_type(c);
    pbump(1);
  }
  return traits_type::not_eof(c);
}

int OutputFile::Buffer::sync() { return drain() ? 0 : -1; }

OutputFile::OutputFile(fs::path path) : std::ostream(nullptr), path_(std::move(path)) {
  rdbuf(&buffer_);
  target_ = path_;
  std::error_code ec;
  if (fs::is_symlink(target_, ec)) {
    const fs::path resolved = fs::canonical(target_, ec);
    if (!ec) target_ = resolved;
  }
  struct stat st {};
  const bool exists = ::stat(target_.c_str(), &st) == 0;
  if (exists && S_ISDIR(st.st_mode)) {
    buffer_.error = EISDIR;
  } else if (exists && !S_ISREG(st.st_mode)) {
    // A device or a pipe: there is nothing to replace, and renaming over /dev/full would
    // replace the device itself.
    buffer_.fd = ::open(target_.c_str(), O_WRONLY | O_CLOEXEC);
    if (buffer_.fd < 0) buffer_.error = errno;
  } else {
    temporary_ = temporary_path(target_);
    for (int attempt = 0; attempt < 2 && buffer_.fd < 0; ++attempt) {
      buffer_.fd = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      if (buffer_.fd < 0 && errno == EEXIST && attempt == 0) {
        ::unlink(temporary_.c_str());  // left by an earlier process of the same id
        continue;
      }
      if (buffer_.fd < 0) buffer_.error = errno;
    }
    // The replacement keeps the permissions of the file it replaces.
    if (buffer_.fd >= 0 && exists) (void)::fchmod(buffer_.fd, st.st_mode & 07777);
  }
  if (buffer_.error != 0) setstate(std::ios::badbit);
}

OutputFile::~OutputFile() {
  if (!done_) discard();
}

std::string OutputFile::message(int error_number) const {
  return cannot_write(path_, error_number);
}

void OutputFile::discard() {
  done_ = true;
  if (buffer_.fd >= 0) ::close(buffer_.fd);
  buffer_.fd = -1;
  if (!temporary_.empty()) ::unlink(temporary_.c_str());
}

std::optional<std::string> OutputFile::commit() {
  if (done_) return message(EBADF);
  const bool drained = buffer_.drain();
  int error = buffer_.error != 0 ? buffer_.error : (!drained || bad()) ? EIO : 0;
  if (error == 0 && !temporary_.empty() && ::fsync(buffer_.fd) != 0) error = errno;
  if (error == 0) {
    const int fd = std::exchange(buffer_.fd, -1);
    if (::close(fd) != 0) error = errno;
  }
  if (error == 0 && !temporary_.empty() && ::rename(temporary_.c_str(), target_.c_str()) != 0)
    error = errno;
  if (error != 0) {
    discard();
    setstate(std::ios::badbit);
    return message(error);
  }
  done_ = true;
  if (!temporary_.empty()) sync_folder(target_);
  return std::nullopt;
}

std::optional<std::string> write_file(const fs::path& path, std::string_view text) {
  OutputFile out(path);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  return out.commit();
}

fs::path temporary_path(const fs::path& target, std::string_view suffix) {
  fs::path p = target;
  p += ".tmp." + std::to_string(::getpid());
  p += std::string(suffix);
  return p;
}

std::optional<std::string> commit_temporary(const fs::path& temporary, const fs::path& target) {
  int error = 0;
  const int fd = ::open(temporary.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    error = errno;
  } else {
    if (::fsync(fd) != 0) error = errno;
    if (::close(fd) != 0 && error == 0) error = errno;
  }
  if (error == 0 && ::rename(temporary.c_str(), target.c_str()) != 0) error = errno;
  if (error != 0) {
    ::unlink(temporary.c_str());
    return cannot_write(target, error);
  }
  sync_folder(target);
  return std::nullopt;
}

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) {
    const bool same = fs::equivalent(a, b, ec);
    if (!ec) return same;
  }
  const fs::path x = fs::absolute(a, ec).lexically_normal();
  const fs::path y = fs::absolute(b, ec).lexically_normal();
  return x == y;
}

std::optional<std::string> output_is_input(const fs::path& output,
                                           const std::vector<fs::path>& inputs) {
  std::error_code ec;
  const fs::file_status status = fs::status(output, ec);
  if (!ec && fs::exists(status) && !fs::is_regular_file(status)) return std::nullopt;
  for (const fs::path& input : inputs)
    if (!input.empty() && same_file(output, input))
      return output.string() + ": error: the output is the input " + input.string() +
             "; write to another path";
  return std::nullopt;
}

std::vector<fs::path> sibling_files(const fs::path& stem,
                                    const std::vector<std::string>& extensions) {
  std::vector<fs::path> files;
  const fs::path dir = stem.parent_path().empty() ? fs::path(".") : stem.parent_path();
  const std::string name = stem.filename().string();
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path entry = it->path().filename();
    const std::string base = entry.stem().string();
    if (base.compare(0, name.size(), name) != 0 ||
        std::find(extensions.begin(), extensions.end(), entry.extension().string()) ==
            extensions.end())
      continue;
    if (std::all_of(base.begin() + static_cast<std::ptrdiff_t>(name.size()), base.end(),
                    [](char c) { return c >= '0' && c <= '9'; }))
      files.push_back(stem.parent_path() / entry);
  }
  return files;
}

}  // namespace hrisk::base
