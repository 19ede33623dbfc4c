// SPDX-License-Identifier: MIT
// Real-time playout paced by the PCR (ts/include/signts/ts/io.hpp, PacedOutput).
#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <thread>

#include "signts/ts/io.hpp"
#include "signts/ts/packet.hpp"

namespace signts::ts {

using core::Result;
using Clock = std::chrono::steady_clock;

namespace {
constexpr std::int64_t kMaxPcrStep = kPcrHz;  // more than 1 s between PCRs: a new time base
constexpr double kResyncLateS = 0.5;          // this far behind: restart the time base
constexpr std::int64_t kHalfWrap = kPcrWrap / 2;
// Behind its schedule, the output goes at most this many times the stream's
// rate: a burst-free catch-up that a receiver's buffer absorbs (4: a stall
// of 90 ms is made up in 30 ms; 2 would double the time spent late).
constexpr int kCatchUpRate = 4;

// Sleeps to `t - spin` on the absolute monotonic clock (steady_clock is
// CLOCK_MONOTONIC on Linux): no drift from relative sleeps, and a signal
// (EINTR) just sleeps on to the same deadline. Then spins to `t`.
void precise_sleep_until(Clock::time_point t, std::chrono::microseconds spin) {
  const Clock::time_point wake = t - spin;
  if (Clock::now() < wake) {
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(wake.time_since_epoch()).count();
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  for (int i = 0; i < 10'000'000 && Clock::now() < t; ++i) {  // bounded: a few ms at most
  }
}

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

std::string rate_text(double bps) {
  char b[48];
  std::snprintf(b, sizeof b, "%.3f Mbit/s", bps / 1e6);
  return b;
}
}  // namespace

PacedOutput::PacedOutput(TsOutput& inner, PacingOptions options)
    : inner_(inner), options_(std::move(options)) {
  if (options_.group == 0) options_.group = 1;
  if (!(options_.fallback_bps > 0)) options_.fallback_bps = 5e6;
  options_.spin_us = std::clamp(options_.spin_us, 0, 2000);
  ::prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);  // wake-ups within ~1 µs, not the default 50 µs
  if (options_.fifo_priority > 0) {
    sched_param sp{};
    sp.sched_priority = std::clamp(options_.fifo_priority, 1, 99);
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc == 0) {
      stats_.scheduling = "fifo";
    } else {
      warnings_.push_back(std::string("SCHED_FIFO not permitted (") + std::strerror(rc) +
                          "; needs CAP_SYS_NICE or an rtprio limit): normal scheduling");
    }
  }
}

void PacedOutput::sleep_until(TimePoint t) {
  if (options_.sleep_until) {
    options_.sleep_until(t);
  } else {
    precise_sleep_until(t, std::chrono::microseconds(options_.spin_us));
  }
}

Result<void> PacedOutput::release_over(TimePoint from, TimePoint to) {
  const std::size_t rs = options_.format.record_size;
  const std::size_t n = pending_.size() / rs;
  if (n == 0) return {};
  const auto span = to - from;
  for (std::size_t i = 0; i < n; i += options_.group) {
    const std::size_t k = std::min(options_.group, n - i);
    // The group leaves when its last packet is due (packets evenly spread between the two PCR times).
    TimePoint due = from + span * static_cast<Clock::rep>(i + k) / static_cast<Clock::rep>(n);
    const TimePoint now = Clock::now();
    if (now - due > std::chrono::milliseconds(1)) {
      ++stats_.late_groups;
      stats_.max_late_s = std::max(stats_.max_late_s, std::chrono::duration<double>(now - due).count());
      // Behind (the process lost the CPU): catch up at kCatchUpRate times the
      // stream's rate, not in one burst; the deadlines stay absolute, so the
      // schedule is on time again after a third of the stall.
      const auto min_gap = span * static_cast<Clock::rep>(k) /
                           static_cast<Clock::rep>(kCatchUpRate * static_cast<Clock::rep>(n));
      if (last_sent_ != TimePoint{} && last_sent_ + min_gap > now) {
        due = last_sent_ + min_gap;
        ++stats_.catchup_groups;
      }
    }
    if (options_.stop_at && due > *options_.stop_at) {  // --duration: the playout ends here
      stats_.stopped = true;
      pending_.clear();
      return {};
    }
    if (due > now) sleep_until(due);
    last_sent_ = std::max(due, Clock::now());
    SIGNTS_RETURN_IF_ERROR(inner_.write(std::span<const std::uint8_t>(pending_.data() + i * rs, k * rs)));
    stats_.packets_sent += k;
    SIGNTS_RETURN_IF_ERROR(inner_.flush());
  }
  pending_.clear();
  last_time_ = to;
  return {};
}

Result<void> PacedOutput::release_at_rate(double bps) {
  const std::size_t n = pending_.size() / options_.format.record_size;
  // Carry on from the last release unless that is long past (the stream paused).
  const TimePoint now = Clock::now();
  const TimePoint from =
      last_time_ != TimePoint{} && now - last_time_ < seconds(kResyncLateS) ? last_time_ : now;
  stats_.fallback_packets += n;
  const TimePoint to = from + seconds(static_cast<double>(n * kPacketSize * 8) / bps);
  // The PCR time base stays: the next PCR is due where it belongs (or, more
  // than 1 s on, starts a new base).
  return release_over(from, to);
}

Result<void> PacedOutput::on_pcr(std::int64_t pcr, bool discontinuity) {
  ++stats_.pcrs;
  if (!anchored_) {
    anchored_ = true;
    pcr_anchor_ = last_pcr_ = pcr;
    wall_anchor_ = last_time_ = Clock::now();
    return release_over(last_time_, last_time_);  // what came before the first PCR goes now
  }
  // From an unwrapped PCR to a wire value (they wrap at 2^33 × 300), signed.
  const auto step_from = [pcr](std::int64_t from) {
    std::int64_t d = (pcr - from % kPcrWrap + kPcrWrap) % kPcrWrap;
    return d > kHalfWrap ? d - kPcrWrap : d;
  };
  const std::int64_t step = step_from(last_pcr_);
  const std::size_t n = pending_.size() / options_.format.record_size;
  if (discontinuity || step <= 0 || step > kMaxPcrStep) {
    // One PCR off the timeline: the next one tells. If it follows
    // the old timeline, this one was an outlier (skipped: the packets since the
    // last good PCR are paced up to the next); if not, the base is new.
    // The same for a PCR flagged as a discontinuity: real captures flag stray
    // ones too (the next PCR is back on the old timeline).
    {
      bool confirmed = false;
      if (suspect_pcr_) {
        const std::int64_t from = step_from(*suspect_pcr_);
        confirmed = from > 0 && from <= kMaxPcrStep;
      }
      if (!confirmed && suspects_ < 8) {
        suspect_pcr_ = pcr;
        ++suspects_;
        return {};
      }
    }
    suspect_pcr_.reset();
    suspects_ = 0;
    // A new time base: the packets since the last PCR go at the last rate,
    // and the clock restarts at this PCR.
    ++stats_.discontinuities;
    if (warnings_.size() < 8) {
      char line[160];
      std::snprintf(line, sizeof line,
                    "PCR discontinuity on PID 0x%04X of the input after %.3f s: pacing restarts on the new "
                    "time base",
                    static_cast<unsigned>(stats_.pcr_pid), stats_.paced_s);
      warnings_.push_back(line);
    }
    const double bps = rate_bps_ > 0 ? rate_bps_ : options_.fallback_bps;
    const TimePoint to = last_time_ + seconds(static_cast<double>(n * kPacketSize * 8) / bps);
    SIGNTS_RETURN_IF_ERROR(release_over(last_time_, to));
    pcr_anchor_ = last_pcr_ = pcr;
    wall_anchor_ = to;
    return {};
  }
  if (suspect_pcr_) {  // they were outliers: this PCR follows the timeline
    stats_.pcr_outliers += suspects_;
    suspect_pcr_.reset();
    suspects_ = 0;
  }
  const std::int64_t unwrapped = last_pcr_ + step;
  stats_.paced_s += static_cast<double>(step) / kPcrHz;
  rate_bps_ = static_cast<double>(n * kPacketSize * 8) * kPcrHz / static_cast<double>(step);
  last_pcr_ = unwrapped;
  TimePoint due = wall_anchor_ + seconds(static_cast<double>(unwrapped - pcr_anchor_) / kPcrHz);
  const TimePoint now = Clock::now();
  if (now - due > seconds(kResyncLateS)) {  // the writer fell far behind: do not burst to catch up
    ++stats_.discontinuities;
    pcr_anchor_ = unwrapped;
    wall_anchor_ = due = now;
    last_time_ = std::min(last_time_, now);
  }
  return release_over(last_time_, due);
}

Result<void> PacedOutput::write(std::span<const std::uint8_t> records) {
  const std::size_t rs = options_.format.record_size;
  if (records.size() % rs != 0)
    return core::Error(core::ErrorCode::InvalidArgument,
                       "paced write of " + std::to_string(records.size()) + " bytes is not whole records");
  for (std::size_t o = 0; o < records.size() && !stats_.stopped; o += rs) {
    pending_.insert(pending_.end(), records.begin() + static_cast<std::ptrdiff_t>(o),
                    records.begin() + static_cast<std::ptrdiff_t>(o + rs));
    const std::uint8_t* p = records.data() + o + options_.format.prefix;
    auto view = PacketView::parse(std::span<const std::uint8_t>(p, kPacketSize));
    if (view) {
      const std::optional<Pcr27M> pcr = view->pcr();
      if (pcr && stats_.pcr_pid == kNullPid && view->pid() != kNullPid) stats_.pcr_pid = view->pid();
      if (pcr && view->pid() == stats_.pcr_pid) {
        SIGNTS_RETURN_IF_ERROR(on_pcr(pcr->wire_value(), view->discontinuity_indicator()));
        continue;
      }
    }
    if (pending_.size() / rs >= options_.max_pending) {
      const double bps = rate_bps_ > 0 ? rate_bps_ : options_.fallback_bps;
      if (!warned_no_pcr_) {
        warned_no_pcr_ = true;
        warnings_.push_back(std::string(stats_.pcr_pid == kNullPid ? "no PCR" : "no PCR for a while") +
                            " in " + std::to_string(options_.max_pending) + " packets: paced at " +
                            rate_text(bps) +
                            (rate_bps_ > 0 ? " (the last measured rate)" : " (--realtime-rate)"));
      }
      SIGNTS_RETURN_IF_ERROR(release_at_rate(bps));
    }
  }
  return {};
}

Result<void> PacedOutput::flush() {
  if (!pending_.empty()) {
    const double bps = rate_bps_ > 0 ? rate_bps_ : options_.fallback_bps;
    if (!warned_no_pcr_ && stats_.pcr_pid == kNullPid) {  // an input shorter than max_pending packets
      warned_no_pcr_ = true;
      warnings_.push_back("no PCR in the input: paced at " + rate_text(bps) + " (--realtime-rate)");
    }
    SIGNTS_RETURN_IF_ERROR(release_at_rate(bps));
  }
  return inner_.flush();
}

Result<void> PacedOutput::finish() {
  SIGNTS_RETURN_IF_ERROR(flush());
  return inner_.finish();
}

}  // namespace signts::ts
