// SPDX-License-Identifier: MIT
#pragma once
// Reading packets from a byte stream: detection of the packet size
// (188, 192-byte M2TS/BDAV with a 4-byte TP_extra_header before the packet,
// 204 with a 16-byte trailer after it), resynchronisation after lost sync, and
// constant memory (a fixed read buffer, whatever the input size).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "signts/ts/packet.hpp"

namespace signts::ts {

/// On-disk packet layout: `record_size` bytes per packet, the 188-byte packet
/// starting `prefix` bytes into the record.
struct PacketFormat {
  std::uint16_t record_size = 188;  ///< 188, 192 or 204
  std::uint8_t prefix = 0;          ///< 4 for 192-byte M2TS, else 0
  std::uint16_t suffix() const { return static_cast<std::uint16_t>(record_size - prefix - kPacketSize); }
  bool operator==(const PacketFormat&) const = default;
};

inline constexpr PacketFormat kFormat188{188, 0};
inline constexpr PacketFormat kFormat192{192, 4};
inline constexpr PacketFormat kFormat204{204, 0};

/// Where the first packet record starts and how big records are.
struct DetectedFormat {
  PacketFormat format;
  std::size_t first_record = 0;  ///< byte offset of the first whole record
};

/// Looks for a run of sync bytes at one of the known spacings in the first
/// bytes of a stream (5 in a row, or as many as the data holds).
/// Errors: NotTransportStream.
core::Result<DetectedFormat> detect_packet_format(std::span<const std::uint8_t> head);

/// Source of bytes for PacketReader. read() returns 0 at the end.
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  /// Reads up to `out.size()` bytes; returns how many (0 = end), or an Io error.
  virtual core::Result<std::size_t> read(std::span<std::uint8_t> out) = 0;

  /// Zero-copy reading: a source that reads into buffers of its own (a
  /// FileSource reading ahead) lends them instead of copying out. Non-zero:
  /// lend() works, with up to this many bytes of carry. 0 (the default): use read().
  virtual std::size_t lend_headroom() const { return 0; }
  /// The next bytes of the input as one span that starts with a copy of
  /// `carry` (at most lend_headroom() bytes; it may lie in the block lent
  /// before, which this call then releases) followed by at least one new byte.
  /// At the end of the input: an empty span, and the block lent before stays
  /// valid. Errors: Io (the block lent before stays valid); InvalidArgument
  /// when the source does not lend.
  virtual core::Result<std::span<const std::uint8_t>> lend(std::span<const std::uint8_t> carry);

  /// Pinned lending (a FileSource reading ahead with ReadAheadOptions::pinned_slots):
  /// the blocks lent stay valid, and the borrower's to change in place, until it
  /// gives them back: release(below) gives back those, other than the block
  /// lent last, whose bytes all lie before source offset `below`;
  /// release_from(from) those whose bytes (carry included) all lie at or after
  /// `from` (PacketReader: blocks it stepped over without handing out a record).
  /// must_release(): so many are held that the next lend() could wait for ever
  /// (it then fails instead): give back, or copy out and give back, first.
  virtual bool pins() const { return false; }
  virtual void release(std::uint64_t /*below*/) {}
  virtual void release_from(std::uint64_t /*from*/) {}
  virtual bool must_release() const { return false; }
};

/// Reads from a caller-owned memory buffer (it must outlive the source).
class MemorySource final : public ByteSource {
 public:
  explicit MemorySource(std::span<const std::uint8_t> data) : data_(data) {}
  core::Result<std::size_t> read(std::span<std::uint8_t> out) override;

 private:
  std::span<const std::uint8_t> data_;
  std::size_t pos_ = 0;
};

/// Read-ahead of a FileSource (decision 0015): a thread reads the file in
/// blocks into a fixed ring, `blocks` x `block_bytes` (plus a carry area of
/// 64 KiB per block), in transparent huge pages.
struct ReadAheadOptions {
  /// Bytes per read (at least 1): 960 KiB, so that a slot with its carry area is 1 MiB.
  std::size_t block_bytes = (std::size_t{1} << 20) - (std::size_t{64} << 10);
  std::size_t blocks = 4;  ///< ring slots (at least 3); pinned: blocks read ahead of the consumer + 1
  /// Non-zero: pinned lending (ByteSource::pins), with at most this many slots
  /// (at least 4) held or read ahead; the thread fills the lowest free slot.
  std::size_t pinned_slots = 0;
};

/// Reads a file ("-" = standard input). A pipe, FIFO, socket or terminal is
/// read as it comes (read(2): what is there, at least a byte), a file in full
/// reads. open() errors: Io.
class FileSource final : public ByteSource {
 public:
  static core::Result<std::unique_ptr<FileSource>> open(const std::string& path);
  ~FileSource() override;
  FileSource(const FileSource&) = delete;
  FileSource& operator=(const FileSource&) = delete;
  core::Result<std::size_t> read(std::span<std::uint8_t> out) override;
  /// The file descriptor, and the file offset of the first byte read()
  /// returns (0 for a named file; where standard input stood at open()):
  /// what FileOutput::copy_from() needs for the copy path.
  int fd() const;
  std::uint64_t start_offset() const { return start_; }

  /// Starts the read-ahead thread (decision 0015), before anything was read:
  /// from then on the source lends its ring's blocks to PacketReader (no
  /// copy), read() copies out of them. Regular files and block devices only
  /// (a pipe, FIFO, terminal or socket stays as it is: a block is filled before
  /// it is lent, which would hold back a live input).
  /// Returns "" when on, else why not. The thread stops when the source is
  /// destroyed, whether or not the input was read to its end.
  std::string read_ahead(const ReadAheadOptions& options = {});
  bool reading_ahead() const { return ahead_ != nullptr; }

  std::size_t lend_headroom() const override;
  core::Result<std::span<const std::uint8_t>> lend(std::span<const std::uint8_t> carry) override;
  bool pins() const override;
  void release(std::uint64_t below) override;
  void release_from(std::uint64_t from) override;
  bool must_release() const override;

  class ReadAhead;  // ts/src/transport/read_ahead.cpp

 private:
  FileSource(std::FILE* f, std::string path, std::uint64_t start);
  core::Result<std::size_t> read_lent(std::span<std::uint8_t> out);
  std::FILE* f_;
  std::string path_;
  std::uint64_t start_ = 0;
  bool started_ = false;  // read() was called: too late for read_ahead()
  bool stream_ = false;   // a pipe, FIFO, socket or terminal: read(2), not fread()
  std::unique_ptr<ReadAhead> ahead_;
  std::span<const std::uint8_t> copy_out_;  // read() with read-ahead: the lent bytes not yet copied out
};

/// One packet as read: the whole on-disk record (with any M2TS prefix or
/// trailer) and the 188-byte packet inside it. Spans are valid until the next
/// call to PacketReader::next().
struct RawPacket {
  std::span<const std::uint8_t> record;
  const std::uint8_t* data = nullptr;  ///< the 188 packet bytes inside `record`
  std::uint64_t index = 0;             ///< 0-based count of packets returned so far
  std::uint64_t byte_offset = 0;       ///< input offset of the sync byte
  std::span<const std::uint8_t, kPacketSize> packet() const {
    return std::span<const std::uint8_t, kPacketSize>(data, kPacketSize);
  }
};

/// Consecutive whole records as read, all in sync: `count` records of the
/// reader's format back to back in `bytes`. Valid until the next call, or,
/// when `pinned`, until PacketReader::release() passes them (and the caller's
/// to rewrite in place until then).
struct RecordBlock {
  std::span<const std::uint8_t> bytes;
  std::size_t count = 0;
  std::uint64_t first_index = 0;        ///< index of the first record's packet
  std::uint64_t first_byte_offset = 0;  ///< input offset of its sync byte (record i: + i x record size)
  bool pinned = false;                  ///< in a block the source pins (ByteSource::pins)
};

/// Anomalies the reader stepped over (stream anomalies, not errors).
struct ReaderStats {
  std::uint64_t sync_losses = 0;     ///< times the sync byte was not where expected
  std::uint64_t bytes_skipped = 0;   ///< bytes dropped while resynchronising (and before the first packet)
  std::uint64_t trailing_bytes = 0;  ///< incomplete record at the end of the input
  /// Where the first sync loss was: the byte offset of the record that lacked
  /// its sync byte, and how many packets were read before it.
  std::optional<std::uint64_t> first_loss_byte;
  std::uint64_t first_loss_packet = 0;
};

/// Streams packets out of a ByteSource with a bounded buffer (80 KiB, doubling up to 1 MiB while the input
/// keeps it full), or straight out of the blocks a lending source (a FileSource reading ahead) lends.
/// The format is detected from the first bytes unless given. After lost sync it scans for the
/// next place where 3 sync bytes follow at the record spacing (fewer only at
/// the end of the input), however the source cuts its reads.
class PacketReader {
 public:
  /// Errors: NotTransportStream (no sync pattern in the first 64 KiB), Io.
  static core::Result<PacketReader> open(ByteSource& source);
  static core::Result<PacketReader> open(ByteSource& source, PacketFormat format);

  /// The next packet, or nullptr at the end of input. Errors: Io.
  core::Result<const RawPacket*> next();
  /// The next packets, up to `max_records` (at least 1), as one block
  /// straight out of the read buffer: the same packets, anomalies and stats
  /// as calling next() as often, without a call per packet. count 0 at the end.
  core::Result<RecordBlock> next_block(std::size_t max_records);
  PacketFormat format() const { return format_; }
  const ReaderStats& stats() const { return stats_; }
  /// Pinned lending (ByteSource::pins): blocks from next_block() stay valid
  /// until release() is given an offset past their records: the input offset
  /// of the first record still needed (its first byte, prefix included).
  bool pinned() const { return lending_ && source_->pins(); }
  void release(std::uint64_t below) { source_->release(below); }
  /// So many blocks are held that the next read could not go on: copy what is
  /// still needed out of them and release() first.
  bool must_release() const { return source_->must_release(); }

 private:
  explicit PacketReader(ByteSource& source);
  core::Result<bool> fill(std::size_t want);  // ensure `want` bytes after pos_; false at end
  core::Result<bool> fill_lent(std::size_t want);
  core::Result<bool> resync();
  bool sync_at(std::size_t pos, int count) const;

  ByteSource* source_;
  PacketFormat format_;
  // The read buffer: allocated, not zeroed (the kernel hands out pages as
  // they are first written, so a tiny input costs no 1 MiB memset).
  // From 512 KiB on in transparent huge pages (packet_reader.cpp).
  struct Free {
    void operator()(std::uint8_t* q) const;
  };
  struct Buffer {
    std::unique_ptr<std::uint8_t[], Free> p;
    std::size_t n = 0;
    void resize(std::size_t size);
    void grow(std::size_t size, std::size_t keep);  // keeps the first `keep` bytes
    std::uint8_t* data() const { return p.get(); }
    std::size_t size() const { return n; }
    std::uint8_t& operator[](std::size_t i) const { return p[i]; }
  };
  Buffer buf_;
  // The bytes read: buf_.data(), or a block lent by the source (lend_headroom() > 0).
  const std::uint8_t* d_ = nullptr;
  bool lending_ = false;
  std::size_t pos_ = 0;          // start of the next record in d_
  std::size_t end_ = 0;          // bytes valid in d_
  std::uint64_t buf_base_ = 0;   // input offset of d_[0]
  std::uint64_t given_end_ = 0;  // input offset after the last record handed out (pinned lending)
  bool eof_ = false;
  bool grow_ = false;  // the last read filled the buffer: double it before the next one
  std::uint64_t packets_ = 0;
  RawPacket current_;
  ReaderStats stats_;
};

}  // namespace signts::ts
