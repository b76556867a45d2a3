#include "ctfit/report/fit_report.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "../support/test_scenes.h"

namespace ctfit {
namespace {

std::string Joined(const std::vector<std::string>& lines) {
  std::string all;
  for (const std::string& l : lines) all += l + "\n";
  return all;
}

FitResult HandMadeResult() {
  FitResult r;
  r.material = testing::MakeMaterial(0.2, 1.5, 0.4, {0.5, 0.3, 0.2});
  r.status.fill(ParameterStatus::kFitted);
  r.status[kParamEta] = ParameterStatus::kPrior;
  r.covariance_ok = true;
  r.sigma.fill(0.001);
  r.rmse = 0.002;
  r.pixels = 1000;
  r.converged = true;
  return r;
}

// Each parameter's verdict stands before its value, and a warning longer
// than a line is wrapped whole, never cut.
TEST(FitReport, HeaderGivesEveryVerdictAndEveryWarningWhole) {
  FitResult r = HandMadeResult();
  std::string long_warning = "the highlight";
  for (int k = 0; k < 40; ++k) long_warning += " is mostly clipped";
  long_warning += " LASTWORD";
  r.warnings = {long_warning, "a second warning"};
  const std::vector<std::string> lines = FitReportHeader(r);
  const std::string all = Joined(lines);
  EXPECT_NE(all.find("[fitted] m 0.2 +- 0.001"), std::string::npos) << all;
  EXPECT_NE(all.find("[prior] eta 1.5 (prior: not determined by these images)"), std::string::npos)
      << all;
  EXPECT_NE(all.find("[fitted] kd (0.5, 0.3, 0.2)"), std::string::npos) << all;
  EXPECT_NE(all.find("warning: the highlight is mostly clipped"), std::string::npos) << all;
  EXPECT_NE(all.find("LASTWORD"), std::string::npos) << all;
  EXPECT_NE(all.find("warning: a second warning"), std::string::npos) << all;
  EXPECT_GT(lines.size(), 5u);  // the long warning took more than one line
  r.warnings.clear();
  EXPECT_NE(Joined(FitReportHeader(r)).find("no warnings"), std::string::npos);
}

// Three images two to a page: two pages, named report.png and report.2.png.
TEST(FitReport, WritesEveryImageOnPagesAndRefusesEmptyPages) {
  const Observation o =
      testing::RenderObservation(testing::MakeMaterial(0.2, 1.5, 0.4, {0.5, 0.3, 0.2}),
                                 testing::CentreSampledScene({0.3, 0.4, 1.0}, 48));
  const std::string path = testing::TempPath("report.png");
  const std::vector<std::string> pages = WriteFitReportPages(path, {o, o, o}, HandMadeResult(), 2);
  ASSERT_EQ(pages.size(), 2u);
  EXPECT_EQ(pages[0], path);
  EXPECT_EQ(pages[1], ReportPagePath(path, 2));
  EXPECT_EQ(std::filesystem::path(pages[1]).filename(), "report.2.png");
  for (const std::string& p : pages) EXPECT_TRUE(std::filesystem::exists(p)) << p;
  EXPECT_THROW(WriteFitReportPages(path, {o}, HandMadeResult(), 0), std::invalid_argument);
}

}  // namespace
}  // namespace ctfit
