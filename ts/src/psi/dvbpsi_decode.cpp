// SPDX-License-Identifier: MIT
// libdvbpsi adapter, read side: one complete, CRC-checked section -> our value
// type. This file and dvbpsi_generate.cpp are the only ones that include
// <dvbpsi/...>. libdvbpsi 1.3 decodes only from TS packets, so the section is
// packetised by our SectionPacketizer and pushed into a fresh decoder.
// libdvbpsi headers need the C integer types and ssize_t first.
#include <sys/types.h>

#include <cstddef>
#include <cstdint>

// clang-format off
#include <dvbpsi/dvbpsi.h>
#include <dvbpsi/descriptor.h>
#include <dvbpsi/pat.h>
#include <dvbpsi/pmt.h>
#include <dvbpsi/psi.h>
// clang-format on

#include <array>
#include <memory>
#include <string>

#include "signts/ts/psi_tables.hpp"
#include "signts/ts/section.hpp"

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

namespace {
constexpr std::uint16_t kScratchPid = 0x0100;  // any PID: the decoder never sees another

struct PatDeleter {
  void operator()(dvbpsi_pat_t* p) const { dvbpsi_pat_delete(p); }
};
struct PmtDeleter {
  void operator()(dvbpsi_pmt_t* p) const { dvbpsi_pmt_delete(p); }
};

std::vector<Descriptor> convert_descriptors(const dvbpsi_descriptor_t* d) {
  std::vector<Descriptor> out;
  for (; d != nullptr; d = d->p_next)
    out.push_back(Descriptor{d->i_tag, {d->p_data, d->p_data + d->i_length}});
  return out;
}

PatTable convert(const dvbpsi_pat_t& p) {
  PatTable t{p.i_ts_id, p.i_version, p.b_current_next, {}};
  for (const dvbpsi_pat_program_t* prog = p.p_first_program; prog != nullptr; prog = prog->p_next)
    t.programs.push_back(PatProgram{prog->i_number, prog->i_pid});
  return t;
}

PmtTable convert(const dvbpsi_pmt_t& p) {
  PmtTable t;
  t.program_number = p.i_program_number;
  t.version = p.i_version;
  t.current_next = p.b_current_next;
  t.pcr_pid = p.i_pcr_pid;
  t.descriptors = convert_descriptors(p.p_first_descriptor);
  for (const dvbpsi_pmt_es_t* es = p.p_first_es; es != nullptr; es = es->p_next)
    t.streams.push_back(PmtStream{es->i_type, es->i_pid, convert_descriptors(es->p_first_descriptor)});
  return t;
}

// Owns a dvbpsi handle and the table its callback hands over.
template <class Table, class Deleter, void (*Detach)(dvbpsi_t*)>
struct Decoding {
  std::unique_ptr<Table, Deleter> table;
  dvbpsi_t* handle = dvbpsi_new(nullptr, DVBPSI_MSG_NONE);
  bool attached = false;
  ~Decoding() {
    if (handle == nullptr) return;
    if (attached) Detach(handle);
    dvbpsi_delete(handle);
  }
  static void on_table(void* self, Table* t) {  // trampoline: take ownership at once
    auto* d = static_cast<Decoding*>(self);
    d->table.reset(t);
  }
  void push(std::span<const std::uint8_t> section) {
    std::vector<Packet> packets;
    SectionPacketizer(kScratchPid).packetize(section, packets);
    for (const Packet& p : packets) {
      std::array<std::uint8_t, kPacketSize> copy = p.bytes;  // dvbpsi_packet_push takes a non-const pointer
      dvbpsi_packet_push(handle, copy.data());
    }
  }
};

Result<void> precheck(std::span<const std::uint8_t> section, std::uint8_t table_id, const char* what) {
  SIGNTS_RETURN_IF_ERROR(validate_section(section));
  if (section[0] != table_id || (section[1] & 0x80) == 0)
    return Error(ErrorCode::BadSection, std::string(what) + ": unexpected table_id or short form");
  if (section[6] != 0 || section[7] != 0)
    return Error(ErrorCode::BadSection, std::string(what) + ": only single-section tables are supported");
  return {};
}
}  // namespace

Result<PatTable> decode_pat(std::span<const std::uint8_t> section) {
  SIGNTS_RETURN_IF_ERROR(precheck(section, 0x00, "PAT"));
  Decoding<dvbpsi_pat_t, PatDeleter, dvbpsi_pat_detach> d;
  if (d.handle == nullptr) throw std::bad_alloc();
  d.attached = dvbpsi_pat_attach(d.handle, &decltype(d)::on_table, &d);
  if (!d.attached) throw std::bad_alloc();
  d.push(section);
  if (!d.table) return Error(ErrorCode::BadSection, "PAT: libdvbpsi did not accept the section");
  return convert(*d.table);
}

Result<PmtTable> decode_pmt(std::span<const std::uint8_t> section) {
  SIGNTS_RETURN_IF_ERROR(precheck(section, 0x02, "PMT"));
  const auto program = static_cast<std::uint16_t>((section[3] << 8) | section[4]);  // program_number
  Decoding<dvbpsi_pmt_t, PmtDeleter, dvbpsi_pmt_detach> d;
  if (d.handle == nullptr) throw std::bad_alloc();
  d.attached = dvbpsi_pmt_attach(d.handle, program, &decltype(d)::on_table, &d);
  if (!d.attached) throw std::bad_alloc();
  d.push(section);
  if (!d.table) return Error(ErrorCode::BadSection, "PMT: libdvbpsi did not accept the section");
  return convert(*d.table);
}

}  // namespace signts::ts
