// SPDX-License-Identifier: MIT
// libdvbpsi adapter, write side: our PatTable / PmtTable -> one section with
// CRC_32 (libdvbpsi computes it). A table that libdvbpsi would split over
// several sections is rejected: a PMT must fit one section (§2.4.4.8).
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

#include <memory>
#include <string>

#include "signts/ts/psi_tables.hpp"
#include "signts/ts/section.hpp"

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

namespace {
struct HandleDeleter {
  void operator()(dvbpsi_t* h) const { dvbpsi_delete(h); }
};
struct SectionsDeleter {
  void operator()(dvbpsi_psi_section_t* s) const { dvbpsi_DeletePSISections(s); }
};
using Handle = std::unique_ptr<dvbpsi_t, HandleDeleter>;
using Sections = std::unique_ptr<dvbpsi_psi_section_t, SectionsDeleter>;

Handle new_handle() {
  Handle h(dvbpsi_new(nullptr, DVBPSI_MSG_NONE));
  if (!h) throw std::bad_alloc();
  return h;
}

Result<std::vector<std::uint8_t>> single_section(Sections s, const char* what) {
  if (!s) throw std::bad_alloc();
  if (s->p_next != nullptr)
    return Error(ErrorCode::SectionTooLong, std::string(what) + " does not fit one 1024-byte section");
  const std::uint8_t* end = s->p_payload_end + (s->b_syntax_indicator ? 4 : 0);  // CRC_32 follows payload
  return std::vector<std::uint8_t>(static_cast<const std::uint8_t*>(s->p_data), end);
}

Result<void> check_descriptors(const std::vector<Descriptor>& list) {
  for (const Descriptor& d : list)
    if (d.data.size() > 255)
      return Error(ErrorCode::InvalidArgument, "descriptor tag " + std::to_string(d.tag) + " over 255 bytes");
  return {};
}

std::size_t descriptors_size(const std::vector<Descriptor>& list) {
  std::size_t n = 0;
  for (const Descriptor& d : list) n += 2 + d.data.size();
  return n;
}
}  // namespace

std::size_t pmt_section_size(const PmtTable& pmt) {
  // 12 header bytes (table_id .. program_info_length), loops, 4 CRC bytes
  std::size_t n = 12 + descriptors_size(pmt.descriptors) + 4;
  for (const PmtStream& es : pmt.streams) n += 5 + descriptors_size(es.descriptors);
  return n;
}

Result<std::vector<std::uint8_t>> generate_pat(const PatTable& pat) {
  if (8 + 4 * pat.programs.size() + 4 > kMaxPsiSectionSize)
    return Error(ErrorCode::SectionTooLong, "PAT does not fit one 1024-byte section");
  Handle h = new_handle();
  dvbpsi_pat_t t;
  dvbpsi_pat_init(&t, pat.transport_stream_id, pat.version & 0x1F, pat.current_next);
  for (const PatProgram& p : pat.programs) dvbpsi_pat_program_add(&t, p.program_number, p.pid);
  Sections s(dvbpsi_pat_sections_generate(h.get(), &t, 253));  // 253 programs fill 1024 bytes
  dvbpsi_pat_empty(&t);
  return single_section(std::move(s), "PAT");
}

Result<std::vector<std::uint8_t>> generate_pmt(const PmtTable& pmt) {
  SIGNTS_RETURN_IF_ERROR(check_descriptors(pmt.descriptors));
  for (const PmtStream& es : pmt.streams) SIGNTS_RETURN_IF_ERROR(check_descriptors(es.descriptors));
  if (pmt_section_size(pmt) > kMaxPsiSectionSize)
    return Error(ErrorCode::SectionTooLong, "PMT of " + std::to_string(pmt_section_size(pmt)) +
                                                " bytes does not fit one 1024-byte section");
  Handle h = new_handle();
  dvbpsi_pmt_t t;
  dvbpsi_pmt_init(&t, pmt.program_number, pmt.version & 0x1F, pmt.current_next, pmt.pcr_pid);
  for (const Descriptor& d : pmt.descriptors)
    dvbpsi_pmt_descriptor_add(&t, d.tag, static_cast<std::uint8_t>(d.data.size()),
                              const_cast<std::uint8_t*>(d.data.data()));  // libdvbpsi copies the bytes
  for (const PmtStream& es : pmt.streams) {
    dvbpsi_pmt_es_t* e = dvbpsi_pmt_es_add(&t, es.stream_type, es.pid);
    if (e == nullptr) throw std::bad_alloc();
    for (const Descriptor& d : es.descriptors)
      dvbpsi_pmt_es_descriptor_add(e, d.tag, static_cast<std::uint8_t>(d.data.size()),
                                   const_cast<std::uint8_t*>(d.data.data()));
  }
  Sections s(dvbpsi_pmt_sections_generate(h.get(), &t));
  dvbpsi_pmt_empty(&t);
  return single_section(std::move(s), "PMT");
}

}  // namespace signts::ts
