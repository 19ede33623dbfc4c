// SPDX-License-Identifier: MIT
#include "signts/live/unit_source.hpp"

#include "signts/codec/stream.hpp"

namespace signts::live {

ReceiverUnitSource::ReceiverUnitSource(Receiver& receiver, std::size_t capacity)
    : capacity_(capacity == 0 ? 1 : capacity) {
  receiver.on_unit([this](const ReceivedUnit& u) { push(u); });
}

void ReceiverUnitSource::push(const ReceivedUnit& unit) {
  ts::LiveUnit u;
  codec::append_unit(u.payload, unit.type, unit.payload);
  u.is_header = unit.type == codec::UnitType::StreamHeader;
  u.random_access = u.is_header;
  u.arrival = unit.arrival;
  std::lock_guard lock(mu_);
  ++received_;
  if (queue_.size() >= capacity_) {
    queue_.pop_front();
    ++dropped_;
  }
  queue_.push_back(std::move(u));
}

std::optional<ts::LiveUnit> ReceiverUnitSource::poll() {
  std::lock_guard lock(mu_);
  if (queue_.empty()) return std::nullopt;
  ts::LiveUnit u = std::move(queue_.front());
  queue_.pop_front();
  return u;
}

bool ReceiverUnitSource::ended() const {
  std::lock_guard lock(mu_);
  return closed_ && queue_.empty();
}

void ReceiverUnitSource::close() {
  std::lock_guard lock(mu_);
  closed_ = true;
}

std::uint64_t ReceiverUnitSource::received() const {
  std::lock_guard lock(mu_);
  return received_;
}

std::uint64_t ReceiverUnitSource::dropped() const {
  std::lock_guard lock(mu_);
  return dropped_;
}

std::size_t ReceiverUnitSource::queued() const {
  std::lock_guard lock(mu_);
  return queue_.size();
}

}  // namespace signts::live
