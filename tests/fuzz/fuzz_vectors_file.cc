// libFuzzer target: the lights / intensities file parser (ParseVectorsText).
// Any input gives finite 3-vectors or a std::exception.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <string>

#include "ctfit/util/vectors_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    for (const Eigen::Vector3d& v : ctfit::ParseVectorsText(text, "fuzz.txt")) {
      if (!v.allFinite()) std::abort();
    }
  } catch (const std::exception&) {
  }
  return 0;
}
