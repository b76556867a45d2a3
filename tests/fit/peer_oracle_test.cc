// The independent Python renderer (../shared/peers/render_sphere.py) follows
// the same conventions: an image it renders must fit back exactly.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "../support/test_scenes.h"
#include "ctfit/fit/fit_material.h"
#include "ctfit/util/parse.h"

namespace ctfit {
namespace {

bool PeerAvailable(std::string* why) {
  if (!std::filesystem::exists(std::string(CTFIT_SHARED_PEERS) + "/render_sphere.py")) {
    *why = std::string("the peer renderer is absent (") + CTFIT_SHARED_PEERS + ")";
    return false;
  }
  if (std::system("/usr/bin/python3 -c 'import numpy, scipy, OpenImageIO' >/dev/null 2>&1") != 0) {
    *why = "python3 with numpy, scipy and OpenImageIO is not installed (scripts/setup installs it)";
    return false;
  }
  return true;
}

struct PeerCase {
  double m, eta, ks;
  const char* kd;
  const char* light;
  const char* fresnel;  // peer's name: nl or hv
};

TEST(PeerOracle, CentreSampledPeerRenderFitsBackExactly) {
  std::string why;
  if (!PeerAvailable(&why)) GTEST_SKIP() << why;
  const PeerCase cases[] = {
      {0.3, 1.8, 0.4, "0.5,0.3,0.2", "0.3,0.4,1", "nl"},
      {0.12, 2.5, 0.7, "0.2,0.4,0.6", "-0.5,0.2,1", "nl"},
      {0.2, 1.5, 0.5, "0.4,0.4,0.3", "0.6,-0.3,1", "hv"},
  };
  int k = 0;
  for (const PeerCase& c : cases) {
    const std::string path = testing::TempPath("peer" + std::to_string(k++) + ".exr");
    const std::string cmd =
        std::string("/usr/bin/python3 ") + CTFIT_SHARED_PEERS + "/render_sphere.py " + path +
        " --size 200 --circle 100.5,99.25,80.3 --ss 1 --m " + std::to_string(c.m) + " --eta " +
        std::to_string(c.eta) + " --ks " + std::to_string(c.ks) + " --kd=" + c.kd +
        " --ambient 0.01,0.02,0.03 --light=" + c.light + " --fresnel " + c.fresnel;
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    Observation obs;
    obs.image = std::make_shared<Image>(ReadImage(path));
    obs.sphere = {100.5, 99.25, 80.3};
    obs.light = ParseVector3(c.light, "light");
    obs.label = path;
    FitOptions options;
    options.light_sigma_deg = 0.0;            // the peer renders with exactly this light
    options.selection.footprint_samples = 1;  // the peer sampled pixel centres
    options.fresnel_angle =
        std::string(c.fresnel) == "nl" ? FresnelAngle::kIncidence : FresnelAngle::kHalf;
    if (options.fresnel_angle == FresnelAngle::kHalf) options.fixed[kParamEta] = c.eta;
    const FitResult r = FitMaterial({obs}, options);
    EXPECT_NEAR(r.material.m, c.m, 1e-4 * c.m) << cmd;
    EXPECT_NEAR(r.material.eta, c.eta, 1e-4 * c.eta) << cmd;
    EXPECT_NEAR(r.material.ks.x(), c.ks, 1e-4 * c.ks) << cmd;
    EXPECT_NEAR(r.material.ambient.z(), 0.03, 1e-5) << cmd;
    EXPECT_LT(r.rmse, 1e-6) << cmd;
  }
}

}  // namespace
}  // namespace ctfit
