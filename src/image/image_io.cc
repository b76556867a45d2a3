// Image reading and writing through OpenImageIO 2.4. Every OIIO error is
// fetched (geterror) and reported with the file name.
#include "ctfit/image/image_io.h"

#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "ctfit/image/color.h"
#include "ctfit/image/primaries.h"
#include "ctfit/util/atomic_file.h"
#include "ctfit/util/parse.h"

namespace ctfit {
namespace {

PixelFormat FormatOf(const OIIO::TypeDesc& t) {
  if (t == OIIO::TypeDesc::UINT8) return PixelFormat::kUint8;
  if (t == OIIO::TypeDesc::UINT16) return PixelFormat::kUint16;
  if (t == OIIO::TypeDesc::HALF) return PixelFormat::kHalf;
  if (t == OIIO::TypeDesc::FLOAT) return PixelFormat::kFloat;
  return PixelFormat::kOther;
}

bool IsIntegerFormat(const OIIO::TypeDesc& t) {
  return t.basetype != OIIO::TypeDesc::FLOAT && t.basetype != OIIO::TypeDesc::HALF &&
         t.basetype != OIIO::TypeDesc::DOUBLE;
}

// The colorspaces' names, for ColorspaceName and ParseColorspace both.
const std::pair<Colorspace, const char*> kColorspaceNames[] = {
    {Colorspace::kAuto, "auto"},
    {Colorspace::kSrgb, "srgb"},
    {Colorspace::kLinear, "linear"},
};

}  // namespace

const char* ColorspaceName(Colorspace c) {
  for (const auto& [colorspace, name] : kColorspaceNames)
    if (colorspace == c) return name;
  return "?";
}

Colorspace ParseColorspace(const std::string& name) {
  std::string names;
  for (const auto& [colorspace, spelled] : kColorspaceNames) {
    if (name == spelled) return colorspace;
    names += (names.empty() ? "" : ", ") + std::string(spelled);
  }
  throw std::invalid_argument("colorspace '" + name + "' is not one of " + names);
}

const char* PixelFormatName(PixelFormat f) {
  switch (f) {
    case PixelFormat::kUint8:
      return "uint8";
    case PixelFormat::kUint16:
      return "uint16";
    case PixelFormat::kHalf:
      return "half";
    case PixelFormat::kFloat:
      return "float";
    case PixelFormat::kOther:
      return "other";
  }
  return "?";
}

namespace {

// Decoders print their own complaints (libpng writes "libpng error: ..." to
// stderr before OpenImageIO reports the same problem), which would break
// ctfit's one-line error contract. While a file is decoded, stderr goes to
// /dev/null; the reader's error still comes back as the exception's text.
// stderr is one per process and batches decode on several threads at once:
// the first decode in silences it and the last one out restores it (each
// saving and restoring on its own would let one thread "restore" the other's
// /dev/null for good).
class SilencedStderr {
 public:
  SilencedStderr() {
    const std::lock_guard<std::mutex> lock(Mutex());
    if (Depth()++ > 0) return;
    std::fflush(stderr);
    Saved() = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY);
    if (Saved() >= 0 && null >= 0) ::dup2(null, 2);
    if (null >= 0) ::close(null);
  }
  ~SilencedStderr() {
    const std::lock_guard<std::mutex> lock(Mutex());
    if (--Depth() > 0) return;
    std::fflush(stderr);
    if (Saved() >= 0) {
      ::dup2(Saved(), 2);
      ::close(Saved());
      Saved() = -1;
    }
  }
  SilencedStderr(const SilencedStderr&) = delete;
  SilencedStderr& operator=(const SilencedStderr&) = delete;

 private:
  static std::mutex& Mutex() {
    static std::mutex mutex;
    return mutex;
  }
  static int& Depth() {
    static int depth = 0;  // decodes in progress
    return depth;
  }
  static int& Saved() {
    static int saved = -1;  // the real stderr while silenced
    return saved;
  }
};

// A PNG's chunks declare their own lengths, and libpng allocates (and
// zeroes) what a chunk claims before finding the file too short, so a small
// file that claims a huge chunk costs time and memory before it is refused
// (tests/fuzz/regressions holds such files). The chunk lengths are checked
// against the file first.
void CheckPngChunks(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char signature[8];
  if (!in.read(reinterpret_cast<char*>(signature), 8)) return;
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (!std::equal(signature, signature + 8, kPng)) return;
  std::error_code ec;
  const uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) return;
  uint64_t at = 8;
  while (at + 12 <= size) {
    unsigned char head[8];
    in.seekg(std::streamoff(at));
    if (!in.read(reinterpret_cast<char*>(head), 8)) return;
    const uint64_t length =
        (uint64_t(head[0]) << 24) | (uint64_t(head[1]) << 16) | (uint64_t(head[2]) << 8) | head[3];
    const std::string type(reinterpret_cast<const char*>(head + 4), 4);
    if (at + 12 + length > size) {
      throw std::runtime_error(path + ": truncated or corrupt PNG: chunk '" + type + "' claims " +
                               std::to_string(length) + " bytes, the file has " +
                               std::to_string(size - at - 12) + " left");
    }
    if (type == "IEND") return;
    at += 12 + length;
  }
}

// Refuses a missing path or a folder before OpenImageIO sees it, with a
// plainer message than its own.
void CheckIsFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw std::runtime_error(path + ": no such file");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw std::runtime_error(path + ": is a directory, not an image");
  }
}

std::unique_ptr<OIIO::ImageInput> OpenInput(const std::string& path) {
  OIIO::ImageSpec config;
  // Keep RGB as stored in files with alpha (OIIO would otherwise premultiply).
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) {
    std::string why = OIIO::geterror();
    if (why.empty()) why = "not an image OpenImageIO can read";
    throw std::runtime_error(path + ": " + why);
  }
  return in;
}

// A header can claim any size: refuse an empty image, or one over the limit
// before its pixels are allocated.
void CheckDimensions(const std::string& path, const OIIO::ImageSpec& spec, int64_t max_pixels) {
  const int64_t w = spec.width;
  const int64_t h = spec.height;
  const int nch = spec.nchannels;
  if (w <= 0 || h <= 0 || nch <= 0) {
    throw std::runtime_error(path + ": image has no pixels (" + std::to_string(w) + "x" +
                             std::to_string(h) + ", " + std::to_string(nch) + " channels)");
  }
  if (w * h > max_pixels) {
    throw std::runtime_error(path + ": image is " + std::to_string(w) + "x" + std::to_string(h) +
                             ", more than the limit of " + std::to_string(max_pixels) +
                             " pixels; refusing to allocate it");
  }
}

// What the header says of the colour space (Image::declared_colorspace and
// declared_chromaticities), and the primaries that follow: the
// chromaticities where given, else those of a colour space named by
// oiio:ColorSpace (ACEScg, ...), else none (taken as Rec.709's).
struct Declaration {
  std::string colorspace;
  std::vector<double> chromaticities;
  std::optional<Chromaticities> primaries;
  std::string source;  // "chromaticities" or "oiio:ColorSpace NAME"
};

Declaration ReadDeclaration(const OIIO::ImageSpec& spec) {
  Declaration d;
  d.colorspace = spec.get_string_attribute("oiio:ColorSpace");
  const OIIO::ParamValue* p = spec.find_attribute("chromaticities");
  if (p != nullptr && p->type() == OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 8)) {
    const float* xy = static_cast<const float*>(p->data());
    Chromaticities c;
    for (int k = 0; k < 8; ++k) {
      // As written: a float's 7 digits, not its binary expansion.
      char digits[32];
      std::snprintf(digits, sizeof(digits), "%.7g", double(xy[k]));
      c.xy[size_t(k)] = std::strtod(digits, nullptr);
      d.chromaticities.push_back(c.xy[size_t(k)]);
    }
    d.primaries = c;
    d.source = "chromaticities";
  } else if ((d.primaries = NamedPrimaries(d.colorspace))) {
    d.source = "oiio:ColorSpace " + d.colorspace;
  }
  return d;
}

// ctfit's working space is linear Rec.709 (sRGB's primaries, D65 white):
// pixels in other declared primaries (ACEScg's AP1, ...) are taken there by
// the 3x3 of primaries.h, applied to the decoded linear values. Without an
// OpenColorIO config OpenImageIO's colorconvert knows no such space; the
// file's own chromaticities define the conversion exactly. Out-of-gamut
// colours keep their negative components (clipping them would bias the fit).
void ConvertPrimaries(const Declaration& d, Image* image) {
  if (!d.primaries) return;
  if (d.primaries->Near(kRec709Primaries)) {
    image->primaries = "rec709";
    return;
  }
  Eigen::Matrix3f m;
  try {
    m = ToRec709(*d.primaries).cast<float>();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(image->path + ": its " + d.source + " cannot be converted (" +
                             e.what() + ")");
  }
  const size_t count = size_t(image->width) * image->height;
  for (size_t i = 0; i < count; ++i) {
    Eigen::Map<Eigen::Vector3f> rgb(&image->rgb[3 * i]);
    rgb = m * Eigen::Vector3f(rgb);
  }
  image->primaries =
      "converted from the file's " + d.source + " to linear Rec.709 (Bradford adaptation to D65)";
}

[[noreturn]] void ThrowDecodeError(OIIO::ImageInput& in, const std::string& path) {
  std::string why = in.geterror();
  if (why.empty()) why = "cannot decode pixels";
  throw std::runtime_error(path + ": " + why);
}

// The source channel of R, G and B: grey (+ alpha) images replicate their
// first channel.
std::array<int, 3> RgbChannels(int nch) { return {0, nch >= 3 ? 1 : 0, nch >= 3 ? 2 : 0}; }

// Integer files: decode through a table of every code value, since a pow()
// per channel value would dominate the load of a large picture. `Code` is
// uint8_t or uint16_t; other integer types are read as 16-bit, ample for a
// measurement.
template <typename Code>
void DecodeCodes(OIIO::ImageInput& in,
                 OIIO::TypeDesc type,
                 Colorspace cs,
                 const ReadOptions& options,
                 Image* image) {
  const int nch = in.spec().nchannels;
  const std::array<int, 3> channel_of = RgbChannels(nch);
  const size_t count = size_t(image->width) * image->height;
  const int codes = int(std::numeric_limits<Code>::max()) + 1;
  std::vector<float> table(codes);
  for (int k = 0; k < codes; ++k) {
    const double v = double(k) / (codes - 1);
    table[k] = float(cs == Colorspace::kSrgb ? SrgbToLinear(v) : v);
  }
  const int saturated_code = int(std::ceil(options.integer_saturation * (codes - 1)));
  std::vector<Code> raw;
  AssignOnHugePages(&raw, count * nch, Code(0));
  if (!in.read_image(0, 0, 0, nch, type, raw.data())) ThrowDecodeError(in, image->path);
  for (size_t i = 0; i < count; ++i) {
    bool saturated = false;
    for (int c = 0; c < 3; ++c) {
      const int code = raw[i * nch + channel_of[c]];
      saturated = saturated || code >= saturated_code;
      image->rgb[i * 3 + c] = table[code];
    }
    image->saturated[i] = saturated ? 1 : 0;
  }
}

// Float and half files, read as float; sRGB decoding clamps to [0, 1] first.
void DecodeFloats(OIIO::ImageInput& in, Colorspace cs, const ReadOptions& options, Image* image) {
  const int nch = in.spec().nchannels;
  const std::array<int, 3> channel_of = RgbChannels(nch);
  const size_t count = size_t(image->width) * image->height;
  std::vector<float> raw(count * nch);
  if (!in.read_image(0, 0, 0, nch, OIIO::TypeDesc::FLOAT, raw.data()))
    ThrowDecodeError(in, image->path);
  const bool check_saturation = options.float_saturation > 0.0;
  for (size_t i = 0; i < count; ++i) {
    bool saturated = false;
    for (int c = 0; c < 3; ++c) {
      const float v = raw[i * nch + channel_of[c]];
      saturated = saturated || (check_saturation && v >= options.float_saturation);
      image->rgb[i * 3 + c] =
          cs == Colorspace::kSrgb ? float(SrgbToLinear(std::clamp(v, 0.0f, 1.0f))) : v;
    }
    image->saturated[i] = saturated ? 1 : 0;
  }
}

Image ReadImageQuietly(const std::string& path, const ReadOptions& options) {
  CheckIsFile(path);
  const std::unique_ptr<OIIO::ImageInput> in = OpenInput(path);
  const OIIO::ImageSpec spec = in->spec();
  CheckDimensions(path, spec, options.max_pixels);
  const Declaration declaration = ReadDeclaration(spec);
  Image image(spec.width, spec.height);
  image.path = path;
  image.source_format = FormatOf(spec.format);
  image.source_channels = spec.nchannels;
  Colorspace cs = options.colorspace;
  if (cs == Colorspace::kAuto) {
    cs = spec.format.basetype == OIIO::TypeDesc::UINT8 ? Colorspace::kSrgb : Colorspace::kLinear;
  }
  image.decoded_as = cs;
  if (!IsIntegerFormat(spec.format)) {
    DecodeFloats(*in, cs, options, &image);
  } else if (spec.format.basetype == OIIO::TypeDesc::UINT8) {
    DecodeCodes<uint8_t>(*in, OIIO::TypeDesc::UINT8, cs, options, &image);
  } else {
    DecodeCodes<uint16_t>(*in, OIIO::TypeDesc::UINT16, cs, options, &image);
  }
  in->close();
  image.declared_colorspace = declaration.colorspace;
  image.declared_chromaticities = declaration.chromaticities;
  if (options.convert_primaries) ConvertPrimaries(declaration, &image);
  return image;
}

}  // namespace

Image ReadMaskImage(const std::string& path) {
  ReadOptions linear;
  linear.colorspace = Colorspace::kLinear;
  linear.convert_primaries = false;
  return ReadImage(path, linear);
}

Image ReadImage(const std::string& path, const ReadOptions& options) {
  const SilencedStderr quiet;
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec)) CheckPngChunks(path);
  return ReadImageQuietly(path, options);
}

OutputEncoding EncodingForPath(const std::string& path, const WriteOptions& options) {
  const std::string ext = ToLower(std::filesystem::path(path).extension().string());
  const int depth = options.bit_depth;
  if (depth != 0 && depth != 8 && depth != 16 && depth != 32) {
    throw std::invalid_argument("bit depth " + std::to_string(depth) + " is not 8, 16 or 32");
  }
  if (ext == ".exr" || ext == ".hdr") {
    if (depth == 8 || depth == 16) {
      throw std::invalid_argument(path + ": " + ext +
                                  " files are float; --bit-depth does not apply");
    }
    return {PixelFormat::kFloat, false};
  }
  if (ext == ".tif" || ext == ".tiff") {
    if (depth == 8) return {PixelFormat::kUint8, true};
    if (depth == 16) return {PixelFormat::kUint16, false};
    return {PixelFormat::kFloat, false};
  }
  if (ext == ".png") {
    if (depth == 16) return {PixelFormat::kUint16, false};
    if (depth == 32) throw std::invalid_argument(path + ": PNG has no 32-bit format");
    return {PixelFormat::kUint8, true};
  }
  if (ext == ".jpg" || ext == ".jpeg") {
    if (depth != 0 && depth != 8) throw std::invalid_argument(path + ": JPEG is 8-bit only");
    return {PixelFormat::kUint8, true};
  }
  throw std::invalid_argument(path + ": unknown output type '" + ext +
                              "' (expected .exr, .hdr, .tif, .png or .jpg)");
}

namespace {

void WritePixels(const std::string& path,
                 int width,
                 int height,
                 OIIO::TypeDesc type,
                 const void* data,
                 bool srgb) {
  TemporaryFile temp(path);
  auto out = OIIO::ImageOutput::create(temp.path());
  if (!out) {
    throw std::runtime_error(path + ": " + OIIO::geterror());
  }
  OIIO::ImageSpec spec(width, height, 3, type);
  spec.attribute("oiio:ColorSpace", srgb ? "sRGB" : "Linear");
  spec.attribute("Software", "ctfit");
  spec.attribute("CompressionQuality", 95);
  if (!out->open(temp.path(), spec) || !out->write_image(type, data)) {
    throw std::runtime_error(path + ": " + out->geterror());
  }
  if (!out->close()) {
    throw std::runtime_error(path + ": " + out->geterror());
  }
  temp.Commit();
}

}  // namespace

void WriteDisplayImage(const std::string& path,
                       int width,
                       int height,
                       const std::vector<uint8_t>& srgb8) {
  const OutputEncoding enc = EncodingForPath(path, {});
  if (enc.format != PixelFormat::kUint8) {
    throw std::invalid_argument(path + ": pictures are written as .png or .jpg");
  }
  if (srgb8.size() != size_t(width) * height * 3)
    throw std::invalid_argument(path + ": picture size mismatch");
  WritePixels(path, width, height, OIIO::TypeDesc::UINT8, srgb8.data(), true);
}

void WriteImage(const std::string& path, const Image& image, const WriteOptions& options) {
  const OutputEncoding enc = EncodingForPath(path, options);
  const size_t count = size_t(image.width) * image.height * 3;
  // Quantize here (round to nearest, clamp) rather than leave it to OIIO, so
  // the encoding is explicit and the same for every writer.
  auto quantise = [&](auto* out, double max_code) {
    for (size_t i = 0; i < count; ++i) {
      const double v =
          enc.srgb ? LinearToSrgb(image.rgb[i]) : std::clamp<double>(image.rgb[i], 0, 1);
      out[i] = static_cast<std::remove_pointer_t<decltype(out)>>(std::lround(v * max_code));
    }
  };
  OIIO::TypeDesc type = OIIO::TypeDesc::FLOAT;
  std::vector<uint8_t> u8;
  std::vector<uint16_t> u16;
  const void* data = image.rgb.data();
  if (enc.format == PixelFormat::kUint8) {
    type = OIIO::TypeDesc::UINT8;
    u8.resize(count);
    quantise(u8.data(), 255.0);
    data = u8.data();
  } else if (enc.format == PixelFormat::kUint16) {
    type = OIIO::TypeDesc::UINT16;
    u16.resize(count);
    quantise(u16.data(), 65535.0);
    data = u16.data();
  }
  WritePixels(path, image.width, image.height, type, data, enc.srgb);
}

}  // namespace ctfit
