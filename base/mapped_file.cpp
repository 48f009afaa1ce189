#include "base/mapped_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <mutex>

namespace hrisk::base {

namespace {

// The live mappings, for the SIGBUS handler: a fixed table of slots, each claimed by a
// compare-and-swap and published by its state, so that the handler reads it without a lock
// (nothing but lock-free atomics, memcpy, write and _exit run inside it).
constexpr std::size_t kSlots = 64;
constexpr std::size_t kPathBytes = 1024;

enum SlotState : int { free_slot = 0, claimed = 1, live = 2 };

struct Slot {
  std::atomic<int> state{free_slot};
  std::atomic<std::uintptr_t> begin{0};
  std::atomic<std::size_t> bytes{0};  ///< the mapping's length, whole pages
  std::size_t path_length = 0;
  char path[kPathBytes] = {};
};
static_assert(std::atomic<int>::is_always_lock_free &&
              std::atomic<std::uintptr_t>::is_always_lock_free &&
              std::atomic<std::size_t>::is_always_lock_free);

Slot g_slots[kSlots];
struct sigaction g_previous {};

void on_sigbus(int signal, siginfo_t* info, void* /*context*/) {
  const auto address = reinterpret_cast<std::uintptr_t>(info->si_addr);
  if (info->si_code > 0) {  // raised by the kernel for an access, not sent by kill(2)
    for (Slot& slot : g_slots) {
      if (slot.state.load(std::memory_order_acquire) != live) continue;
      const std::uintptr_t begin = slot.begin.load(std::memory_order_relaxed);
      if (address < begin || address - begin >= slot.bytes.load(std::memory_order_relaxed))
        continue;
      static constexpr char what[] =
          ": error: the file changed (was truncated) while it was read\n";
      char line[kPathBytes + sizeof what];
      std::memcpy(line, slot.path, slot.path_length);
      std::memcpy(line + slot.path_length, what, sizeof what - 1);
      const ssize_t ignored = ::write(STDERR_FILENO, line, slot.path_length + sizeof what - 1);
      (void)ignored;
      _exit(1);
    }
  }
  // Not a mapped file's: the action from before. Returning re-runs the faulting access, which
  // faults again under it; a signal sent by kill(2) is raised again.
  sigaction(signal, &g_previous, nullptr);
  if (info->si_code <= 0) raise(signal);
}

void install_sigbus_handler() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction action {};
    action.sa_sigaction = &on_sigbus;
    action.sa_flags = SA_SIGINFO | SA_ONSTACK;
    sigemptyset(&action.sa_mask);
    sigaction(SIGBUS, &action, &g_previous);
  });
}

/// Enters [begin, begin + bytes) of `path` into the registry; its slot, or -1 if all are taken.
int register_mapping(const void* begin, std::size_t bytes, const std::string& path) {
  install_sigbus_handler();
  for (std::size_t i = 0; i < kSlots; ++i) {
    Slot& slot = g_slots[i];
    int expected = free_slot;
    if (!slot.state.compare_exchange_strong(expected, claimed, std::memory_order_acquire)) continue;
    const long page = sysconf(_SC_PAGESIZE);
    const auto page_bytes = static_cast<std::size_t>(page > 0 ? page : 4096);
    slot.begin.store(reinterpret_cast<std::uintptr_t>(begin), std::memory_order_relaxed);
    slot.bytes.store((bytes + page_bytes - 1) / page_bytes * page_bytes, std::memory_order_relaxed);
    slot.path_length = std::min(path.size(), kPathBytes);
    std::memcpy(slot.path, path.data(), slot.path_length);
    slot.state.store(live, std::memory_order_release);
    return static_cast<int>(i);
  }
  return -1;
}

void unregister_mapping(int index) {
  if (index < 0) return;
  g_slots[index].state.store(claimed, std::memory_order_release);
  g_slots[index].state.store(free_slot, std::memory_order_release);
}

}  // namespace

MappedFile::~MappedFile() { close(); }

void MappedFile::close() {
  unregister_mapping(slot_);
  slot_ = -1;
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

/// Why a file of `mode` is not read: neither a regular file nor a pipe, or (`regular_only`, a
/// file found rather than given) not a regular file.
std::string not_readable(mode_t mode, bool regular_only) {
  if (!regular_only) return std::string("not a regular file or a pipe (") + kind_of(mode) + ")";
  return std::string("not a regular file (") + (S_ISFIFO(mode) ? "a pipe" : kind_of(mode)) +
         "); a file found beside the model is read only when it is a regular file (name it "
         "explicitly to read a pipe)";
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
    std::error_code link_ec;
    if (std::filesystem::is_symlink(std::filesystem::symlink_status(path, link_ec))) {
      // The name is there (ls shows it): say why it does not open.
      if (error_number_ == ELOOP)
        return "cannot open: a symbolic link that loops (too many levels of symbolic links)";
      const auto target = std::filesystem::read_symlink(path, link_ec);
      return "cannot open: a symbolic link to a missing file" +
             (link_ec ? std::string() : " (" + target.string() + ")");
    }
    if (ec && error_number_ != ENOENT)
      return std::string("cannot open: ") + std::strerror(error_number_);
    return "cannot open: no such file";
  }
  if (std::filesystem::is_directory(status)) {
    error_number_ = EISDIR;
    return "is a directory, expected a file";
  }
  // Decided before opening: opening a device may itself do something (a tape rewinds, a
  // watchdog arms), and reading /dev/zero never ends.
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) &&
      (limits.regular_only || !S_ISFIFO(st.st_mode))) {
    error_number_ = EINVAL;
    return not_readable(st.st_mode, limits.regular_only);
  }
  // O_NONBLOCK where only a regular file will do: a FIFO put in its place since the stat would
  // block the open until a writer comes (never, for a stray mkfifo). It changes nothing for a
  // regular file.
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | (limits.regular_only ? O_NONBLOCK : 0));
  if (fd < 0) {
    error_number_ = errno;
    return std::string("cannot open: ") + std::strerror(error_number_);
  }
  if (fstat(fd, &st) != 0) {
    error_number_ = errno;
    ::close(fd);
    return std::string("cannot read: ") + std::strerror(error_number_);
  }
  if (!S_ISREG(st.st_mode) && (limits.regular_only || !S_ISFIFO(st.st_mode))) {
    error_number_ = EINVAL;  // replaced since the stat above
    ::close(fd);
    return not_readable(st.st_mode, limits.regular_only);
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
    // A mapping the SIGBUS handler does not know is not kept (a truncation would crash): with
    // all its slots taken, the file is read instead.
    const int slot = p == MAP_FAILED ? -1 : register_mapping(p, size, path.string());
    if (p != MAP_FAILED && slot < 0) munmap(p, size);
    if (slot >= 0) {
      if (access == Access::sequential) madvise(p, size, MADV_SEQUENTIAL);
      ::close(fd);
      data_ = static_cast<const char*>(p);
      size_ = size;
      mapped_ = true;
      slot_ = slot;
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
