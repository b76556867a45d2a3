// The three export conversions of one material, computed concurrently.
#include "ctfit/export/export_conversions.h"

#include <future>

namespace ctfit {

ExportConversions ConvertForExports(const Material& material, const ConversionOptions& options) {
  auto convert = [&material, &options](TargetModel target) {
    return std::async(std::launch::async, [&material, &options, target] {
      return ConvertMaterial(material, target, options);
    });
  };
  auto gltf = convert(TargetModel::kGltf);
  auto standard_surface = convert(TargetModel::kStandardSurface);
  auto rough_plastic = convert(TargetModel::kRoughPlastic);
  auto blender = convert(TargetModel::kBlenderPrincipled);
  return {gltf.get(), standard_surface.get(), rough_plastic.get(), blender.get()};
}

}  // namespace ctfit
