// SPDX-License-Identifier: MIT
// SessionGate: one sender at a time, and a new session only once it has proved itself.
#include "session_gate.hpp"

#include <gtest/gtest.h>

namespace signts::live::detail {
namespace {
using namespace std::chrono_literals;
using Gate = SessionGate;
using V = Gate::SessionVerdict;

const std::vector<std::uint8_t> kBytes = {0xB5, 0x10, 0, 0, 0, 0, 0, 2};

TEST(SessionGate, StrayDatagramsOfAnotherSessionDoNotEndTheCurrentOne) {
  Gate g;
  const auto t = Gate::Clock::time_point{} + 10s;
  EXPECT_EQ(g.session(std::nullopt, 5, 100, kBytes, t), V::NewSession);
  EXPECT_EQ(g.session(5, 5, 101, kBytes, t + 1ms), V::Continue);
  // Lone datagrams with other session ids (not consecutive): held, then dropped.
  EXPECT_EQ(g.session(5, 9, 7, kBytes, t + 2ms), V::Held);
  EXPECT_EQ(g.session(5, 5, 102, kBytes, t + 3ms), V::Continue);
  EXPECT_EQ(g.session(5, 9, 40, kBytes, t + 4ms), V::Held);
  EXPECT_EQ(g.session(5, 0x99, 0, kBytes, t + 5ms), V::Held);
  EXPECT_EQ(g.session(5, 5, 103, kBytes, t + 6ms), V::Continue);
  EXPECT_EQ(g.stray(), 3u);  // two broken off, one held now
  EXPECT_TRUE(g.take_proven().size() == 1u);
}

TEST(SessionGate, ANewSessionProvesItselfWithThreeConsecutiveDatagrams) {
  Gate g;
  const auto t = Gate::Clock::time_point{} + 10s;
  ASSERT_EQ(g.session(std::nullopt, 5, 100, kBytes, t), V::NewSession);
  EXPECT_EQ(g.session(5, 6, 0, kBytes, t + 1ms), V::Held);
  EXPECT_EQ(g.session(5, 5, 101, kBytes, t + 2ms), V::Continue);  // the old one still going
  EXPECT_EQ(g.session(5, 6, 1, kBytes, t + 3ms), V::Held);
  EXPECT_EQ(g.session(5, 6, 2, kBytes, t + 4ms), V::NewSession);
  EXPECT_EQ(g.take_proven().size(), 3u);
  EXPECT_EQ(g.stray(), 0u);
}

TEST(SessionGate, ASessionSilentForHalfASecondIsReplacedAtOnce) {
  Gate g;
  const auto t = Gate::Clock::time_point{} + 10s;
  ASSERT_EQ(g.session(std::nullopt, 5, 100, kBytes, t), V::NewSession);
  EXPECT_EQ(g.session(5, 6, 0, kBytes, t + 499ms), V::Held);
  EXPECT_EQ(g.session(5, 7, 0, kBytes, t + 500ms), V::NewSession);
  EXPECT_TRUE(g.take_proven().empty());
  EXPECT_EQ(g.stray(), 1u);
}

TEST(SessionGate, OtherSendersAreIgnoredWhileTheFirstIsHeard) {
  Gate g;
  const auto t = Gate::Clock::time_point{} + 10s;
  const Gate::Sender a{0x0100007F, 4000}, b{0x0100007F, 4001};
  EXPECT_EQ(g.sender(a, t), Gate::SenderVerdict::Locked);
  EXPECT_EQ(g.sender(b, t + 1ms), Gate::SenderVerdict::Other);
  EXPECT_TRUE(g.other(b, t + 1ms));
  EXPECT_EQ(g.sender(a, t + 100ms), Gate::SenderVerdict::Locked);
  EXPECT_EQ(g.sender(b, t + 599ms), Gate::SenderVerdict::Other);
  EXPECT_EQ(g.sender(b, t + 600ms), Gate::SenderVerdict::Switched);  // a silent for 500 ms
  EXPECT_EQ(g.sender(a, t + 601ms), Gate::SenderVerdict::Other);
  EXPECT_EQ(*g.locked(), b);
}

}  // namespace
}  // namespace signts::live::detail
