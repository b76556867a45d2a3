// The floor under every ctfit process: a program that does nothing but link
// Debian's OpenImageIO, whose dependencies (ffmpeg, GDAL, DCMTK, OpenVDB,
// ... 260 shared libraries) the dynamic loader maps and relocates before
// main. bench/run_bench.py times it beside `ctfit --version`.
#include <OpenImageIO/imageio.h>

#include <cstdio>

int main() {
  std::printf("OpenImageIO %d\n", OIIO::openimageio_version());
  return 0;
}
