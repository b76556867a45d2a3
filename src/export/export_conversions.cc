// The three export conversions of one material, computed concurrently.
#include "ctfit/export/export_conversions.h"

#include <future>

namespace ctfit {

ExportConversions ConvertForExports(const Material& material) {
  auto convert = [&material](TargetModel target) {
    return std::async(std::launch::async,
                      [&material, target] { return ConvertMaterial(material, target); });
  };
  auto gltf = convert(TargetModel::kGltf);
  auto standard_surface = convert(TargetModel::kStandardSurface);
  auto rough_plastic = convert(TargetModel::kRoughPlastic);
  return {gltf.get(), standard_surface.get(), rough_plastic.get()};
}

}  // namespace ctfit
