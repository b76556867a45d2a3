// numpy arrays in and out of ctfit images, decoded by ReadImage's rules:
// uint8 as sRGB and uint16 and float32 as linear under colorspace "auto",
// integer codes at the format's maximum marked saturated.
#include "numpy_image.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "ctfit/app/errors.h"
#include "ctfit/image/color.h"

namespace ctfit::python {
namespace {

namespace py = pybind11;

struct Shape {
  int height = 0;
  int width = 0;
  int channels = 0;
};

Shape ShapeOf(const py::array& a, const std::string& label) {
  if (a.ndim() != 2 && a.ndim() != 3)
    throw UsageError(label + ": expected an H x W x C array, got " + std::to_string(a.ndim()) +
                     " dimensions");
  Shape s{int(a.shape(0)), int(a.shape(1)), a.ndim() == 3 ? int(a.shape(2)) : 1};
  if (s.channels != 1 && s.channels != 3 && s.channels != 4)
    throw UsageError(label + ": expected 1, 3 or 4 channels, got " + std::to_string(s.channels));
  if (s.width < 1 || s.height < 1) throw UsageError(label + ": the array is empty");
  return s;
}

// Code value c of channel k at pixel i through any strides.
template <typename Code>
Code At(const py::array& a, const Shape& s, size_t row, size_t col, int c) {
  const auto* base = static_cast<const char*>(a.data());
  const size_t channel = s.channels == 1 ? 0 : size_t(c);
  const py::ssize_t offset = py::ssize_t(row) * a.strides(0) + py::ssize_t(col) * a.strides(1) +
                             (a.ndim() == 3 ? py::ssize_t(channel) * a.strides(2) : 0);
  return *reinterpret_cast<const Code*>(base + offset);
}

// Copies and decodes: the table is ReadImage's for integer codes.
template <typename Code>
void Decode(const py::array& a, const Shape& s, Colorspace cs, const ReadOptions& o, Image* image) {
  const bool integer = !std::is_floating_point<Code>::value;
  const double top = integer ? double(std::numeric_limits<Code>::max()) : 1.0;
  const double saturated_at = integer ? std::ceil(o.integer_saturation * top) : o.float_saturation;
  const bool check = integer || o.float_saturation > 0.0;
  for (int row = 0; row < s.height; ++row) {
    for (int col = 0; col < s.width; ++col) {
      const size_t i = image->PixelIndex(col, row);
      bool saturated = false;
      for (int c = 0; c < 3; ++c) {
        const double code = double(At<Code>(a, s, size_t(row), size_t(col), c));
        saturated = saturated || (check && code >= saturated_at);
        double v = integer ? code / top : code;
        if (cs == Colorspace::kSrgb) v = SrgbToLinear(std::fmin(std::fmax(v, 0.0), 1.0));
        image->rgb[3 * i + size_t(c)] = float(v);
      }
      image->saturated[i] = saturated ? 1 : 0;
    }
  }
}

// H x W x 3 float32, C-contiguous, linear: the pixels as they are.
bool CanAdopt(const py::array& a, const Shape& s, Colorspace cs, const ReadOptions& o) {
  return a.dtype().is(py::dtype::of<float>()) && s.channels == 3 && a.ndim() == 3 &&
         (a.flags() & py::array::c_style) && cs == Colorspace::kLinear && o.float_saturation <= 0.0;
}

std::shared_ptr<Image> Adopt(const py::array& a, const Shape& s) {
  auto image = std::make_shared<Image>();
  image->width = s.width;
  image->height = s.height;
  const size_t n = size_t(s.width) * s.height * 3;
  // The Image holds a reference to the array; released under the GIL.
  auto* owner = new py::object(a);
  std::shared_ptr<const void> keep(owner, [](const py::object* o) {
    py::gil_scoped_acquire gil;
    delete o;
  });
  float* data = static_cast<float*>(const_cast<void*>(a.data()));
  image->rgb = PixelVector(n, PixelAllocator<float>::Adopting(data, n, std::move(keep)));
  image->saturated.assign(size_t(s.width) * s.height, 0);
  return image;
}

}  // namespace

std::shared_ptr<Image> ImageFromArray(const py::array& array,
                                      const ReadOptions& options,
                                      const std::string& label) {
  const Shape s = ShapeOf(array, label);
  const bool is_u8 = array.dtype().is(py::dtype::of<uint8_t>());
  const bool is_u16 = array.dtype().is(py::dtype::of<uint16_t>());
  const bool is_f32 = array.dtype().is(py::dtype::of<float>());
  if (!is_u8 && !is_u16 && !is_f32)
    throw UsageError(label + ": expected float32, uint8 or uint16 pixels, got " +
                     std::string(py::str(array.dtype())));
  Colorspace cs = options.colorspace;
  if (cs == Colorspace::kAuto) cs = is_u8 ? Colorspace::kSrgb : Colorspace::kLinear;
  std::shared_ptr<Image> image;
  if (CanAdopt(array, s, cs, options)) {
    image = Adopt(array, s);
  } else {
    image = std::make_shared<Image>(s.width, s.height);
    if (is_u8) Decode<uint8_t>(array, s, cs, options, image.get());
    if (is_u16) Decode<uint16_t>(array, s, cs, options, image.get());
    if (is_f32) Decode<float>(array, s, cs, options, image.get());
  }
  image->path = label;
  image->source_format = is_u8    ? PixelFormat::kUint8
                         : is_u16 ? PixelFormat::kUint16
                                  : PixelFormat::kFloat;
  image->source_channels = s.channels;
  image->decoded_as = cs;
  return image;
}

std::shared_ptr<Image> MaskFromArray(const py::array& array, const std::string& label) {
  const Shape s = ShapeOf(array, label);
  auto mask = std::make_shared<Image>(s.width, s.height);
  const py::array_t<double, py::array::forcecast> values(array);
  const py::array& v = values;
  for (int row = 0; row < s.height; ++row) {
    for (int col = 0; col < s.width; ++col) {
      const float m = float(At<double>(v, s, size_t(row), size_t(col), 0));
      for (int c = 0; c < 3; ++c) mask->At(col, row)[c] = m;
    }
  }
  mask->path = label;
  return mask;
}

py::array_t<float> ArrayFromImage(const Image& image) {
  py::array_t<float> out({py::ssize_t(image.height), py::ssize_t(image.width), py::ssize_t(3)});
  std::copy(image.rgb.begin(), image.rgb.end(), out.mutable_data());
  return out;
}

}  // namespace ctfit::python
