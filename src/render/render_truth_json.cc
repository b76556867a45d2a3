// The render truth sidecar: the material and every option of the render.
#include "ctfit/render/render_truth_json.h"

#include <nlohmann/json.hpp>

#include "ctfit/material/material_json_blocks.h"

namespace ctfit {

std::string RenderTruthJson(const Material& material,
                            const RenderOptions& o,
                            const std::string& image_path,
                            const std::string& encoding) {
  nlohmann::ordered_json j = MaterialDocument(material);
  j["render"] = {
      {"image", image_path},
      {"encoding", encoding},
      {"width", o.width},
      {"height", o.height},
      {"sphere", {{"cx", o.circle.cx_px}, {"cy", o.circle.cy_px}, {"radius", o.circle.radius_px}}},
      {"light", JsonVector(o.light.normalized())},
      {"light_intensity", JsonVector(o.light_intensity)},
      {"background", JsonVector(o.background)},
      {"backdrop", BackdropName(o.backdrop)},
      {"supersamples", o.supersamples},
      {"edge_supersamples", o.edge_supersamples},
      {"noise_sigma", o.noise_sigma},
      {"seed", o.seed}};
  return DumpFiniteJson(j);
}

}  // namespace ctfit
