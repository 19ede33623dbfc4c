// SPDX-License-Identifier: MIT
// FileOutput: a TS file (or standard output) through core::AtomicFile, with
// the copy path of issue 13 (decision 0011): untouched records are copied
// inside the kernel from the input file with copy_file_range(2), only the
// rewritten or inserted ones are written from memory.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <mutex>
#include <optional>
#include <system_error>
#include <thread>

#include "signts/ts/io.hpp"

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

namespace {
constexpr std::size_t kBlock = 256 * 1024;  // block path: bytes gathered per write
constexpr std::size_t kMaxPatches = 4096;   // literal stretches per extent
constexpr std::size_t kMaxPatchBytes = std::size_t{1} << 20;
// An untouched stretch this short between two rewritten records goes into
// the patch as bytes (it is in memory anyway): one pwrite instead of two.
constexpr std::size_t kMergeGap = 8 * 188;
constexpr std::size_t kBounceBytes = std::size_t{1} << 20;  // pread + pwrite fallback

// copy_file_range cannot copy between these two files (another file system
// on an old kernel, a file system without support, a kernel without the call).
bool copy_unsupported(int err) { return err == EXDEV || err == ENOSYS || err == EINVAL || err == EOPNOTSUPP; }

Error os_error(const std::string& path, const std::string& what, int err) {
  Error e(ErrorCode::Io, what + ": " + std::strerror(err));
  e.file = path;
  return e;
}
}  // namespace

// The queue of extents (an input range copied to an output offset, then the
// literal patches that lie in or after it), run in order by a writer thread
// while the engine reads on. The main side builds the current extent: a
// copy() that continues the extent at the same input-to-output shift extends
// it over the patches written since (their bytes are copied from the input,
// then overwritten by the patch: same result, one copy_file_range for
// megabytes instead of one per untouched stretch).
class FileOutput::Copier {
 public:
  Copier(int in_fd, std::uint64_t in_base, int out_fd, std::string path)
      : in_fd_(in_fd), out_fd_(out_fd), in_base_(in_base), path_(std::move(path)) {
    try {
      thread_ = std::thread([this] { run(); });
    } catch (const std::system_error&) {  // no thread: run the queue inline
      threaded_ = false;
    }
  }
  ~Copier() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  Copier(const Copier&) = delete;
  Copier& operator=(const Copier&) = delete;

  Result<void> copy(std::span<const std::uint8_t> records, std::uint64_t input_offset) {
    const std::uint64_t in = in_base_ + input_offset;
    const std::size_t size = records.size();
    if (size == 0) return {};
    const bool after_patch = !cur_.patches.empty() && patch_end() == out_pos_;
    if (cur_.len > 0) {
      const bool same_shift = in >= cur_.in && in - cur_.in == out_pos_ - cur_.out;
      if (same_shift && out_pos_ + size - cur_.out <= kExtentBytes && cur_.patches.size() < kMaxPatches &&
          cur_.bytes.size() < kMaxPatchBytes) {
        if (after_patch && size <= kMergeGap) add_patch(records);  // joins the patches around it
        cur_.len = out_pos_ + size - cur_.out;
        out_pos_ += size;
        return {};
      }
      SIGNTS_RETURN_IF_ERROR(close_extent());
    }
    // A new extent (the current job may hold patches before it).
    cur_.in = in;
    cur_.out = out_pos_;
    cur_.len = size;
    out_pos_ += size;
    return {};
  }

  Result<void> write(std::span<const std::uint8_t> records) {
    if (cur_.bytes.size() + records.size() > kMaxPatchBytes || cur_.patches.size() >= kMaxPatches)
      SIGNTS_RETURN_IF_ERROR(close_extent());
    add_patch(records);
    out_pos_ += records.size();
    return {};
  }

  // Queues the current extent and waits until everything is on file.
  Result<void> drain() {
    SIGNTS_RETURN_IF_ERROR(close_extent());
    if (!threaded_) return {};
    std::unique_lock<std::mutex> lock(m_);
    done_cv_.wait(lock, [&] { return (queue_.empty() && !busy_) || error_; });
    if (error_) return *error_;
    return {};
  }

  CopyPathStats stats() const {
    std::lock_guard<std::mutex> lock(m_);
    return stats_;
  }

 private:
  struct Patch {
    std::uint64_t out = 0;  // output offset
    std::size_t at = 0;     // in Job::bytes
    std::size_t size = 0;
  };
  struct Job {
    std::uint64_t in = 0, out = 0, len = 0;  // the extent (len 0: patches only)
    std::vector<std::uint8_t> bytes;
    std::vector<Patch> patches;
    void clear() {
      len = 0;
      bytes.clear();
      patches.clear();
    }
  };

  std::uint64_t patch_end() const { return cur_.patches.back().out + cur_.patches.back().size; }

  // Literal bytes at out_pos_ (the caller advances out_pos_ unless they are
  // also part of the extent).
  void add_patch(std::span<const std::uint8_t> b) {
    if (!cur_.patches.empty() && patch_end() == out_pos_) {
      cur_.patches.back().size += b.size();
    } else {
      cur_.patches.push_back(Patch{out_pos_, cur_.bytes.size(), b.size()});
    }
    cur_.bytes.insert(cur_.bytes.end(), b.begin(), b.end());
  }

  Result<void> close_extent() {
    if (cur_.len == 0 && cur_.patches.empty()) return {};
    if (!threaded_) {
      SIGNTS_RETURN_IF_ERROR(execute(cur_));
      cur_.clear();
      return {};
    }
    Job next;
    {
      std::unique_lock<std::mutex> lock(m_);
      done_cv_.wait(lock, [&] { return queue_.size() < kQueuedExtents || error_; });
      if (error_) return *error_;
      queue_.push_back(std::move(cur_));
      if (!spare_.empty()) {  // reuse a finished job's buffers
        next = std::move(spare_.back());
        spare_.pop_back();
      }
    }
    cv_.notify_one();
    cur_ = std::move(next);
    cur_.clear();
    return {};
  }

  void run() {
    std::unique_lock<std::mutex> lock(m_);
    for (;;) {
      cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      Job job = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
      lock.unlock();
      Result<void> r = execute(job);
      job.clear();
      lock.lock();
      busy_ = false;
      if (!r) {
        error_ = r.error();
        queue_.clear();
      }
      if (spare_.size() < kQueuedExtents) spare_.push_back(std::move(job));
      done_cv_.notify_all();
    }
  }

  // Writer side (the thread, or inline).
  Result<void> execute(const Job& job) {
    if (job.len > 0) SIGNTS_RETURN_IF_ERROR(copy_range(job.in, job.out, job.len));
    for (const Patch& p : job.patches)
      SIGNTS_RETURN_IF_ERROR(pwrite_all(job.bytes.data() + p.at, p.size, p.out));
    std::lock_guard<std::mutex> lock(m_);
    stats_.copied_bytes += job.len;
    stats_.extents += job.len > 0;
    stats_.patches += job.patches.size();
    for (const Patch& p : job.patches) stats_.literal_bytes += p.size;
    return {};
  }

  Result<void> copy_range(std::uint64_t in, std::uint64_t out, std::uint64_t len) {
    while (len > 0 && !fallback_) {
      auto off_in = static_cast<off_t>(in);
      auto off_out = static_cast<off_t>(out);
      const ssize_t n = ::copy_file_range(in_fd_, &off_in, out_fd_, &off_out, len, 0);
      if (n < 0) {
        if (errno == EINTR) continue;
        if (!copy_unsupported(errno)) return os_error(path_, "copy_file_range failed", errno);
        const int err = errno;
        std::lock_guard<std::mutex> lock(m_);
        stats_.fallback = std::string("copy_file_range: ") + std::strerror(err) + "; pread + pwrite instead";
        fallback_ = true;
        break;
      }
      if (n == 0) return short_input(in);
      in += static_cast<std::uint64_t>(n);
      out += static_cast<std::uint64_t>(n);
      len -= static_cast<std::uint64_t>(n);
    }
    if (len > 0 && !bounce_) bounce_.reset(new std::uint8_t[kBounceBytes]);
    while (len > 0) {  // the fallback: the same bytes through user space
      const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(len, kBounceBytes));
      const ssize_t n = ::pread(in_fd_, bounce_.get(), want, static_cast<off_t>(in));
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) return os_error(path_, "reading the input again failed", errno);
      if (n == 0) return short_input(in);
      SIGNTS_RETURN_IF_ERROR(pwrite_all(bounce_.get(), static_cast<std::size_t>(n), out));
      in += static_cast<std::uint64_t>(n);
      out += static_cast<std::uint64_t>(n);
      len -= static_cast<std::uint64_t>(n);
    }
    return {};
  }

  Error short_input(std::uint64_t in) const {
    return Error(ErrorCode::Io, "the input file ended at byte " + std::to_string(in) +
                                    " while being copied (was it truncated during the run?)");
  }

  Result<void> pwrite_all(const std::uint8_t* p, std::size_t size, std::uint64_t out) {
    while (size > 0) {
      const ssize_t n = ::pwrite(out_fd_, p, size, static_cast<off_t>(out));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return os_error(path_, "write failed", n < 0 ? errno : EIO);
      p += n;
      size -= static_cast<std::size_t>(n);
      out += static_cast<std::uint64_t>(n);
    }
    return {};
  }

  const int in_fd_, out_fd_;
  const std::uint64_t in_base_;
  const std::string path_;
  // Main side.
  std::uint64_t out_pos_ = 0;  // output bytes handed over so far
  Job cur_;
  bool threaded_ = true;
  // Shared (m_).
  mutable std::mutex m_;
  std::condition_variable cv_, done_cv_;
  std::deque<Job> queue_;
  std::vector<Job> spare_;
  bool busy_ = false, stop_ = false;
  std::optional<Error> error_;
  CopyPathStats stats_;
  // Writer side.
  bool fallback_ = false;
  std::unique_ptr<std::uint8_t[]> bounce_;
  std::thread thread_;
};

FileOutput::FileOutput(core::AtomicFile f) : file_(std::move(f)) {}
FileOutput::~FileOutput() = default;

Result<std::unique_ptr<FileOutput>> FileOutput::create(const std::string& path) {
  SIGNTS_ASSIGN_OR_RETURN(auto f, core::AtomicFile::create(path));
  // FileOutput gathers small writes itself (buf_): with stdio's 4 KiB buffer
  // too, each large block became two write(2)s (the buffer's fill, then the
  // rest), each a pass through the file system's write path. Standard output
  // keeps its buffering (other output may share it).
  if (std::FILE* h = f.handle(); h != nullptr && h != stdout) std::setvbuf(h, nullptr, _IONBF, 0);
  return std::unique_ptr<FileOutput>(new FileOutput(std::move(f)));
}

std::string FileOutput::copy_from(int input_fd, std::uint64_t input_base) {
  std::FILE* f = file_.handle();
  if (copier_) return "";
  if (f == nullptr || f == stdout) return copy_refused_ = "the output is standard output";
  const int out_fd = ::fileno(f);
  struct stat in_st {};
  struct stat out_st {};
  if (input_fd < 0 || ::fstat(input_fd, &in_st) != 0 || !S_ISREG(in_st.st_mode))
    return copy_refused_ = "the input is not a regular file";
  if (::fstat(out_fd, &out_st) != 0 || !S_ISREG(out_st.st_mode))
    return copy_refused_ = "the output is not a regular file";
  if (out_st.st_size != 0 || !buf_.empty() || std::ftell(f) != 0)
    return copy_refused_ = "the output is not empty";
  // One byte as a probe: a file system or kernel that cannot copy between
  // these two files says so now, not mid-run. The byte (input byte 0 at
  // output byte 0) is overwritten by the first record, since every run that
  // commits writes from offset 0 on. No ftruncate to take it back: ext4
  // flushes a file truncated to 0 on close (auto_da_alloc), 10 % of the run.
  off_t a = 0;
  off_t b = 0;
  if (in_st.st_size > 0 && ::copy_file_range(input_fd, &a, out_fd, &b, 1, 0) < 0)
    return copy_refused_ = std::string("copy_file_range: ") + std::strerror(errno);
  copier_ = std::make_unique<Copier>(input_fd, input_base, out_fd, file_.path());
  copy_refused_.clear();
  return "";
}

CopyPathStats FileOutput::copy_stats() const {
  if (kept_stats_) return *kept_stats_;
  CopyPathStats s;
  if (copier_) {
    s = copier_->stats();
    s.on = true;
  } else {
    s.fallback = copy_refused_;
  }
  return s;
}

Result<void> FileOutput::copy(std::span<const std::uint8_t> records, std::uint64_t input_offset) {
  if (copier_) return copier_->copy(records, input_offset);
  return write(records);
}

Result<void> FileOutput::write(std::span<const std::uint8_t> records) {
  if (copier_) return copier_->write(records);
  if (records.size() >= kBlock / 2) {  // a large block from the engine: no copy
    SIGNTS_RETURN_IF_ERROR(flush_buffer());
    return file_.write(records.data(), records.size());
  }
  buf_.insert(buf_.end(), records.begin(), records.end());
  if (buf_.size() < kBlock) return {};
  auto r = file_.write(buf_.data(), buf_.size());
  buf_.clear();
  return r;
}

Result<void> FileOutput::flush_buffer() {
  if (buf_.empty()) return {};
  auto r = file_.write(buf_.data(), buf_.size());
  buf_.clear();
  return r;
}

Result<void> FileOutput::flush() {
  if (copier_) return copier_->drain();
  SIGNTS_RETURN_IF_ERROR(flush_buffer());
  if (file_.handle() != nullptr && std::fflush(file_.handle()) != 0) {
    Error e(ErrorCode::Io, std::string("write failed: ") + std::strerror(errno));
    e.file = file_.path();
    return e;
  }
  return {};
}

Result<void> FileOutput::finish() {
  SIGNTS_RETURN_IF_ERROR(flush());
  if (copier_) {  // stop the writer before the descriptor closes
    kept_stats_ = copy_stats();
    copier_.reset();
  }
  return file_.commit();
}

}  // namespace signts::ts
