#include <gtest/gtest.h>

#include "t3dv/index.h"
#include "t3dv/status.h"

namespace t3dv {
namespace {

Result<int> parse_positive(int v) {
  if (v <= 0) return invalid_argument("value " + std::to_string(v) + " is not positive");
  return v;
}

Result<int> doubled(int v) {
  T3DV_ASSIGN_OR_RETURN(int x, parse_positive(v));
  return 2 * x;
}

TEST(Status, OkAndErrorCarryCodeAndMessage) {
  EXPECT_TRUE(Status().ok());
  const Status s = parse_error(at_line("a.obj", 12, "bad index"));
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kParseError);
  EXPECT_EQ(s.to_string(), "parse error: a.obj:12: bad index");
  EXPECT_EQ(s.with_context("reading capture").message(), "reading capture: a.obj:12: bad index");
}

TEST(Status, ResultPropagatesThroughMacro) {
  EXPECT_EQ(*doubled(4), 8);
  const Result<int> r = doubled(-1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("-1"), std::string::npos);
}

TEST(Status, ResultFromOkStatusIsAnInternalError) {
  const Result<int> r = Status();
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInternal);
}

TEST(StrongIndex, DistinctTypesCompareAndDefaultInvalid) {
  static_assert(!std::is_convertible_v<FrameIndex, NodeIndex>);
  static_assert(!std::is_convertible_v<std::uint32_t, FrameIndex>);
  EXPECT_FALSE(FrameIndex().valid());
  EXPECT_LT(FrameIndex(1), FrameIndex(2));
  FrameIndex f(7);
  ++f;
  EXPECT_EQ(f.value(), 8u);
}

}  // namespace
}  // namespace t3dv
