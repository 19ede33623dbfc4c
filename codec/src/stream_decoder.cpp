// SPDX-License-Identifier: MIT
#include "signts/codec/stream_decoder.hpp"

#include <algorithm>
#include <cmath>

namespace signts::codec {

void StreamDecoder::note(const std::string& problem) {
  if (stats_.first_problem.empty()) stats_.first_problem = problem;
}

void StreamDecoder::push(core::ByteSpan payload, std::optional<std::int64_t> pts_90k,
                         std::vector<Frame>& out) {
  feed(payload, pts_90k, &out);
}

void StreamDecoder::push_continued(core::ByteSpan payload, std::vector<Frame>& out) {
  feed(payload, next_pts_, &out);
}

void StreamDecoder::check(core::ByteSpan payload) { feed(payload, std::nullopt, nullptr); }

// out == nullptr: check the access units only.
void StreamDecoder::feed(core::ByteSpan payload, std::optional<std::int64_t> pts_90k,
                         std::vector<Frame>* out) {
  ++stats_.payloads;
  auto units = split_units(payload);
  if (!units) {
    ++stats_.bad_framing;
    note("payload " + std::to_string(stats_.payloads - 1) + ": " + units.error().message());
    next_pts_.reset();
    return;
  }
  std::optional<std::int64_t> pts = pts_90k;
  // The PTS past the frames of access units `from` (the decoder's header).
  const auto advance = [&](std::span<const core::ByteSpan> from) {
    if (!pts || !decoder_) return;
    const FrameRate rate = decoder_->header().rate;
    double frames = 0;
    for (core::ByteSpan a : from) frames += static_cast<double>(frames_in_access_unit(decoder_->header(), a));
    pts = *pts + static_cast<std::int64_t>(std::llround(frames * 90000.0 * rate.den / rate.num));
  };
  // Access units before the first header of the stream (a packed PES that a
  // late start or a join began mid-way): skipped, and once a header follows
  // in this payload the PTS moves on past their frames, as for decoded ones.
  std::vector<core::ByteSpan> skipped;
  for (const Unit& u : *units) {
    if (u.type == UnitType::StreamHeader) {
      take_header(u.payload);
      if (!skipped.empty()) advance(skipped);
      skipped.clear();
      continue;
    }
    if (!decoder_) skipped.push_back(u.payload);
    take_access_unit(u.payload, pts, out);
    // A further access unit in the same payload starts where this one's frames end,
    // whether or not this one could be decoded (docs/format/ts-carriage.md §1.1).
    advance(std::span<const core::ByteSpan>(&u.payload, 1));
  }
  next_pts_ = pts;
}

void StreamDecoder::take_header(core::ByteSpan payload) {
  ++stats_.headers;
  if (decoder_ && std::equal(payload.begin(), payload.end(), header_bytes_.begin(), header_bytes_.end()))
    return;
  auto h = parse_stream_header(payload);
  if (!h) {
    ++stats_.bad_headers;
    note("stream header " + std::to_string(stats_.headers - 1) + ": " + h.error().message());
    return;
  }
  auto d = create_decoder(*h);
  if (!d) {
    ++stats_.bad_headers;
    note("stream header " + std::to_string(stats_.headers - 1) + ": " + d.error().message());
    return;
  }
  if (decoder_ && damaged_run_ > 0 && decoder_->header().codec != h->codec) {
    stats_.damaged_units -= damaged_run_;
    stats_.skipped_before_header += damaged_run_;
    stats_.first_problem = problem_before_run_;
  }
  damaged_run_ = 0;
  decoder_ = std::move(d).value();
  header_bytes_.assign(payload.begin(), payload.end());
  ++stats_.decoder_changes;
}

void StreamDecoder::take_access_unit(core::ByteSpan payload, std::optional<std::int64_t> pts_90k,
                                     std::vector<Frame>* frames) {
  if (!decoder_) {
    ++stats_.skipped_before_header;
    return;
  }
  const auto damaged = [&](const core::Error& e) {
    if (damaged_run_++ == 0) problem_before_run_ = stats_.first_problem;
    ++stats_.damaged_units;
    note("access unit " + std::to_string(stats_.access_units + stats_.damaged_units - 1) + ": " +
         e.message());
  };
  const std::size_t held_before = decoder_->held_units();
  const auto held = [&] {
    if (decoder_->held_units() == held_before) return false;
    ++stats_.held_units;
    return drop_held_;
  };
  if (frames == nullptr) {
    auto n = decoder_->check(payload);
    if (!n) return damaged(n.error());
    damaged_run_ = 0;
    if (held()) return;
    ++stats_.access_units;
    stats_.frames += *n;
    return;
  }
  std::vector<Frame>& out = *frames;
  const std::size_t before = out.size();
  auto r = decoder_->decode(payload, out);
  if (!r) {
    damaged(r.error());
    out.resize(before);
    return;
  }
  damaged_run_ = 0;
  if (held()) {
    out.resize(before);
    return;
  }
  ++stats_.access_units;
  stats_.frames += out.size() - before;
  if (!pts_90k) return;
  const FrameRate rate = decoder_->header().rate;
  for (std::size_t k = before; k < out.size(); ++k) {
    const double offset = static_cast<double>(k - before) * 90000.0 * rate.den / rate.num;
    out[k].pts_90k = *pts_90k + static_cast<std::int64_t>(std::llround(offset));
  }
}

}  // namespace signts::codec
