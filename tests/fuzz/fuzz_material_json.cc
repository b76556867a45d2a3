// libFuzzer target: the material JSON reader (ParseMaterialJson). Any input
// must give a material or a std::exception, nothing else: no crash, no hang,
// no non-finite value accepted.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <string>

#include "ctfit/material/material_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const ctfit::Material m = ctfit::ParseMaterialJson(text, "fuzz.json");
    // Whatever the reader accepts, the rest of ctfit must be able to use.
    m.Check();
    if (!std::isfinite(m.m) || !std::isfinite(m.eta) || !std::isfinite(m.ks.x())) std::abort();
  } catch (const std::exception&) {
  }
  return 0;
}
