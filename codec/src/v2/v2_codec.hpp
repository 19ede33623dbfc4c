// SPDX-License-Identifier: MIT
#pragma once
// Codec v2 encoder and decoder (docs/format/v2.md): one V2Frame per access
// unit. Internal header: v3 builds its header and its frames with these.
#include <memory>

#include "signts/codec/codec.hpp"
#include "signts/core/bit_reader.hpp"
#include "signts/core/bit_writer.hpp"
#include "v2_frame.hpp"

namespace signts::codec::v2 {

/// Puts v2_parameters and v2_components into `h.tables` and sets
/// kHeaderTablesTrained from `config`. The component table comes from
/// `config.tables` (a v2_statistics table, thresholded with
/// config.stddev_threshold, or a ready v2_components table), or, when that is
/// empty, from statistics of `clip`'s own frames with mean defaults.
/// Errors: InvalidConfig (no usable table in config.tables, or a bad one).
core::Result<FrameTables> prepare_header(StreamHeader& h, const Clip& clip, const EncoderConfig& config);
/// Parses the tables of a v2 or v3 stream header. Errors: NotFound (missing
/// table), and the table parsers' errors (detail names the table).
core::Result<FrameTables> load_tables(const StreamHeader& h);

/// Codes `frame` and appends its byte-aligned V2Frame to `w`.
void encode_frame(const Frame& frame, const FrameTables& t, core::BitWriter& w);
/// Reads one V2Frame (padding included) from `r` and reconstructs it.
/// Errors: those of read_frame() and reconstruct(), offsets in r's span.
core::Result<void> decode_frame(core::BitReader& r, const FrameTables& t, const StreamHeader& h, Frame& out);

core::Result<std::unique_ptr<Encoder>> make_encoder(StreamHeader header, const Clip& clip,
                                                    const EncoderConfig& config);
/// Errors: BadValue (frames_per_au != 1), load_tables() errors.
core::Result<std::unique_ptr<Decoder>> make_decoder(const StreamHeader& header);

}  // namespace signts::codec::v2
