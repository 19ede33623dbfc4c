// SPDX-License-Identifier: MIT
#pragma once
// Transport stream inputs and outputs beyond plain files: standard input and
// output ("-"), TS over UDP as FFmpeg and TSDuck carry it (7 packets, 1316
// bytes, per datagram; unicast, broadcast, multicast with an optional
// source-specific join), and real-time playout paced by the PCR like TSDuck's
// `regulate` plugin (docs/design/ts-over-udp.md).
//
// READ ME FIRST
//  - Inputs are ts::ByteSource (PacketReader reads them); outputs are
//    TsOutput, a ts::PacketSink whose write() takes any number of whole
//    records at once, plus flush() and finish().
//  - UdpSource::read() blocks at most `poll_interval` at a time, so the stop
//    predicate (SIGINT, --duration) is seen; it returns 0 (end of input) when
//    the source goes quiet for `timeout_s`. Lost datagrams are not an error:
//    the continuity_counter jumps are counted (UdpInputStats::cc_errors).
//  - UdpOutput sends a datagram as soon as it holds `packets_per_datagram`
//    packets; flush() sends what is left (PacedOutput flushes after every
//    group it releases, and a group ends at a PCR packet, so the PCR packet
//    ends its datagram and leaves on time).
//  - PacedOutput holds the records since the last PCR of the PCR PID (the
//    first PID seen with a PCR), and when the next PCR comes releases them
//    spread linearly between the two PCR times, one datagram-sized group at a
//    time, on the steady clock. A PCR discontinuity (a jump backwards or of
//    more than 1 s, or discontinuity_indicator) starts a new time base at the
//    current position. Without PCR (nothing for `max_pending` packets) it
//    falls back to the last measured rate, else to `fallback_bps`, and says so
//    in warnings().
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "signts/core/file.hpp"
#include "signts/core/result.hpp"
#include "signts/ts/continuity.hpp"
#include "signts/ts/mux.hpp"
#include "signts/ts/packet_reader.hpp"

namespace signts::ts {

// ---------------------------------------------------------------- URLs

/// udp://[@][ADDRESS]:PORT[?key=value&...] (FFmpeg and TSDuck style).
///  - input: ADDRESS empty, "@" alone or 0.0.0.0 listens on every interface;
///    a unicast ADDRESS binds that local address; a multicast ADDRESS
///    (224.0.0.0/4) joins the group (IP_ADD_MEMBERSHIP, or
///    IP_ADD_SOURCE_MEMBERSHIP with source=).
///  - output: ADDRESS is the destination (unicast, broadcast or a group).
/// Keys: localaddr (the interface address: multicast join or output
/// IP_MULTICAST_IF / bind), source or sources (input: accept only this
/// sender; with a group, a source-specific join), ttl (output), pkt_size
/// (output bytes per datagram, a multiple of 188, at most 7 × 188 = 1316 by
/// default, up to 65424), timeout (input quiet timeout in seconds).
struct UdpUrl {
  std::string address;  ///< dotted IPv4; "0.0.0.0" for "any"
  std::uint16_t port = 0;
  std::string localaddr;  ///< empty: let the system choose
  std::string source;     ///< empty: any sender
  std::optional<int> ttl;
  std::optional<std::size_t> packets_per_datagram;
  std::optional<double> timeout_s;
  std::vector<std::string> ignored;  ///< FFmpeg keys that do not apply here (fifo_size, ...)
  bool multicast() const;
  std::string text;  ///< the URL as given (for messages)
};

/// True when `spec` starts with "udp://".
bool is_udp_url(const std::string& spec);
/// Errors: InvalidArgument naming the bad part.
core::Result<UdpUrl> parse_udp_url(const std::string& spec);

// ---------------------------------------------------------------- UDP input

struct UdpInputOptions {
  /// Seconds of silence (no datagram) that end the input, before the first
  /// datagram as after it; 0 waits for ever (until `stop`).
  double timeout_s = 10;
  std::chrono::milliseconds poll_interval{100};
  /// Polled between waits; true ends the input (SIGINT, a --duration).
  std::function<bool()> stop;
  int receive_buffer_bytes = 4 << 20;  ///< SO_RCVBUF asked for
};

struct UdpInputStats {
  std::uint64_t datagrams = 0;
  std::uint64_t bytes = 0;    ///< TS bytes handed on
  std::uint64_t foreign = 0;  ///< datagrams from another sender than source=, dropped
  std::uint64_t rtp = 0;      ///< datagrams that had a 12-byte RTP header (stripped)
  /// Not a whole number of 188-byte packets: passed on (the reader resyncs),
  /// except the first datagram, dropped (docs/design/ts-over-udp.md).
  std::uint64_t odd_datagrams = 0;
  std::uint64_t odd_dropped = 0;  ///< of odd_datagrams: dropped (the first datagram)
  std::uint64_t packets = 0;      ///< 188-byte packets seen in aligned datagrams
  std::uint64_t cc_errors = 0;    ///< continuity_counter jumps (lost or reordered packets)
  std::uint64_t duplicates = 0;   ///< duplicate packets (legal, 13818-1 §2.4.3.3)
  std::size_t max_datagram = 0;   ///< bytes
  bool timed_out = false;         ///< ended by timeout_s of silence
  bool stopped = false;           ///< ended by the stop predicate
  double longest_gap_s = 0;       ///< longest silence between two datagrams
  std::chrono::steady_clock::time_point first_arrival{}, last_arrival{};
};

/// TS over UDP as a ByteSource. Not copyable; owns its socket.
class UdpSource final : public ByteSource {
 public:
  /// Binds (and joins a group). Errors: InvalidArgument (bad URL), Io (socket calls).
  static core::Result<std::unique_ptr<UdpSource>> open(const UdpUrl& url, UdpInputOptions options);
  ~UdpSource() override;
  UdpSource(const UdpSource&) = delete;
  UdpSource& operator=(const UdpSource&) = delete;
  /// Blocks until a datagram arrives (returns its TS bytes, and those of any
  /// further datagrams already waiting that fit), or returns 0 at the end
  /// (quiet for timeout_s, or stop). Errors: Io.
  core::Result<std::size_t> read(std::span<std::uint8_t> out) override;
  const UdpInputStats& stats() const { return stats_; }
  const UdpUrl& url() const { return url_; }
  std::uint16_t local_port() const;
  /// Why the input ended, for a one-line message ("the TS source stopped: no
  /// datagram for 10 s after 1234 datagrams"); empty while it has not.
  std::string end_reason() const;

 private:
  UdpSource(int fd, UdpUrl url, UdpInputOptions options, std::uint32_t source_be);
  core::Result<bool> receive_one(int timeout_ms);  // true: a datagram is in dgram_
  void account(std::span<const std::uint8_t> ts);
  int fd_;
  UdpUrl url_;
  UdpInputOptions options_;
  std::uint32_t source_be_ = 0;  // 0: any
  std::vector<std::uint8_t> dgram_;
  std::size_t dgram_pos_ = 0, dgram_end_ = 0;
  bool ended_ = false;
  UdpInputStats stats_;
  ContinuityChecker cc_;
  std::uint64_t cc_errors_before_ = 0, duplicates_before_ = 0;  // of checkers before an odd datagram
};

// ---------------------------------------------------------------- outputs

/// A PacketSink that also flushes and finishes (commits a file, sends the
/// last datagram). write() takes one or more whole records.
class TsOutput : public PacketSink {
 public:
  /// Hands on what is buffered (a file block, a partial datagram).
  virtual core::Result<void> flush() = 0;
  /// Flushes and completes the output (renames a temporary file into place).
  virtual core::Result<void> finish() = 0;
};

/// What the copy path of a FileOutput did (decision 0011).
struct CopyPathStats {
  bool on = false;                  ///< copy_from() accepted the input
  std::uint64_t copied_bytes = 0;   ///< copied inside the kernel (copy_file_range)
  std::uint64_t literal_bytes = 0;  ///< written from memory (rewritten or inserted records)
  std::uint64_t extents = 0;        ///< copy_file_range extents
  std::uint64_t patches = 0;        ///< pwrite calls for literal bytes
  /// Why the copy path is off or was left mid-run (copy_file_range failed
  /// with EXDEV, ENOSYS, EINVAL or EOPNOTSUPP: the rest went through
  /// pread + pwrite, same bytes). Empty when it ran to the end.
  std::string fallback;
};

/// A file or standard output ("-") through core::AtomicFile, in 256 KiB blocks.
///
/// Copy path (issue 13): after copy_from() accepted the input, records the
/// engine hands over with copy() (untouched) are not written from memory:
/// they become extents copied by copy_file_range(2) from the input file
/// descriptor to the output's at explicit offsets, and the records given
/// with write() (rewritten or inserted) are patches, written with pwrite(2)
/// at their output offset after the extent that spans them. A writer thread
/// runs the queue of extents in order while the caller reads on (at most
/// kQueuedExtents extents of at most kExtentBytes queued: memory stays
/// flat). The bytes are those of the block path.
class FileOutput final : public TsOutput {
 public:
  /// Errors: Io.
  static core::Result<std::unique_ptr<FileOutput>> create(const std::string& path);
  ~FileOutput() override;
  FileOutput(const FileOutput&) = delete;
  FileOutput& operator=(const FileOutput&) = delete;
  /// Turns the copy path on: `input_fd` must be a regular file whose offset
  /// `input_base` is the reader's byte 0, and the output a new regular file
  /// (not "-", not a device or FIFO), nothing written yet. Returns an empty
  /// string when on, else why not (the block path stays).
  std::string copy_from(int input_fd, std::uint64_t input_base);
  bool copies_input() const override { return copier_ != nullptr; }
  core::Result<void> copy(std::span<const std::uint8_t> records, std::uint64_t input_offset) override;
  core::Result<void> write(std::span<const std::uint8_t> records) override;
  core::Result<void> flush() override;
  core::Result<void> finish() override;
  /// After finish() (or a flush()): what the copy path did.
  CopyPathStats copy_stats() const;

  static constexpr std::size_t kExtentBytes = std::size_t{8} << 20;
  static constexpr std::size_t kQueuedExtents = 4;

 private:
  class Copier;
  explicit FileOutput(core::AtomicFile f);
  core::Result<void> flush_buffer();
  core::AtomicFile file_;
  std::vector<std::uint8_t> buf_;
  std::unique_ptr<Copier> copier_;
  std::string copy_refused_;
  std::optional<CopyPathStats> kept_stats_;  // the copier's, after finish()
};

struct UdpOutputOptions {
  /// IP_MULTICAST_TTL (groups) or IP_TTL (unicast); URL ttl= wins; none: the system's (1 for groups).
  std::optional<int> ttl;
  std::size_t packets_per_datagram = 7;  ///< URL pkt_size= wins
  PacketFormat format = kFormat188;      ///< record layout of what write() gets; 188-byte packets go out
};

struct UdpOutputStats {
  std::uint64_t datagrams = 0;
  std::uint64_t packets = 0;
  std::uint64_t short_datagrams = 0;  ///< sent with fewer packets than packets_per_datagram (flushes)
};

/// TS over UDP as an output: datagrams of `packets_per_datagram` 188-byte packets.
class UdpOutput final : public TsOutput {
 public:
  /// Errors: InvalidArgument (bad URL or TTL), Io.
  static core::Result<std::unique_ptr<UdpOutput>> open(const UdpUrl& url, UdpOutputOptions options);
  ~UdpOutput() override;
  UdpOutput(const UdpOutput&) = delete;
  UdpOutput& operator=(const UdpOutput&) = delete;
  core::Result<void> write(std::span<const std::uint8_t> records) override;
  core::Result<void> flush() override;
  core::Result<void> finish() override { return flush(); }
  const UdpOutputStats& stats() const { return stats_; }

 private:
  UdpOutput(int fd, UdpUrl url, UdpOutputOptions options, std::uint32_t dest_be);
  core::Result<void> send();
  int fd_;
  UdpUrl url_;
  UdpOutputOptions options_;
  std::uint32_t dest_be_;
  std::vector<std::uint8_t> dgram_;
  UdpOutputStats stats_;
};

struct PacingOptions {
  PacketFormat format = kFormat188;
  /// Rate for a stream without PCR (until one comes), bit/s of 188-byte packets.
  double fallback_bps = 5e6;
  /// Records held while waiting for the next PCR before the fallback rate is used.
  std::size_t max_pending = 16384;  ///< about 3 MB
  std::size_t group = 7;            ///< records released together (one datagram)
  /// Tests: where sleeping happens (default: an absolute clock_nanosleep on
  /// CLOCK_MONOTONIC, TIMER_ABSTIME, to spin_us before the deadline, then a
  /// spin on the clock up to it).
  std::function<void(std::chrono::steady_clock::time_point)> sleep_until;
  /// The last part of each wait spent spinning instead of sleeping (µs).
  int spin_us = 50;
  /// > 0: ask for SCHED_FIFO at this priority (1..99) for the thread that
  /// paces. Where it is not permitted (no CAP_SYS_NICE, no rtprio limit) the
  /// thread stays on normal scheduling, with a warning (PacingStats::scheduling).
  int fifo_priority = 0;
  /// The playout ends here (--duration): records due later are dropped, and
  /// nothing is slept for past it (the reader runs up to a block ahead).
  std::optional<std::chrono::steady_clock::time_point> stop_at;
};

struct PacingStats {
  std::uint16_t pcr_pid = kNullPid;  ///< kNullPid: none seen
  std::uint64_t pcrs = 0;
  std::uint64_t discontinuities = 0;   ///< new time bases (jumps, discontinuity_indicator)
  std::uint64_t fallback_packets = 0;  ///< paced at a rate instead of by PCR
  std::uint64_t late_groups = 0;       ///< released after their time (the writer was late)
  double max_late_s = 0;               ///< the latest release behind its time
  double paced_s = 0;                  ///< stream time covered
  /// Groups held back after a stall so that the catch-up goes at most at 4
  /// times the stream's rate (no burst) instead of all at once.
  std::uint64_t catchup_groups = 0;
  std::string scheduling = "normal";  ///< "normal" | "fifo" (PacingOptions::fifo_priority granted)
  bool stopped = false;               ///< PacingOptions::stop_at reached: the rest was dropped
  std::uint64_t packets_sent = 0;     ///< records handed to the output (fewer than written when stopped)
  /// PCRs off the timeline that the next PCR showed to be outliers (a damaged
  /// or stray PCR): skipped, where each restarted the pacing twice.
  std::uint64_t pcr_outliers = 0;
};

/// Real-time playout: a TsOutput decorator that paces by the PCR (see above).
class PacedOutput final : public TsOutput {
 public:
  PacedOutput(TsOutput& inner, PacingOptions options);
  core::Result<void> write(std::span<const std::uint8_t> records) override;
  /// Releases what is held at the current rate estimate, then flushes `inner`.
  core::Result<void> flush() override;
  core::Result<void> finish() override;
  const PacingStats& stats() const { return stats_; }
  /// Fallbacks taken, one line each.
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  using TimePoint = std::chrono::steady_clock::time_point;
  core::Result<void> on_pcr(std::int64_t pcr, bool discontinuity);
  core::Result<void> release_over(TimePoint from, TimePoint to);  // pending_ spread over (from, to]
  core::Result<void> release_at_rate(double bps);
  void sleep_until(TimePoint t);
  TsOutput& inner_;
  PacingOptions options_;
  std::vector<std::uint8_t> pending_;  // whole records since the last PCR packet (inclusive of the new one)
  bool anchored_ = false;
  // PCRs off the timeline since the last good one: the next ones tell outliers
  // (a PCR that follows the old timeline) from a new base (two that follow each other).
  std::optional<std::int64_t> suspect_pcr_;
  std::uint32_t suspects_ = 0;
  std::int64_t pcr_anchor_ = 0;  // 27 MHz, unwrapped
  std::int64_t last_pcr_ = 0;    // unwrapped
  TimePoint wall_anchor_{};      // wall time of pcr_anchor_
  TimePoint last_time_{};        // time given to the last released record
  TimePoint last_sent_{};        // when the last group was actually written
  double rate_bps_ = 0;          // last measured rate (0: none yet)
  bool warned_no_pcr_ = false;
  PacingStats stats_;
  std::vector<std::string> warnings_;
};

}  // namespace signts::ts
