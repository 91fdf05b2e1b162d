#include "services/preference/preference_proto.h"

#include "gtest/gtest.h"

namespace helm {
namespace {

TEST(PreferenceProtoTest, RoundTripKeepsEveryField) {
  absl::StatusOr<StructuredPreference> p = CompilePreference(
      "the bottom-left corner first, then within 15 m of (20, -10); avoid the area from (1, 2) to "
      "(5, 8); don't revisit; the unexplored regions; hurry");
  ASSERT_TRUE(p.ok()) << p.status();
  v1::StructuredPreference proto;
  ToProto(*p, &proto);
  ASSERT_EQ(proto.stages_size(), 2);
  EXPECT_EQ(proto.stages(0).regions(0).frame(), v1::PreferenceRegion::FRAME_EXTENT);
  EXPECT_EQ(proto.stages(1).regions(0).shape(), v1::PreferenceRegion::SHAPE_DISC);
  EXPECT_EQ(proto.stages(1).regions(0).radius(), 15);
  EXPECT_EQ(proto.avoid(0).frame(), v1::PreferenceRegion::FRAME_WORLD);
  absl::StatusOr<StructuredPreference> back = FromProto(proto, "structured");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->text, p->text);
  EXPECT_EQ(back->Summary(), p->Summary());
  EXPECT_EQ(back->Understood(), p->Understood());
  EXPECT_EQ(back->unused, p->unused);
  const PreferenceRegion& a = back->avoid[0];
  EXPECT_EQ(a.frame, PreferenceRegion::Frame::kWorld);
  EXPECT_EQ(a.shape, PreferenceRegion::Shape::kBox);
  EXPECT_EQ(a.x0, 1);
  EXPECT_EQ(a.y0, 2);
  EXPECT_EQ(a.x1, 5);
  EXPECT_EQ(a.y1, 8);
  const PreferenceRegion& d = back->stages[1].regions[0];
  EXPECT_EQ(d.cx, 20);
  EXPECT_EQ(d.cy, -10);
  EXPECT_TRUE(back->avoid_revisit);
  EXPECT_TRUE(back->prioritize_unknown);
}

TEST(PreferenceProtoTest, UnspecifiedMeansExtentBoxWeightOneAndUnknownEnumsAreNamed) {
  v1::StructuredPreference proto;
  v1::PreferenceRegion* r = proto.add_stages()->add_regions();
  r->set_name("right half");
  r->set_x0(0.5);
  r->set_x1(1);
  r->set_y1(1);
  absl::StatusOr<StructuredPreference> p = FromProto(proto, "structured");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->stages[0].regions[0].frame, PreferenceRegion::Frame::kExtent);
  EXPECT_EQ(p->stages[0].regions[0].shape, PreferenceRegion::Shape::kBox);
  EXPECT_EQ(p->stages[0].regions[0].weight, 1.0);
  EXPECT_TRUE(ValidatePreference(*p).ok());
  r->set_shape(static_cast<v1::PreferenceRegion::Shape>(7));
  p = FromProto(proto, "structured");
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(p.status().message().find("structured.stages[0].regions[0].shape"), std::string::npos)
      << p.status();
}

TEST(PreferenceProtoTest, OversizedTextWordsAndNamesAreRefusedAndQuotedShort) {
  v1::StructuredPreference proto;
  v1::PreferenceRegion* r = proto.add_stages()->add_regions();
  r->set_name("right half");
  r->set_x0(0.5);
  r->set_x1(1);
  r->set_y1(1);
  proto.set_text(std::string(5000, 't'));
  absl::StatusOr<StructuredPreference> p = FromProto(proto, "structured");
  ASSERT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(p.status().message().find("structured.text"), std::string::npos) << p.status();
  EXPECT_LT(p.status().message().size(), 300u);
  proto.set_text("the right half");
  for (int i = 0; i < 50; ++i) proto.add_unused(std::string(100, 'u'));
  p = FromProto(proto, "structured");
  ASSERT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(p.status().message().find("structured.unused"), std::string::npos) << p.status();
  proto.clear_unused();
  r->set_name(std::string(20000, 'n'));  // a name too long: the message quotes its start only
  p = FromProto(proto, "structured");
  ASSERT_TRUE(p.ok()) << p.status();
  const absl::Status valid = ValidatePreference(*p);
  ASSERT_EQ(valid.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(valid.message().find("longer than 120"), std::string::npos) << valid;
  EXPECT_LT(valid.message().size(), 300u);
}

// The prompt and the gateway's Decide read a request's words and regions here: the words have the
// limits every other path has (a 3,000-token prompt cannot hold 875,000 tokens of preference).
TEST(PreferenceProtoTest, ARequestsWordsHaveThePreferenceLimits) {
  std::optional<StructuredPreference> out;
  absl::Status s =
      ReadPreferenceRegions(false, v1::StructuredPreference(), std::string(5000, 'p'), &out);
  ASSERT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("preference: 5000 bytes"), std::string::npos) << s;
  EXPECT_EQ(ReadPreferenceRegions(false, v1::StructuredPreference(), "  ", &out).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(ReadPreferenceRegions(false, v1::StructuredPreference(), "", &out).ok());
  EXPECT_TRUE(ReadPreferenceRegions(false, v1::StructuredPreference(), "the left half", &out).ok());
}

}  // namespace
}  // namespace helm
