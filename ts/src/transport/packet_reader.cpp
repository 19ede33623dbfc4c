// SPDX-License-Identifier: MIT
#include "signts/ts/packet_reader.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <optional>

#include "../common/big_buffer.hpp"

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

namespace {
constexpr std::size_t kDetectBytes = 64 * 1024;
// The read buffer starts small enough for format detection and doubles, up
// to kBufferSize, while reads keep filling it: a short input (a fuzz case, a
// datagram-sized test) costs no 1 MiB allocation, a long one reads in large blocks.
constexpr std::size_t kBufferStart = kDetectBytes + 16 * 1024;
constexpr std::size_t kBufferSize = std::size_t{1} << 20;
constexpr int kDetectRun = 5;  // sync bytes in a row that prove a format
constexpr int kResyncRun = 3;  // sync bytes in a row that end a resync
constexpr PacketFormat kCandidates[] = {kFormat188, kFormat204, kFormat192};

// Number of sync bytes in a row at record spacing from `first` (record start),
// up to `want`; stops at the first miss or the end of data.
int sync_run(std::span<const std::uint8_t> d, std::size_t first, PacketFormat f, int want) {
  int n = 0;
  for (std::size_t rec = first; n < want; rec += f.record_size, ++n)
    if (rec + f.record_size > d.size() || d[rec + f.prefix] != kSyncByte) break;
  return n;
}

// Complete records that fit in `d` from `first`.
int records_available(std::span<const std::uint8_t> d, std::size_t first, PacketFormat f) {
  return first + f.record_size > d.size() ? 0 : static_cast<int>((d.size() - first) / f.record_size);
}
// Once a format is proven at `proven`, packets before it (ahead of a damaged
// one) count too: the first offset where kResyncRun syncs follow.
std::size_t first_record(std::span<const std::uint8_t> d, std::size_t proven, PacketFormat f) {
  for (std::size_t o = 0; o < proven; ++o) {
    if (d[o + f.prefix] != kSyncByte) continue;
    const int want = std::min(kResyncRun, records_available(d, o, f));
    if (want > 0 && sync_run(d, o, f, want) == want) return o;
  }
  return proven;
}
}  // namespace

namespace {
struct Proven {
  PacketFormat format;
  std::size_t at = 0;  // where the run of sync bytes that proves it starts
};
// The first offset (and format) where kDetectRun records in a row, or as many
// as the data holds, start with a sync byte.
std::optional<Proven> find_format(std::span<const std::uint8_t> head) {
  const std::size_t limit = std::min(head.size(), kDetectBytes);
  for (std::size_t start = 0; start < limit; ++start) {
    for (const PacketFormat f : kCandidates) {
      const std::size_t sync_at = start + f.prefix;
      if (sync_at >= head.size() || head[sync_at] != kSyncByte) continue;
      const int avail = records_available(head, start, f);
      if (avail == 0) continue;
      const int want = std::min(kDetectRun, avail);
      if (sync_run(head, start, f, want) != want || (want < 2 && head.size() != f.record_size)) continue;
      return Proven{f, start};
    }
  }
  return std::nullopt;
}
}  // namespace

Result<DetectedFormat> detect_packet_format(std::span<const std::uint8_t> head) {
  if (const auto p = find_format(head))
    return DetectedFormat{p->format, first_record(head, p->at, p->format)};
  if (head.empty())
    return Error(ErrorCode::NotTransportStream, "not a transport stream: the input is empty (0 bytes)");
  if (head.size() < kFormat188.record_size)
    return Error(ErrorCode::NotTransportStream, "not a transport stream: " + std::to_string(head.size()) +
                                                    " bytes, less than one 188-byte packet");
  return Error(ErrorCode::NotTransportStream,
               "not a transport stream: no run of sync bytes (0x47) at 188, 192 or 204-byte spacing");
}

Result<std::size_t> MemorySource::read(std::span<std::uint8_t> out) {
  const std::size_t n = std::min(out.size(), data_.size() - pos_);
  if (n == 0) return n;  // an empty source may have no data pointer (memcpy wants one)
  std::memcpy(out.data(), data_.data() + pos_, n);
  pos_ += n;
  return n;
}

Result<std::span<const std::uint8_t>> ByteSource::lend(std::span<const std::uint8_t>) {
  return Error(ErrorCode::InvalidArgument, "this byte source does not lend its buffers");
}

Result<std::unique_ptr<FileSource>> FileSource::open(const std::string& path) {
  std::FILE* f = path == "-" ? stdin : std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    Error e(ErrorCode::Io, std::string("cannot open: ") + std::strerror(errno));
    e.os_errno = errno;
    e.file = path;
    return e;
  }
  const off_t start = ::lseek(::fileno(f), 0, SEEK_CUR);  // -1 for a pipe
  auto src =
      std::unique_ptr<FileSource>(new FileSource(f, path, start > 0 ? static_cast<std::uint64_t>(start) : 0));
  // fread() waits until it has the whole request; a live pipe (tsp, ffmpeg -re,
  // a --realtime playout) must be read as it comes: read(2) returns what is there.
  struct stat st {};
  src->stream_ =
      ::fstat(::fileno(f), &st) == 0 && (S_ISFIFO(st.st_mode) || S_ISSOCK(st.st_mode) || S_ISCHR(st.st_mode));
  return src;
}

int FileSource::fd() const { return ::fileno(f_); }

Result<std::size_t> FileSource::read(std::span<std::uint8_t> out) {
  started_ = true;
  if (ahead_) return read_lent(out);
  if (stream_) {  // a pipe, FIFO, socket or terminal: what is there now, not a full buffer
    for (;;) {
      const ssize_t r = ::read(fd(), out.data(), out.size());
      if (r >= 0) return static_cast<std::size_t>(r);
      if (errno == EINTR) continue;
      Error e(ErrorCode::Io, std::string("read failed: ") + std::strerror(errno));
      e.file = path_;
      return e;
    }
  }
  const std::size_t n = std::fread(out.data(), 1, out.size(), f_);
  if (n == 0 && std::ferror(f_) != 0) {
    Error e(ErrorCode::Io, std::string("read failed: ") + std::strerror(errno));
    e.file = path_;
    return e;
  }
  return n;
}

void PacketReader::Free::operator()(std::uint8_t* q) const { detail::BigFree{}(q); }

void PacketReader::Buffer::resize(std::size_t size) {
  p.reset(detail::big_buffer(size).release());
  n = size;
}

void PacketReader::Buffer::grow(std::size_t size, std::size_t keep) {
  std::unique_ptr<std::uint8_t[], Free> q(detail::big_buffer(size).release());
  std::copy(p.get(), p.get() + keep, q.get());
  p = std::move(q);
  n = size;
}

PacketReader::PacketReader(ByteSource& source) : source_(&source) {
  lending_ = source.lend_headroom() >= kDetectBytes;  // any carry fits (fill() wants at most kDetectBytes)
  if (!lending_) {
    buf_.resize(kBufferStart);
    d_ = buf_.data();
  }
}

Result<PacketReader> PacketReader::open(ByteSource& source) {
  PacketReader r(source);
  // A source that gives little per read (TS over UDP: a datagram of 7 packets)
  // is detected as soon as what it gave holds a whole
  // run of kDetectRun records: the same format and first record as the first
  // 64 KiB would give (detection looks at offsets in order, and one that holds
  // the run proves the same whatever follows), without waiting for 64 KiB
  // (0.4 s of a 1.2 Mbit/s stream, 2.6 s at 200 kbit/s). A file fills the
  // 64 KiB with its first read.
  while (!r.eof_ && r.end_ < kDetectBytes) {
    SIGNTS_RETURN_IF_ERROR(r.fill(r.end_ + 1));
    if (r.end_ >= kDetectBytes) break;
    const std::span<const std::uint8_t> head(r.d_, r.end_);
    if (const auto p = find_format(head); p && records_available(head, p->at, p->format) >= kDetectRun) break;
  }
  SIGNTS_ASSIGN_OR_RETURN(const DetectedFormat d,
                          detect_packet_format(std::span<const std::uint8_t>(r.d_, r.end_)));
  r.format_ = d.format;
  r.pos_ = d.first_record;
  r.stats_.bytes_skipped = d.first_record;
  return r;
}

Result<PacketReader> PacketReader::open(ByteSource& source, PacketFormat format) {
  PacketReader r(source);
  r.format_ = format;
  return r;
}

Result<bool> PacketReader::fill(std::size_t want) {
  if (end_ - pos_ >= want) return true;
  if (lending_) return fill_lent(want);
  if (pos_ > 0) {  // compact: keep the unread tail at the front
    std::memmove(buf_.data(), buf_.data() + pos_, end_ - pos_);
    buf_base_ += pos_;
    end_ -= pos_;
    pos_ = 0;
  }
  while (!eof_ && end_ < want) {
    if (grow_ && buf_.size() < kBufferSize) {
      buf_.grow(std::min(kBufferSize, buf_.size() * 2), end_);
      d_ = buf_.data();
      grow_ = false;
    }
    const std::size_t room = buf_.size() - end_;
    SIGNTS_ASSIGN_OR_RETURN(const std::size_t n,
                            source_->read(std::span<std::uint8_t>(buf_.data() + end_, room)));
    if (n == 0) eof_ = true;
    grow_ = n == room;  // the source had at least a buffer full: read more at once next time
    end_ += n;
  }
  return end_ - pos_ >= want;
}

// The source's blocks are read in place; the unread end of one (a record cut
// by the block boundary, a resync's tail) goes with the next, copied in front of it.
Result<bool> PacketReader::fill_lent(std::size_t want) {
  while (!eof_ && end_ - pos_ < want) {
    SIGNTS_ASSIGN_OR_RETURN(const std::span<const std::uint8_t> b,
                            source_->lend(std::span<const std::uint8_t>(d_ + pos_, end_ - pos_)));
    if (b.empty()) {
      eof_ = true;
      break;
    }
    buf_base_ += pos_;  // b[0] is the byte that was at pos_
    d_ = b.data();
    end_ = b.size();
    pos_ = 0;
    // Pinned: the blocks stepped over since the last record handed out (a
    // resync, the format detection) hold nothing the caller has.
    source_->release_from(given_end_);
  }
  return end_ - pos_ >= want;
}

bool PacketReader::sync_at(std::size_t pos, int count) const {
  const std::span<const std::uint8_t> d(d_, end_);
  const int avail = records_available(d, pos, format_);
  const int want = std::min(count, avail);
  return want > 0 && sync_run(d, pos, format_, want) == want;
}

Result<bool> PacketReader::resync() {
  const std::size_t rs = format_.record_size;
  const std::size_t run = rs * kResyncRun;
  ++stats_.sync_losses;
  const std::uint64_t grid = buf_base_ + pos_;
  if (!stats_.first_loss_byte) {
    stats_.first_loss_byte = grid;
    stats_.first_loss_packet = packets_;
  }  // where the lost packet began: the packet grid
  std::size_t want = run;
  for (;;) {
    SIGNTS_ASSIGN_OR_RETURN(const bool more, fill(want));
    (void)more;
    // A start is proven by kResyncRun records in sync, however the input was
    // cut into reads (the end of a read block must not prove one with fewer:
    // the fuzzed mux found the packets depend on the block size). At the end
    // of the input by the records there are, but a lone 0x47 in junk at the
    // end of a file (one byte in 256 is one) passed for a packet. So, with fewer than
    // kResyncRun records left, they must lie on the grid of the packets before
    // and fill the input to its end, or be two or more and do one of those.
    const std::size_t need = eof_ ? rs : run;
    const std::size_t last = end_ >= need ? end_ - need : 0;  // last start to test now
    for (std::size_t q = pos_ + 1; q <= last; ++q) {
      if (d_[q + format_.prefix] == kSyncByte && sync_at(q, kResyncRun)) {
        if (eof_ && end_ - q < run) {
          const bool on_grid = (buf_base_ + q - grid) % rs == 0;
          const bool to_end = (end_ - q) % rs == 0;
          if (!(on_grid && to_end) && !(end_ - q >= 2 * rs && (on_grid || to_end))) continue;
        }
        stats_.bytes_skipped += q - pos_;
        pos_ = q;
        return true;
      }
    }
    if (eof_) {
      stats_.bytes_skipped += end_ - pos_;
      pos_ = end_;
      return false;
    }
    const std::size_t keep_from = last > pos_ ? last : pos_;  // rescan the unchecked tail after refill
    stats_.bytes_skipped += keep_from - pos_;
    pos_ = keep_from;
    want = end_ - pos_ + 1;  // more than is there: read on
  }
}

Result<const RawPacket*> PacketReader::next() {
  const std::size_t rs = format_.record_size;
  SIGNTS_ASSIGN_OR_RETURN(bool have, fill(rs));
  if (!have) {
    stats_.trailing_bytes += end_ - pos_;
    pos_ = end_;
    return static_cast<const RawPacket*>(nullptr);
  }
  if (d_[pos_ + format_.prefix] != kSyncByte) {
    SIGNTS_ASSIGN_OR_RETURN(const bool found, resync());
    if (!found) return static_cast<const RawPacket*>(nullptr);
    SIGNTS_ASSIGN_OR_RETURN(have, fill(rs));
    if (!have) return static_cast<const RawPacket*>(nullptr);
  }
  current_.record = std::span<const std::uint8_t>(d_ + pos_, rs);
  current_.data = d_ + pos_ + format_.prefix;
  current_.byte_offset = buf_base_ + pos_ + format_.prefix;
  pos_ += rs;
  given_end_ = buf_base_ + pos_;
  current_.index = packets_++;
  return static_cast<const RawPacket*>(&current_);
}

Result<RecordBlock> PacketReader::next_block(std::size_t max_records) {
  SIGNTS_ASSIGN_OR_RETURN(const RawPacket* first, next());
  if (first == nullptr) return RecordBlock{};
  const std::size_t rs = format_.record_size;
  const std::size_t start = pos_ - rs;
  std::size_t n = 1;
  // Extend over the records already in the buffer that are in sync (the
  // same test next() makes); a record out of sync ends the block and is
  // left for next(), which resynchronises.
  while (n < max_records && end_ - pos_ >= rs && d_[pos_ + format_.prefix] == kSyncByte) {
    // The records' first bytes were just written by the read-ahead core: ask for them early.
    if (end_ - pos_ > 16 * rs) __builtin_prefetch(d_ + pos_ + 16 * rs);
    pos_ += rs;
    ++n;
  }
  packets_ += n - 1;
  given_end_ = buf_base_ + pos_;
  return RecordBlock{std::span<const std::uint8_t>(d_ + start, n * rs), n, first->index, first->byte_offset,
                     pinned()};
}

}  // namespace signts::ts
