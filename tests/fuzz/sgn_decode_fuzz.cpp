// SPDX-License-Identifier: MIT
// .sgn bytes -> decode_stream() (strict) and StreamDecoder (lenient), for the
// codec SIGNTS_FUZZ_CODEC. The same source is compiled once per codec (see
// CMakeLists.txt); the harness sets codec_id in every stream header to that
// codec and rewrites the header crc32, so mutations reach the codec's
// table parsing and access-unit decoder instead of stopping at the CRC.
// Properties: a strict decode that succeeds gives the same frames as the
// lenient decoder, StreamDecoder::check() counts what push() counts, and no
// access unit yields more than 64 frames. A codec that accounts for its bits
// (v4, eval's es_kbps_split) counts every bit of the units it reads once.
#include <cmath>
#include <memory>
#include <vector>

#include "fuzz_target.hpp"
#include "signts/codec/codec.hpp"
#include "signts/codec/stream_decoder.hpp"
#include "signts/core/crc32.hpp"

#ifndef SIGNTS_FUZZ_CODEC
#error "compile with -DSIGNTS_FUZZ_CODEC=<codec_id>"
#endif

using namespace signts::codec;

namespace {
// Units: type u8, length u16, payload. Header payload: 'SGNT', version, codec_id, ..., crc32.
void force_codec(std::vector<std::uint8_t>& s, std::uint8_t codec) {
  std::size_t off = 0;
  while (off + kUnitHeaderSize <= s.size()) {
    const std::size_t len = (std::size_t{s[off + 1]} << 8) | s[off + 2];
    const std::size_t payload = off + kUnitHeaderSize;
    if (len > s.size() - payload) return;
    if (s[off] == static_cast<std::uint8_t>(UnitType::StreamHeader) && len >= 10) {
      s[payload + 5] = codec;
      const auto body = std::span<const std::uint8_t>(s).subspan(payload, len - 4);
      const std::uint32_t crc = signts::core::crc32_mpeg2(body);
      for (int i = 0; i < 4; ++i) s[payload + len - 4 + i] = static_cast<std::uint8_t>(crc >> (24 - 8 * i));
    }
    off = payload + len;
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> sgn(data, data + size);
  force_codec(sgn, SIGNTS_FUZZ_CODEC);
  auto strict = decode_stream(sgn);
  StreamDecoder lenient;
  std::vector<Frame> frames;
  lenient.push(sgn, 0, frames);
  const auto& st = lenient.stats();
  FUZZ_CHECK(st.frames == frames.size());
  FUZZ_CHECK(st.frames <= 64 * st.access_units);
  StreamDecoder checked;  // check() (demux --es): the counts of push(), no frames made
  checked.check(sgn);
  const auto& ck = checked.stats();
  FUZZ_CHECK(ck.frames == st.frames && ck.access_units == st.access_units &&
             ck.damaged_units == st.damaged_units && ck.first_problem == st.first_problem);
  if (!strict) return 0;
  FUZZ_CHECK(strict->header.codec == static_cast<CodecId>(SIGNTS_FUZZ_CODEC));
  FUZZ_CHECK(strict->frames.size() <= 64 * strict->access_units);
  FUZZ_CHECK(strict->frames.size() == frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) FUZZ_CHECK(strict->frames[i].bones == frames[i].bones);
  // The bit account (a decoder of the first header, the access units in turn).
  auto units = split_units(sgn);
  if (!units) return 0;
  std::unique_ptr<Decoder> dec;
  BitAccount account;
  std::size_t bytes = 0, decoded = 0;
  std::vector<Frame> out;
  for (const Unit& u : *units) {
    if (u.type == UnitType::StreamHeader) {
      if (dec) continue;
      auto h = parse_stream_header(u.payload);
      if (!h) return 0;
      auto d = create_decoder(*h);
      if (!d) return 0;
      dec = std::move(*d);
      if (!dec->account_bits(&account)) return 0;
      continue;
    }
    if (!dec) continue;
    out.clear();
    if (!dec->decode(u.payload, out)) break;
    bytes += u.payload.size();
    ++decoded;
  }
  double sum = account.frame_bits;
  for (double g : account.group_bits) {
    FUZZ_CHECK(g >= -1e-6);
    sum += g;
  }
  FUZZ_CHECK(account.units == decoded);
  FUZZ_CHECK(std::fabs(sum - 8.0 * static_cast<double>(bytes)) <= 1e-6 * (1.0 + static_cast<double>(bytes)));
  return 0;
}
