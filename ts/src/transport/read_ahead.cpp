// SPDX-License-Identifier: MIT
// FileSource's read-ahead (decision 0015): a thread reads the file into a
// fixed ring of blocks while the caller parses the blocks filled before, in
// place (ByteSource::lend): the read (the kernel's copy out of the page
// cache) moves to the second core and no byte is copied once more.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <optional>
#include <system_error>
#include <thread>
#include <vector>

#include "../common/big_buffer.hpp"
#include "signts/ts/packet_reader.hpp"

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

namespace {
// Room in front of each block for the carry (PacketReader carries less than
// its largest fill(), the 64 KiB of format detection).
constexpr std::size_t kHeadroom = std::size_t{64} << 10;
constexpr std::size_t kAlign = 4096;

Error read_error(const std::string& path, int err) {
  Error e(ErrorCode::Io, std::string("read failed: ") + std::strerror(err));
  e.file = path;
  return e;
}
}  // namespace

// The ring: `n_` slots of [headroom | block]. The thread fills block p into
// slot p % n_ once the consumer has released block p - n_; the consumer holds
// one block (the last lent) and releases it when it takes the next.
class FileSource::ReadAhead {
 public:
  ReadAhead(int fd, std::string path, const ReadAheadOptions& o)
      : fd_(fd),
        path_(std::move(path)),
        block_(std::max<std::size_t>(o.block_bytes, 1)),
        n_(std::max<std::size_t>(o.blocks, 3)),
        stride_((kHeadroom + block_ + kAlign - 1) / kAlign * kAlign),
        mem_(detail::big_buffer(n_ * stride_)),
        sizes_(n_, 0) {
    thread_ = std::thread([this] { run(); });  // throws std::system_error: no read-ahead
  }
  ~ReadAhead() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    space_cv_.notify_all();
    thread_.join();
  }
  ReadAhead(const ReadAhead&) = delete;
  ReadAhead& operator=(const ReadAhead&) = delete;

  Result<std::span<const std::uint8_t>> lend(std::span<const std::uint8_t> carry) {
    if (carry.size() > kHeadroom)
      return Error(ErrorCode::InvalidArgument, "read-ahead: carry of " + std::to_string(carry.size()) +
                                                   " bytes is more than the " + std::to_string(kHeadroom) +
                                                   " in front of a block");
    std::size_t slot = 0, size = 0;
    {
      std::unique_lock<std::mutex> lock(m_);
      data_cv_.wait(lock, [&] { return produced_ > taken_ || eof_ || error_; });
      if (produced_ == taken_) {  // everything lent: the end, or the error after the last block
        if (error_) return *error_;
        return std::span<const std::uint8_t>();
      }
      slot = static_cast<std::size_t>(taken_ % n_);
      size = sizes_[slot];
      ++taken_;
    }
    std::uint8_t* to = data(slot) - carry.size();
    if (!carry.empty()) std::memcpy(to, carry.data(), carry.size());
    if (holding_) {  // the carry is out of it: the block before goes back to the thread
      {
        std::lock_guard<std::mutex> lock(m_);
        ++released_;
      }
      space_cv_.notify_one();
    }
    holding_ = true;
    return std::span<const std::uint8_t>(to, carry.size() + size);
  }

 private:
  std::uint8_t* data(std::size_t slot) const { return mem_.get() + slot * stride_ + kHeadroom; }

  void run() {
    for (std::uint64_t p = 0;; ++p) {
      {
        std::unique_lock<std::mutex> lock(m_);
        space_cv_.wait(lock, [&] { return stop_ || p - released_ < n_; });
        if (stop_) return;
      }
      const std::size_t slot = static_cast<std::size_t>(p % n_);
      std::uint8_t* to = data(slot);
      std::size_t got = 0;
      int err = 0;
      while (got < block_) {  // a whole block, or up to the end (a short read of a file is its end)
        const ssize_t r = ::read(fd_, to + got, block_ - got);
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) err = errno;
        if (r <= 0) break;
        got += static_cast<std::size_t>(r);
      }
      {
        std::lock_guard<std::mutex> lock(m_);
        sizes_[slot] = got;
        if (got > 0) produced_ = p + 1;  // the bytes before an error are lent first
        if (err != 0) error_ = read_error(path_, err);
        if (got < block_ && err == 0) eof_ = true;
      }
      data_cv_.notify_one();
      if (got < block_) return;
    }
  }

  const int fd_;
  const std::string path_;
  const std::size_t block_, n_, stride_;
  detail::BigBuffer mem_;
  std::vector<std::size_t> sizes_;  // bytes in each slot's block (m_)
  std::mutex m_;
  std::condition_variable space_cv_, data_cv_;
  std::uint64_t produced_ = 0, released_ = 0;  // blocks filled, blocks given back (m_)
  bool eof_ = false, stop_ = false;            // (m_)
  std::optional<Error> error_;                 // (m_)
  std::uint64_t taken_ = 0;                    // blocks lent (consumer side; read under m_)
  bool holding_ = false;                       // consumer side
  std::thread thread_;
};

FileSource::FileSource(std::FILE* f, std::string path, std::uint64_t start)
    : f_(f), path_(std::move(path)), start_(start) {}

FileSource::~FileSource() {
  ahead_.reset();  // the thread stops before the descriptor closes
  if (f_ != nullptr && f_ != stdin) std::fclose(f_);
}

std::string FileSource::read_ahead(const ReadAheadOptions& options) {
  if (ahead_) return "";
  if (started_) return "the input was read already";
  struct stat st {};
  if (::fstat(fd(), &st) != 0) return std::string("fstat: ") + std::strerror(errno);
  // A pipe, socket or terminal is a live input (a block would wait to be full);
  // regular files and block devices are read ahead (a directory too: its read error comes as before).
  if (S_ISFIFO(st.st_mode) || S_ISSOCK(st.st_mode) || S_ISCHR(st.st_mode))
    return "the input is a pipe, socket or terminal";
  try {
    ahead_ = std::make_unique<ReadAhead>(fd(), path_, options);
  } catch (const std::system_error& e) {
    return std::string("no thread: ") + e.what();
  } catch (const std::bad_alloc&) {
    return "no memory for the ring";
  }
  return "";
}

std::size_t FileSource::lend_headroom() const { return ahead_ ? kHeadroom : 0; }

Result<std::span<const std::uint8_t>> FileSource::lend(std::span<const std::uint8_t> carry) {
  started_ = true;
  if (!ahead_) return ByteSource::lend(carry);
  return ahead_->lend(carry);
}

Result<std::size_t> FileSource::read_lent(std::span<std::uint8_t> out) {
  if (copy_out_.empty()) {
    SIGNTS_ASSIGN_OR_RETURN(copy_out_, ahead_->lend({}));
    if (copy_out_.empty()) return std::size_t{0};
  }
  const std::size_t n = std::min(out.size(), copy_out_.size());
  std::memcpy(out.data(), copy_out_.data(), n);
  copy_out_ = copy_out_.subspan(n);
  return n;
}

}  // namespace signts::ts
