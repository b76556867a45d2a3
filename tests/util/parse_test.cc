#include "ctfit/util/parse.h"

#include <gtest/gtest.h>

namespace ctfit {
namespace {

TEST(Parse, ReadsVectorsWithLeadingMinus) {
  const Eigen::Vector3d v = ParseVector3("-0.5,0.2,1", "--light");
  EXPECT_EQ(v, Eigen::Vector3d(-0.5, 0.2, 1));
  EXPECT_EQ(ParseVector3(" 1, -2e-1 ,3 ", "x"), Eigen::Vector3d(1, -0.2, 3));
}

TEST(Parse, RejectsMalformedNumbersNamingTheOption) {
  for (const char* bad :
       {"", "1,2", "1,2,3,4", "a,b,c", "1,,2", "1,2,nan", "1,2,inf", "1e999,0,0", "1,2,3x"}) {
    try {
      ParseVector3(bad, "--light");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("--light"), std::string::npos) << e.what();
    }
  }
}

TEST(Parse, SpacesInAVectorAskForCommas) {
  for (const char* spaced : {"0.5 0.2 1", " 0.5  0.2\t1 "}) {
    try {
      ParseVector3(spaced, "--light");
      ADD_FAILURE() << "accepted '" << spaced << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("use commas: 0.5,0.2,1"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ParseRgb("0.5 0.3 0.2", "--kd"), std::invalid_argument);
}

TEST(Parse, RgbTakesOneValueForAllChannels) {
  EXPECT_EQ(ParseRgb("0.25", "--kd"), Eigen::Vector3d::Constant(0.25));
  EXPECT_EQ(ParseRgb("0.1,0.2,0.3", "--kd"), Eigen::Vector3d(0.1, 0.2, 0.3));
}

TEST(Parse, ImageSizeIsSquareOrWidthByHeight) {
  EXPECT_EQ(ParseImageSize("256", "--size"), std::make_pair(256, 256));
  EXPECT_EQ(ParseImageSize("640x480", "--size"), std::make_pair(640, 480));
  EXPECT_THROW(ParseImageSize("0", "--size"), std::invalid_argument);
  EXPECT_THROW(ParseImageSize("12.5", "--size"), std::invalid_argument);
  EXPECT_THROW(ParseImageSize("-3x4", "--size"), std::invalid_argument);
  EXPECT_THROW(ParseImageSize("4x", "--size"), std::invalid_argument);
}

}  // namespace
}  // namespace ctfit

#include "ctfit/util/vectors_file.h"

namespace ctfit {
namespace {

TEST(VectorsFile, ReadsDiligentAndUwLayouts) {
  const auto d = ParseVectorsText("-0.0635 -0.4317 0.8998\n0.1 0.2 0.97\n", "lights.txt");
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0], Eigen::Vector3d(-0.0635, -0.4317, 0.8998));
  const auto uw = ParseVectorsText("2\n0.1,0.2,0.9\n\n# comment\n0 0 1\r\n", "uw.txt");
  ASSERT_EQ(uw.size(), 2u);
  EXPECT_EQ(uw[1], Eigen::Vector3d(0, 0, 1));
}

TEST(VectorsFile, NamesTheLineOfEveryProblem) {
  const std::pair<const char*, const char*> bad[] = {{"", "no vectors"},
                                                     {"1 2\n", "l.txt:1: expected three numbers"},
                                                     {"1 2 x\n", "l.txt:1"},
                                                     {"3\n1 2 3\n", "header"},
                                                     {"1 2 3\n4 5 6 7\n", "l.txt:2"},
                                                     {"1 2 nan\n", "l.txt:1"}};
  for (const auto& [text, expect] : bad) {
    try {
      ParseVectorsText(text, "l.txt");
      ADD_FAILURE() << "accepted '" << text << "'";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace ctfit
