// SPDX-License-Identifier: MIT
// The one set of PCR rules (signts/ts/pcr_timeline.hpp): continuing steps,
// breaks confirmed one PCR late, isolated outliers rejected, sparse PCRs.
#include "signts/ts/pcr_timeline.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "signts/ts/clock.hpp"

using namespace signts::ts;

namespace {
constexpr std::int64_t kStep = kPcrHz / 25;  // a PCR every 40 ms, 100 packets apart

struct Fed {
  std::vector<PcrStep> steps;
  std::vector<std::size_t> accepted_at;  // which add() returned each step
};

// Feeds (index, wire, discontinuity) triples.
Fed feed(PcrTimeline& t, const std::vector<std::tuple<std::uint64_t, std::int64_t, bool>>& pcrs) {
  Fed f;
  for (std::size_t k = 0; k < pcrs.size(); ++k) {
    const auto& [i, w, d] = pcrs[k];
    for (const PcrStep& s : t.add(i, w, d)) {
      f.steps.push_back(s);
      f.accepted_at.push_back(k);
    }
  }
  return f;
}

std::vector<std::tuple<std::uint64_t, std::int64_t, bool>> clean(int n, std::int64_t start = 0) {
  std::vector<std::tuple<std::uint64_t, std::int64_t, bool>> v;
  for (int k = 0; k < n; ++k)
    v.emplace_back(static_cast<std::uint64_t>(k) * 100, wrap_mod(start + k * kStep, kPcrWrap), false);
  return v;
}
}  // namespace

TEST(PcrTimeline, CleanPcrsContinueAtOnceAndNeverWait) {
  PcrTimeline t;
  const auto pcrs = clean(50);
  for (std::size_t k = 0; k < pcrs.size(); ++k) {
    const auto& [i, w, d] = pcrs[k];
    const PcrSteps s = t.add(i, w, d);
    ASSERT_EQ(s.count, 1u) << k;
    EXPECT_EQ(s.steps[0].kind, k == 0 ? PcrStep::Kind::First : PcrStep::Kind::Continue);
    if (k > 0) {
      EXPECT_EQ(s.steps[0].delta, kStep);
    }
    EXPECT_FALSE(t.holding());
  }
  EXPECT_EQ(t.outliers(), 0u);
}

TEST(PcrTimeline, AnIsolatedCorruptPcrIsRejectedWhateverItsFlags) {
  for (const bool flag : {false, true}) {
    PcrTimeline t;
    auto pcrs = clean(20);
    std::get<1>(pcrs[7]) = 1'234'567'890'123;                    // a value from nowhere (bit errors)
    std::get<2>(pcrs[7]) = flag;                                 // and a false discontinuity_indicator
    std::get<1>(pcrs[12]) = std::get<1>(pcrs[12]) - 5 * kPcrHz;  // a step back
    const Fed f = feed(t, pcrs);
    EXPECT_EQ(t.outliers(), 2u);
    ASSERT_EQ(f.steps.size(), 18u);
    for (std::size_t k = 1; k < f.steps.size(); ++k) EXPECT_EQ(f.steps[k].kind, PcrStep::Kind::Continue) << k;
    EXPECT_EQ(f.steps[7].index, 800u);  // PCR 8 continues from PCR 6
    EXPECT_EQ(f.steps[7].delta, 2 * kStep);
  }
}

TEST(PcrTimeline, ARealDiscontinuityIsConfirmedByTheNextPcr) {
  PcrTimeline t;
  auto pcrs = clean(10);
  for (int k = 5; k < 10; ++k) std::get<1>(pcrs[k]) += 3600 * kPcrHz;  // new base: 1 h later
  std::get<2>(pcrs[5]) = true;
  const Fed f = feed(t, pcrs);
  EXPECT_EQ(t.outliers(), 0u);
  ASSERT_EQ(f.steps.size(), 10u);
  EXPECT_EQ(f.steps[5].kind, PcrStep::Kind::Break);
  EXPECT_EQ(f.steps[5].cause, PcrStep::Cause::Discontinuity);
  EXPECT_EQ(f.steps[5].index, 500u);
  EXPECT_EQ(f.accepted_at[5], 6u);  // known one PCR late
  EXPECT_EQ(f.steps[6].kind, PcrStep::Kind::Continue);
  EXPECT_EQ(f.steps[6].delta, kStep);
}

TEST(PcrTimeline, ALoopBackWithoutTheFlagIsABreakAndAJumpTooFarIsOne) {
  PcrTimeline t;
  auto pcrs = clean(10);
  for (int k = 5; k < 10; ++k) std::get<1>(pcrs[k]) -= 4 * kStep + 10 * kPcrHz;  // spliced back
  const Fed f = feed(t, pcrs);
  ASSERT_EQ(f.steps.size(), 10u);
  EXPECT_EQ(f.steps[5].cause, PcrStep::Cause::Backward);

  PcrTimeline j;
  auto far = clean(10);
  for (int k = 5; k < 10; ++k) std::get<1>(far[k]) += 20 * kPcrHz;  // beyond the 10 s sparse limit
  const Fed g = feed(j, far);
  ASSERT_EQ(g.steps.size(), 10u);
  EXPECT_EQ(g.steps[5].cause, PcrStep::Cause::Jump);
}

TEST(PcrTimeline, SparsePcrsAtTheSamePacketRateAreTimeNotJumps) {
  PcrTimeline t;
  std::vector<std::tuple<std::uint64_t, std::int64_t, bool>> pcrs;
  for (int k = 0; k < 6; ++k)  // a PCR every 2 s, 5000 packets apart
    pcrs.emplace_back(static_cast<std::uint64_t>(k) * 5000, k * 2 * kPcrHz, false);
  pcrs.emplace_back(30000 + 50000, 12 * kPcrHz, false);  // 2 s for 10x the packets: not the same clock
  const Fed f = feed(t, pcrs);
  t.finish();
  ASSERT_EQ(f.steps.size(), 6u);
  for (std::size_t k = 1; k < 6; ++k) {
    EXPECT_EQ(f.steps[k].kind, PcrStep::Kind::Continue);
    EXPECT_TRUE(f.steps[k].sparse);
  }
  EXPECT_EQ(t.outliers(), 1u);  // the last one was held, and nothing confirmed it
}

TEST(PcrTimeline, TheWrapIsAForwardStep) {
  PcrTimeline t;
  const Fed f = feed(t, clean(10, kPcrWrap - 3 * kStep - 1));
  ASSERT_EQ(f.steps.size(), 10u);
  int wraps = 0;
  for (const PcrStep& s : f.steps) wraps += s.wrapped;
  EXPECT_EQ(wraps, 1);
  EXPECT_EQ(t.outliers(), 0u);
}

TEST(PcrTimeline, WithoutRejectionEveryBreakIsTakenAtOnce) {
  PcrTimeline t(PcrTimelineRules{.reject_outliers = false});
  auto pcrs = clean(10);
  std::get<1>(pcrs[4]) = 1'000'000'000'000;  // 37 s ahead
  const Fed f = feed(t, pcrs);
  EXPECT_EQ(f.steps.size(), 10u);
  EXPECT_EQ(f.steps[4].kind, PcrStep::Kind::Break);
  EXPECT_EQ(f.accepted_at[4], 4u);
  EXPECT_EQ(f.steps[5].kind, PcrStep::Kind::Break);  // and back again
  EXPECT_EQ(t.outliers(), 0u);
}

TEST(PcrTimeline, TwoCorruptPcrsInARowAreBothRejected) {
  PcrTimeline t;
  auto pcrs = clean(12);
  std::get<1>(pcrs[5]) = 7'000'000'000;
  std::get<1>(pcrs[6]) = 90'000'000'000;
  const Fed f = feed(t, pcrs);
  EXPECT_EQ(t.outliers(), 2u);
  ASSERT_EQ(f.steps.size(), 10u);
  EXPECT_EQ(f.steps[5].index, 700u);
  EXPECT_EQ(f.steps[5].delta, 3 * kStep);
}
