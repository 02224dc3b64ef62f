// Texture images through OpenImageIO: files and in-memory bytes (IOMemReader / IOVecOutput
// proxies, so nothing touches a temporary file), converted to 8 bits per channel. Dimensions
// are checked against the limits from the header before any pixel is decoded.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cstring>
#include <string>

#include "t3dv/io.h"
#include "text_util.h"

namespace t3dv {
namespace {

using namespace io_detail;
namespace oiio = OIIO;

std::string oiio_error(const oiio::ImageInput* in) {
  // Read (and so clear) both the reader's and the global error, so neither keeps a message.
  std::string e = in ? in->geterror() : std::string();
  const std::string global = oiio::geterror();
  if (e.empty()) e = global;
  if (e.empty()) e = "unreadable image";
  // Keep the first line: OIIO sometimes appends several.
  if (const auto nl = e.find('\n'); nl != std::string::npos) e.resize(nl);
  return e;
}

Status check_spec(const oiio::ImageSpec& spec, const ImageReadLimits& limits,
                  const std::string& name) {
  if (spec.width <= 0 || spec.height <= 0 || spec.depth != 1 || spec.nchannels <= 0) {
    return parse_error(name + ": invalid image dimensions " + std::to_string(spec.width) + "x" +
                       std::to_string(spec.height));
  }
  if (spec.width > limits.max_dimension || spec.height > limits.max_dimension) {
    return limit_exceeded(name + ": image is " + std::to_string(spec.width) + "x" +
                          std::to_string(spec.height) + ", more than the limit of " +
                          std::to_string(limits.max_dimension));
  }
  return {};
}

/// Keeps alpha unassociated: by default OIIO premultiplies PNG colour by alpha on reading,
/// which would make an RGBA round trip lossy.
oiio::ImageSpec unassociated_alpha_config() {
  oiio::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  return config;
}

/// Reads the first subimage of an opened input, at most 4 channels, as 8 bits.
Result<Image> read_pixels(oiio::ImageInput& in, const ImageReadLimits& limits,
                          const std::string& name) {
  const oiio::ImageSpec& spec = in.spec();
  T3DV_RETURN_IF_ERROR(check_spec(spec, limits, name));
  Image img;
  img.width = spec.width;
  img.height = spec.height;
  img.channels = std::min(spec.nchannels, 4);
  img.pixels.resize(std::size_t(img.width) * std::size_t(img.height) * std::size_t(img.channels));
  if (!in.read_image(0, 0, 0, img.channels, oiio::TypeDesc::UINT8, img.pixels.data())) {
    return parse_error(name + ": " + oiio_error(&in));
  }
  // Truncated files may decode partially and only flag the error afterwards.
  if (in.has_error()) return parse_error(name + ": " + oiio_error(&in));
  return img;
}

/// A file name whose extension makes OpenImageIO pick the right reader for in-memory bytes.
const char* memory_name_for(const std::vector<std::uint8_t>& b) {
  auto starts = [&](std::initializer_list<int> sig) {
    if (b.size() < sig.size()) return false;
    std::size_t i = 0;
    for (int c : sig) {
      if (b[i++] != c) return false;
    }
    return true;
  };
  if (starts({0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a})) return "memory.png";
  if (starts({0xff, 0xd8, 0xff})) return "memory.jpg";
  if (starts({'I', 'I', 0x2a, 0x00}) || starts({'M', 'M', 0x00, 0x2a})) return "memory.tif";
  if (starts({'B', 'M'})) return "memory.bmp";
  return nullptr;
}

Status check_image(const Image& image, const std::string& name) {
  if (image.width <= 0 || image.height <= 0 || image.channels < 1 || image.channels > 4 ||
      image.pixels.size() !=
          std::size_t(image.width) * std::size_t(image.height) * std::size_t(image.channels)) {
    return invalid_argument(name + ": image has inconsistent dimensions/channels/pixel count");
  }
  return {};
}

}  // namespace

Result<ImageInfo> read_image_info(const std::string& path) {
  if (!regular_file_exists(path)) return not_found(path + ": no such file");
  auto in = oiio::ImageInput::open(path);
  if (!in) return parse_error(path + ": " + oiio_error(nullptr));
  const oiio::ImageSpec& spec = in->spec();
  ImageInfo info{spec.width, spec.height, spec.nchannels};
  in->close();
  return info;
}

Result<Image> read_image(const std::string& path, const ImageReadLimits& limits) {
  if (!regular_file_exists(path)) return not_found(path + ": no such file");
  const oiio::ImageSpec config = unassociated_alpha_config();
  auto in = oiio::ImageInput::open(path, &config);
  if (!in) return parse_error(path + ": " + oiio_error(nullptr));
  auto result = read_pixels(*in, limits, path);
  in->close();
  return result;
}

Result<ImageInfo> check_texture_file(const std::string& path, const ImageReadLimits& limits) {
  T3DV_ASSIGN_OR_RETURN(const Image image, read_image(path, limits));
  return ImageInfo{image.width, image.height, image.channels};
}

Result<Image> decode_image(const std::vector<std::uint8_t>& bytes, const ImageReadLimits& limits) {
  const char* name = memory_name_for(bytes);
  if (!name) return parse_error("image in memory: unrecognised format (not PNG, JPEG, TIFF, BMP)");
  oiio::Filesystem::IOMemReader reader(bytes.data(), bytes.size());
  auto in = oiio::ImageInput::create(name, false, nullptr, &reader);
  if (!in) return parse_error(std::string("image in memory: ") + oiio_error(nullptr));
  // create() only attaches the proxy when it also opens; hand it over before open().
  oiio::ImageSpec spec;
  if (!in->set_ioproxy(&reader) || !in->open(name, spec, unassociated_alpha_config())) {
    return parse_error(std::string("image in memory: ") + oiio_error(in.get()));
  }
  auto result = read_pixels(*in, limits, "image in memory");
  in->close();
  return result;
}

Result<std::vector<std::uint8_t>> encode_image(const Image& image, const std::string& format) {
  T3DV_RETURN_IF_ERROR(check_image(image, "encode_image"));
  std::string fmt = format;
  for (char& c : fmt) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (fmt == "jpeg") fmt = "jpg";
  if (fmt != "png" && fmt != "jpg") {
    return invalid_argument("encode_image: format must be png or jpg, not " + quote(format));
  }
  // JPEG has no alpha: drop it (grey+alpha -> grey, RGBA -> RGB).
  const Image* src = &image;
  Image opaque;
  if (fmt == "jpg" && (image.channels == 2 || image.channels == 4)) {
    opaque.width = image.width;
    opaque.height = image.height;
    opaque.channels = image.channels - 1;
    const std::size_t n = std::size_t(image.width) * std::size_t(image.height);
    opaque.pixels.resize(n * std::size_t(opaque.channels));
    for (std::size_t i = 0; i < n; ++i) {
      std::memcpy(&opaque.pixels[i * std::size_t(opaque.channels)],
                  &image.pixels[i * std::size_t(image.channels)], std::size_t(opaque.channels));
    }
    src = &opaque;
  }
  std::vector<unsigned char> buf;
  oiio::Filesystem::IOVecOutput vec(buf);
  const std::string name = "memory." + fmt;
  auto out = oiio::ImageOutput::create(name, &vec);
  if (!out) return internal_error("encode_image: no " + fmt + " writer: " + oiio::geterror());
  oiio::ImageSpec spec(src->width, src->height, src->channels, oiio::TypeDesc::UINT8);
  spec.attribute("oiio:UnassociatedAlpha", 1);  // pixels are stored as given, not premultiplied
  if (fmt == "jpg") spec.attribute("Compression", "jpeg:95");
  if (!out->open(name, spec) || !out->write_image(oiio::TypeDesc::UINT8, src->pixels.data()) ||
      !out->close()) {
    return io_error("encode_image: " + out->geterror());
  }
  return std::vector<std::uint8_t>(buf.begin(), buf.end());
}

Status write_image(const Image& image, const std::string& path) {
  const std::string ext = lower_extension(path);
  std::string fmt;
  if (ext == ".png") {
    fmt = "png";
  } else if (ext == ".jpg" || ext == ".jpeg") {
    fmt = "jpg";
  } else {
    return invalid_argument(path + ": image extension must be .png, .jpg or .jpeg");
  }
  auto bytes = encode_image(image, fmt);
  if (!bytes.ok()) return bytes.status().with_context(path);
  return write_file_atomic(path, bytes->data(), bytes->size());
}

}  // namespace t3dv
