// SPDX-License-Identifier: MIT
#pragma once
// TS inputs and outputs of mux, demux, bitrate and relay: a file, "-"
// (standard input or output) or udp://ADDRESS:PORT (ts/include/signts/ts/io.hpp),
// the options that go with them, and what they report at the end.
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "json_out.hpp"
#include "signts/ts/demux.hpp"
#include "signts/ts/io.hpp"
#include "signts/ts/mux.hpp"

namespace signts::tools {

class ArgParser;

/// --udp-timeout S, --duration S.
void add_ts_input_options(ArgParser& args);
/// --ttl N, --realtime, --realtime-rate RATE.
void add_ts_output_options(ArgParser& args);

/// An opened TS input.
struct TsInput {
  std::unique_ptr<ts::ByteSource> source;
  ts::UdpSource* udp = nullptr;    ///< set for udp:// (owned by `source`)
  std::string name;                ///< as given
  bool live = false;               ///< udp://, or --duration: SIGINT/SIGTERM end the input cleanly
  std::string read_ahead_refused;  ///< enable_read_ahead() left the input as it was (why)
  /// True once a signal or --duration ended the input (not its own end).
  std::function<bool()> stopped = [] { return false; };
  /// Warnings (ignored URL keys, loss) and why a live input ended, on stderr.
  void report(const std::string& command, int verbosity) const;
  /// The warning lines report() prints (each named), for a JSON report's `warnings`.
  std::vector<std::string> warnings() const;
  /// An error opening the reader, named: for udp:// with nothing received, why.
  core::Error explain(const core::Error& e) const;
  /// The "input" member of a --json report (null for a file).
  Json json() const;
};

/// Opens IN (file, "-", udp://). Live inputs install the SIGINT/SIGTERM
/// handlers so that a signal ends the input (the run then finishes normally).
/// Errors: InvalidArgument (bad URL or option: usage), Io.
/// `duration_on_input` false: --duration is left to the caller (the live mux
/// counts it in programme time).
core::Result<TsInput> open_ts_input(const std::string& spec, const ArgParser& args,
                                    bool duration_on_input = true);

/// An opened TS output: a file (AtomicFile), "-" or udp://, paced by the PCR with --realtime.
struct TsOutputChain {
  std::unique_ptr<ts::TsOutput> base;
  std::unique_ptr<ts::PacedOutput> paced;
  ts::UdpOutput* udp = nullptr;
  std::string name;
  std::string copy_refused;  ///< enable_copy_path() did not ask the file (why)
  ts::TsOutput& sink() { return paced ? static_cast<ts::TsOutput&>(*paced) : *base; }
  void report(const std::string& command, int verbosity) const;
  /// The warning lines report() prints (each named), for a JSON report's `warnings`.
  std::vector<std::string> warnings() const;
  /// The "udp_output" member of a --json report (null unless udp://).
  Json json() const;
  /// The "realtime" member (null without --realtime).
  Json realtime_json() const;
  /// What the copy path did (decision 0011); `fallback` says why it is off.
  ts::CopyPathStats copy_path() const;
  /// The "copy_path" member of the mux report.
  Json copy_path_json() const;
};

/// File to file (a regular input file, no --realtime, a new regular output
/// file): turns on the copy path of ts::FileOutput, so that untouched
/// packets are copied inside the kernel by a writer thread (decision 0011).
/// `mode` "on" always, "off" never, "auto" only when a CPU is idle (the
/// 1-minute load average is below the CPUs less one): on this kernel the
/// in-kernel copy costs more CPU than write() from memory, so the copy path
/// only pays off when the writer thread has a core of its own. Otherwise, or
/// when copy_file_range cannot copy between the two files, the block path
/// stays and copy_path().fallback says why. "auto" also stays off when
/// `second_cpu_taken` says another thread has the second CPU (the read-ahead).
void enable_copy_path(TsInput& in, TsOutputChain& out, const std::string& mode,
                      const std::string& second_cpu_taken = "");

/// --read-ahead MODE (bitrate, demux, mux: the commands that read a whole file).
void add_read_ahead_option(ArgParser& args);
/// Checks --read-ahead; "" or why it is wrong (usage).
std::string read_ahead_mode(const ArgParser& args, std::string& mode);
/// Before the reader opens: a file input (not live, not a pipe or socket) is
/// read by a read-ahead thread into a ring of 1 MiB blocks that the reader
/// parses in place (ts::FileSource::read_ahead, decision 0015). `mode` "on"
/// always, "off" never, "auto" whenever there are two CPUs or more, whatever
/// the load (measured: no loss with both cores busy), unless
/// `second_cpu_taken` says why not (mux with --copy-path on: the copy path's
/// writer thread has it). Otherwise in.read_ahead_refused says why (reported with -v).
void enable_read_ahead(TsInput& in, const std::string& mode, const std::string& second_cpu_taken = "",
                       const ts::ReadAheadOptions& options = {});
/// mux: whether enable_copy_path() will try the copy path for output `out`
/// (a file, no --realtime, `mode` on, or auto with an idle CPU).
bool copy_path_planned(const std::string& out, const ArgParser& args, const std::string& mode);

/// Opens OUT for records of `format`. Errors: InvalidArgument (usage), Io.
core::Result<TsOutputChain> open_ts_output(const std::string& spec, const ArgParser& args,
                                           ts::PacketFormat format);

/// SIGINT/SIGTERM set a flag (lock-free, so a handler may set it) that
/// live inputs, --realtime and the live mux look at. Installed by the
/// open_ts_* functions for live use; idempotent.
/// The `udp_input`, `udp_output` and `realtime` members of a command's --json report.
void add_io_json(Json& j, const TsInput& in, const TsOutputChain& out);

void install_io_stop_signals();
bool io_stop_requested();
const std::atomic<bool>* io_stop_flag();

/// `signts mux --motion udp://...` (mux_live_cli.cpp): --delay MS.
void add_mux_live_options(ArgParser& args);
/// Runs the live mux; returns the exit code.
int mux_live_command(const ArgParser& args, const std::string& in, const std::string& out,
                     const std::string& motion, ts::MuxConfig cfg);

/// "0x0102".
std::string pid_hex(std::uint16_t pid);
/// A file or pipe sent to a udp:// output without --realtime goes at full
/// speed (60 s of a 16 Mbit/s stream in half a second: a receiver drops what
/// it cannot take): the warning to give, or empty.
std::string full_speed_udp_warning(const std::string& in, const std::string& out, const ArgParser& args);
/// The motion PID switches of a demux (joined recordings), one line each.
std::vector<std::string> pid_switch_notes(const ts::DemuxStats& s);
/// --replace-motion (file and live mux): one line on stderr per motion PID taken out.
void say_replaced_motion(const std::string& in, const ts::MuxStats& s);

/// What the packet reader left out of a damaged or cut input, one line each
/// (bytes skipped to find the packets again, an incomplete packet at the end);
/// `fate` says what that means for the command ("not in the output", "not read").
std::vector<std::string> reader_notes(const ts::ReaderStats& r, const std::string& fate);
/// --replace-motion: `replaced_pids` and `replaced_packets` in a mux report.
void add_replaced_motion_json(Json& j, const ts::MuxStats& s);

/// Exit code for an open error: 2 for InvalidArgument, else `otherwise`.
int ts_io_exit_code(const core::Error& e, int otherwise);

}  // namespace signts::tools
