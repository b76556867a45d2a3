// libFuzzer target: image loading through ctfit's reader (ReadImage, which
// checks the header's size before any pixel is allocated). The first byte
// picks the file extension, so one corpus drives every format's decoder; the
// rest is the file. Any input gives a consistent image or a std::exception.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "ctfit/image/image_io.h"

namespace {
const char* const kExtensions[] = {".png", ".jpg", ".exr", ".hdr", ".tif"};

std::string ScratchPath(const char* extension) {
  // One scratch file per process and extension, in the fastest temp folder.
  const char* dir = std::getenv("CTFIT_FUZZ_TMP");
  return std::string(dir ? dir : "/tmp") + "/ctfit_fuzz_" + std::to_string(::getpid()) + extension;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string path = ScratchPath(kExtensions[data[0] % 5]);
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data + 1, 1, size - 1, f);
  std::fclose(f);
  try {
    ctfit::ReadOptions options;
    options.max_pixels = 1 << 20;  // keep the fuzzer's memory bounded
    const ctfit::Image image = ctfit::ReadImage(path, options);
    const size_t pixels = size_t(image.width) * size_t(image.height);
    if (image.width <= 0 || image.height <= 0 || image.rgb.size() != 3 * pixels ||
        image.saturated.size() != pixels) {
      std::abort();
    }
  } catch (const std::exception&) {
  }
  std::remove(path.c_str());
  return 0;
}
