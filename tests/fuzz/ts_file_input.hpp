// SPDX-License-Identifier: MIT
#pragma once
// The file half of the TS targets (docs/design/fuzzing.md): the input as an
// anonymous memory file, read by FileSource through its read-ahead thread in
// blocks of a few hundred bytes (tiny_block), pinned when asked, so that
// records, carries, resyncs and held blocks cross block ends.
#include <memory>
#include <optional>
#include <span>

#include "fuzz_target.hpp"
#include "signts/ts/packet_reader.hpp"

namespace signts::fuzz {

class ReadAheadInput {
 public:
  explicit ReadAheadInput(std::span<const std::uint8_t> input, std::size_t pinned_slots = 0) : file_(input) {
    if (file_.path().empty()) return;  // no memory file here: the target skips its file half
    auto src = ts::FileSource::open(file_.path());
    FUZZ_CHECK(src);
    src_ = std::move(*src);
    ts::ReadAheadOptions o;
    o.block_bytes = tiny_block(input.size());
    o.pinned_slots = pinned_slots;
    FUZZ_CHECK(src_->read_ahead(o).empty());
    auto reader = ts::PacketReader::open(*src_);
    FUZZ_CHECK(reader);  // the callers opened the same bytes from memory first
    reader_.emplace(std::move(*reader));
  }
  /// Null when the memory file could not be made.
  ts::PacketReader* reader() { return reader_ ? &*reader_ : nullptr; }

 private:
  MemFile file_;
  std::unique_ptr<ts::FileSource> src_;
  std::optional<ts::PacketReader> reader_;
};

}  // namespace signts::fuzz
