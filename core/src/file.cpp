// SPDX-License-Identifier: MIT
#include "signts/core/file.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "temporary_registry.hpp"

namespace signts::core {
namespace {
Error io_error(const std::string& path, const std::string& what) {
  const int saved = errno;
  Error e(ErrorCode::Io, what + ": " + std::strerror(saved));
  e.file = path;
  e.os_errno = saved;
  return e;
}
}  // namespace

Result<std::vector<std::uint8_t>> read_file(const std::string& path) {
  std::FILE* f = path == "-" ? stdin : std::fopen(path.c_str(), "rb");
  if (f == nullptr) return io_error(path, "cannot open");
  std::vector<std::uint8_t> out;
  // A regular file is read into memory of its size: growing the vector by
  // doubling would touch (and fault in) twice the pages and copy each byte again.
  struct stat st {};
  if (::fstat(::fileno(f), &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0)
    out.reserve(static_cast<std::size_t>(st.st_size));
  std::uint8_t buf[1 << 16];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.insert(out.end(), buf, buf + n);
  const bool bad = std::ferror(f) != 0;
  if (f != stdin) std::fclose(f);
  if (bad) return io_error(path, "read failed");
  return out;
}

Result<FileBytes> FileBytes::open(const std::string& path) {
  FileBytes f;
  if (path != "-") {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return io_error(path, "cannot open");
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
      const auto size = static_cast<std::size_t>(st.st_size);
      void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
      ::close(fd);
      if (p != MAP_FAILED) {
        f.data_ = static_cast<const std::uint8_t*>(p);
        f.size_ = size;
        f.mapped_ = true;
        return f;
      }
    } else {
      ::close(fd);
    }
  }
  SIGNTS_ASSIGN_OR_RETURN(f.read_, read_file(path));  // not mappable: read (an empty file too)
  f.data_ = f.read_.data();
  f.size_ = f.read_.size();
  return f;
}

FileBytes::FileBytes(FileBytes&& o) noexcept
    : read_(std::move(o.read_)), data_(o.data_), size_(o.size_), mapped_(o.mapped_) {
  if (!mapped_) data_ = read_.data();
  o.data_ = nullptr;
  o.size_ = 0;
  o.mapped_ = false;
}

FileBytes::~FileBytes() {
  if (mapped_) ::munmap(const_cast<std::uint8_t*>(data_), size_);
}

Result<std::string> read_text_file(const std::string& path) {
  auto bytes = read_file(path);
  if (!bytes) return bytes.error();
  return std::string(bytes->begin(), bytes->end());
}

namespace {
// The file a chain of symbolic links at `p` ends at (which may not exist yet);
// `p` itself when it is no link, or the chain is longer than 40 (a loop).
std::filesystem::path follow_links(const std::filesystem::path& p) {
  std::filesystem::path q = p;
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    if (!std::filesystem::is_symlink(std::filesystem::symlink_status(q, ec))) return q;
    const std::filesystem::path t = std::filesystem::read_symlink(q, ec);
    if (ec) return p;
    q = t.is_absolute() ? t : q.parent_path() / t;
  }
  return p;
}
}  // namespace

Result<AtomicFile> AtomicFile::create(const std::string& path) {
  if (path == "-") return AtomicFile(path, "", stdout);
  const std::filesystem::path p = follow_links(path);
  std::error_code ec;
  const auto st = std::filesystem::status(p, ec);
  if (std::filesystem::is_directory(st)) {
    errno = EISDIR;
    return io_error(path, "cannot create");
  }
  // A device, FIFO or socket (/dev/null, /dev/stdout, a named pipe) is written
  // in place: renaming a temporary onto it would replace the node itself.
  if (std::filesystem::exists(st) && !std::filesystem::is_regular_file(st)) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr) return io_error(path, "cannot open");
    return AtomicFile(path, "", f);
  }
  const std::string tmp =
      (p.parent_path() / ("." + p.filename().string() + ".tmp" + std::to_string(::getpid()))).string();
  // Registered before it exists: a SIGINT, SIGTERM or SIGHUP from here on removes it.
  detail::register_temporary(tmp.c_str());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) {
    const int saved = errno;
    detail::unregister_temporary(tmp.c_str());
    errno = saved;
    return io_error(path, "cannot create");
  }
  if (std::filesystem::is_regular_file(st))  // the file replaced keeps its mode
    ::fchmod(::fileno(f), static_cast<mode_t>(st.permissions() & std::filesystem::perms::mask));
  return AtomicFile(path, tmp, f, p.string());
}

AtomicFile::AtomicFile(AtomicFile&& o) noexcept
    : path_(std::move(o.path_)),
      tmp_(std::move(o.tmp_)),
      target_(std::move(o.target_)),
      f_(o.f_),
      committed_(o.committed_) {
  o.f_ = nullptr;
  o.committed_ = true;
}

AtomicFile::~AtomicFile() {
  if (f_ != nullptr && f_ != stdout) std::fclose(f_);  // tmp_ empty: a device, nothing to remove
  if (!committed_ && !tmp_.empty()) {
    std::remove(tmp_.c_str());
    detail::unregister_temporary(tmp_.c_str());
  }
}

Result<void> AtomicFile::write(const void* data, std::size_t size) {
  if (f_ == nullptr) return Error(ErrorCode::Io, "file already closed");
  if (size != 0 && std::fwrite(data, 1, size, f_) != size) return io_error(path_, "write failed");
  return {};
}

Result<void> AtomicFile::commit() {
  if (f_ == nullptr) return Error(ErrorCode::Io, "file already closed");
  if (f_ == stdout) {
    const bool bad = std::fflush(stdout) != 0 || std::ferror(stdout) != 0;
    f_ = nullptr;
    committed_ = true;
    if (bad) return io_error(path_, "write failed");
    return {};
  }
  const bool bad = std::fflush(f_) != 0 || std::ferror(f_) != 0;
  const bool close_bad = std::fclose(f_) != 0;
  f_ = nullptr;
  if (bad || close_bad) return io_error(path_, "write failed");
  if (tmp_.empty()) {  // a device or FIFO, written in place
    committed_ = true;
    return {};
  }
  const std::string& onto = target_.empty() ? path_ : target_;
  if (std::rename(tmp_.c_str(), onto.c_str()) != 0) return io_error(path_, "cannot rename into place");
  detail::unregister_temporary(tmp_.c_str());  // after the rename: a signal between unlinks nothing
  committed_ = true;
  return {};
}

Result<void> write_file_atomic(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  SIGNTS_ASSIGN_OR_RETURN(auto f, AtomicFile::create(path));
  SIGNTS_RETURN_IF_ERROR(f.write(bytes));
  return f.commit();
}

Result<void> write_text_atomic(const std::string& path, const std::string& text) {
  SIGNTS_ASSIGN_OR_RETURN(auto f, AtomicFile::create(path));
  SIGNTS_RETURN_IF_ERROR(f.write(text));
  return f.commit();
}

bool same_file(const std::string& a, const std::string& b) {
  if (a == "-" || b == "-" || a.empty() || b.empty()) return false;
  struct stat sa {};
  struct stat sb {};
  if (::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0)
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  std::error_code ea, eb;
  const auto pa = std::filesystem::absolute(a, ea).lexically_normal();
  const auto pb = std::filesystem::absolute(b, eb).lexically_normal();
  return !ea && !eb && pa == pb;
}

Result<void> check_output_is_not_input(const std::string& output, const std::string& input,
                                       std::string_view option) {
  if (!same_file(output, input)) return {};
  return Error(ErrorCode::InvalidArgument, "output " + output + " is the input file " + input +
                                               ": give another " + std::string(option) +
                                               " (it would be overwritten)");
}

Result<void> check_outputs_differ(const std::vector<std::pair<std::string, std::string>>& outputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i)
    for (std::size_t k = i + 1; k < outputs.size(); ++k) {
      const auto& [oa, a] = outputs[i];
      const auto& [ob, b] = outputs[k];
      if (a.empty() || b.empty()) continue;
      if ((a == "-" && b == "-") || same_file(a, b))
        return Error(ErrorCode::InvalidArgument, oa + " " + a + " and " + ob + " " + b +
                                                     " are the same file: give each output its own name");
    }
  return {};
}

bool remove_on_signal(const std::string& path, bool directory) {
  return detail::register_temporary(path.c_str(), directory);
}
void forget_on_signal(const std::string& path) { detail::unregister_temporary(path.c_str()); }

}  // namespace signts::core
