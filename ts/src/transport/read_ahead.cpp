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
#include <deque>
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

// The ring: `n_` slots of [headroom | block]. The thread fills the lowest
// free slot (so that a ring used shallowly touches few pages) while fewer than
// `ahead_` blocks wait to be lent. Classic lending: the consumer holds one
// block (the last lent) and the one before goes back when it takes the next.
// Pinned lending (ReadAheadOptions::pinned_slots): the blocks lent stay the
// consumer's until it releases them by offset (release(), release_from()).
class FileSource::ReadAhead {
 public:
  ReadAhead(int fd, std::string path, const ReadAheadOptions& o)
      : fd_(fd),
        path_(std::move(path)),
        block_(std::max<std::size_t>(o.block_bytes, 1)),
        pinned_(o.pinned_slots > 0),
        n_(pinned_ ? std::max<std::size_t>(o.pinned_slots, 4) : std::max<std::size_t>(o.blocks, 3)),
        ahead_(pinned_ ? std::max<std::size_t>(o.blocks, 3) - 1 : n_ - 1),
        low_(ahead_ / 2),
        stride_((kHeadroom + block_ + kAlign - 1) / kAlign * kAlign),
        mem_(detail::big_buffer(n_ * stride_)),
        free_(n_, true) {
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

  bool pinned() const { return pinned_; }

  Result<std::span<const std::uint8_t>> lend(std::span<const std::uint8_t> carry) {
    if (carry.size() > kHeadroom)
      return Error(ErrorCode::InvalidArgument, "read-ahead: carry of " + std::to_string(carry.size()) +
                                                   " bytes is more than the " + std::to_string(kHeadroom) +
                                                   " in front of a block");
    Block b;
    bool wake = false;
    {
      std::unique_lock<std::mutex> lock(m_);
      // Pinned: with every slot held and none filled, nothing can come (the
      // consumer must release first: must_release() tells it in time).
      data_cv_.wait(lock, [&] { return !ready_.empty() || eof_ || error_ || (pinned_ && exhausted()); });
      if (ready_.empty()) {  // everything lent: the end, or the error after the last block
        if (error_) return *error_;
        if (!eof_)
          return Error(ErrorCode::Io, "read-ahead: all " + std::to_string(n_) +
                                          " blocks are held by the reader of " + path_);
        return std::span<const std::uint8_t>();
      }
      b = ready_.front();
      ready_.pop_front();
      wake = reader_may_go();
    }
    if (wake) space_cv_.notify_one();  // the thread may read on
    b.lo = b.start - carry.size();
    std::uint8_t* to = data(b.slot) - carry.size();
    if (!carry.empty()) std::memcpy(to, carry.data(), carry.size());
    held_.push_back(b);
    if (!pinned_ && held_.size() > 1) free_held(0);  // the carry is out of it: the block before goes back
    return std::span<const std::uint8_t>(to, carry.size() + b.size);
  }

  // Pinned: gives back the held blocks, but the last lent, that end at or
  // before `below` / that start (with their carry) at or after `from`.
  void release(std::uint64_t below) {
    while (held_.size() > 1 && held_.front().start + held_.front().size <= below) free_held(0);
  }
  void release_from(std::uint64_t from) {
    if (held_.empty()) return;
    for (std::size_t i = held_.size() - 1; i-- > 0;)  // the last lent stays
      if (held_[i].lo >= from) free_held(i);
  }
  // Pinned: so many blocks are held that the reader may soon have no slot to fill.
  bool must_release() const { return pinned_ && held_.size() + 2 >= n_; }

 private:
  struct Block {
    std::size_t slot = 0, size = 0;
    std::uint64_t start = 0;  // source offset of the block's first byte
    std::uint64_t lo = 0;     // ... of the first byte of its carry (consumer side)
  };
  std::uint8_t* data(std::size_t slot) const { return mem_.get() + slot * stride_ + kHeadroom; }
  bool no_free_slot() const { return std::find(free_.begin(), free_.end(), true) == free_.end(); }  // (m_)
  bool exhausted() const { return !filling_ && no_free_slot(); }  // (m_) nothing is coming until a release
  void free_held(std::size_t i) {
    bool wake = false;
    {
      std::lock_guard<std::mutex> lock(m_);
      free_[held_[i].slot] = true;
      wake = reader_may_go();
    }
    held_.erase(held_.begin() + static_cast<std::ptrdiff_t>(i));
    if (wake) space_cv_.notify_one();
  }
  // The thread sleeps once it cannot read on (ahead_ blocks wait, or no slot is
  // free) and is woken only when at most low_ blocks wait and a slot is free:
  // it then reads a burst of blocks. One wake per burst instead of two per
  // block (a lend and a release each woke it), which cost the consumer a
  // futex call and the thread a context switch per block. (m_)
  bool reader_may_go() const { return sleeping_ && ready_.size() <= low_ && !no_free_slot(); }

  void run() {
    std::uint64_t offset = 0;
    for (;;) {
      std::size_t slot = 0;
      {
        std::unique_lock<std::mutex> lock(m_);
        if (!stop_ && !(ready_.size() < ahead_ && !no_free_slot())) {
          sleeping_ = true;
          space_cv_.wait(lock, [&] { return stop_ || (ready_.size() <= low_ && !no_free_slot()); });
          sleeping_ = false;
        }
        if (stop_) return;
        slot = static_cast<std::size_t>(std::find(free_.begin(), free_.end(), true) - free_.begin());
        free_[slot] = false;
        filling_ = true;
      }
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
        if (got > 0)
          ready_.push_back({slot, got, offset, offset});  // the bytes before an error are lent first
        else
          free_[slot] = true;
        filling_ = false;
        if (err != 0) error_ = read_error(path_, err);
        if (got < block_ && err == 0) eof_ = true;
      }
      offset += got;
      data_cv_.notify_one();
      if (got < block_) return;
    }
  }

  const int fd_;
  const std::string path_;
  const std::size_t block_;
  const bool pinned_;
  const std::size_t n_, ahead_, low_, stride_;
  detail::BigBuffer mem_;
  std::mutex m_;
  std::condition_variable space_cv_, data_cv_;
  std::vector<bool> free_;           // slots the thread may fill (m_)
  std::deque<Block> ready_;          // filled, not yet lent (m_)
  bool eof_ = false, stop_ = false;  // (m_)
  bool filling_ = false;             // the thread is reading into a slot (m_)
  bool sleeping_ = false;            // the thread waits for low_ (m_)
  std::optional<Error> error_;       // (m_)
  std::deque<Block> held_;           // lent, not yet given back (consumer side)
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
bool FileSource::pins() const { return ahead_ && ahead_->pinned(); }
void FileSource::release(std::uint64_t below) {
  if (pins()) ahead_->release(below);
}
void FileSource::release_from(std::uint64_t from) {
  if (pins()) ahead_->release_from(from);
}
bool FileSource::must_release() const { return pins() && ahead_->must_release(); }

Result<std::span<const std::uint8_t>> FileSource::lend(std::span<const std::uint8_t> carry) {
  started_ = true;
  if (!ahead_) return ByteSource::lend(carry);
  return ahead_->lend(carry);
}

Result<std::size_t> FileSource::read_lent(std::span<std::uint8_t> out) {
  if (copy_out_.empty()) {
    SIGNTS_ASSIGN_OR_RETURN(copy_out_, ahead_->lend({}));
    ahead_->release(UINT64_MAX);  // pinned: nothing of the blocks before is referenced
    if (copy_out_.empty()) return std::size_t{0};
  }
  const std::size_t n = std::min(out.size(), copy_out_.size());
  std::memcpy(out.data(), copy_out_.data(), n);
  copy_out_ = copy_out_.subspan(n);
  return n;
}

}  // namespace signts::ts
