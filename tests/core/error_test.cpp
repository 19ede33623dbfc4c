// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include "signts/core/result.hpp"

using namespace signts::core;

TEST(Error, MessageNamesFileLineAndColumn) {
  Error e(ErrorCode::Syntax, "expected a number", Location::at_line(12, 5));
  EXPECT_EQ(e.in_file("clip.baf").message(), "clip.baf:12:5: expected a number");
}

TEST(Error, MessageNamesPacketAndByte) {
  Error e(ErrorCode::BadSyncByte, "bad sync byte (0x12)", Location::at_packet(1234, 231992));
  EXPECT_EQ(e.in_file("in.ts").message(), "in.ts: packet 1234 (byte 231992): bad sync byte (0x12)");
}

TEST(Error, MessageNamesByteOffset) {
  Error e(ErrorCode::Truncated, "stream header ends early", Location::at_byte(17));
  EXPECT_EQ(e.in_file("a.sgn").message(), "a.sgn: byte 17: stream header ends early");
}

TEST(Error, EveryCodeHasAName) {
  for (int c = 0; c < 300; ++c) {
    const auto name = to_string(static_cast<ErrorCode>(c));
    EXPECT_FALSE(name.empty());
  }
  EXPECT_EQ(to_string(ErrorCode::Truncated), "truncated");
}

namespace {
Result<int> half(int v) {
  if (v % 2 != 0) return Error(ErrorCode::InvalidArgument, "odd");
  return v / 2;
}
Result<int> quarter(int v) {
  SIGNTS_ASSIGN_OR_RETURN(int h, half(v));
  SIGNTS_ASSIGN_OR_RETURN(int q, half(h));
  return q;
}
}  // namespace

TEST(Result, MacrosPropagateTheFirstError) {
  EXPECT_EQ(quarter(8).value(), 2);
  auto r = quarter(6);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
}
