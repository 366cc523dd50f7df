#include "lamina/serve/jpeg.h"

#include <turbojpeg.h>

#include <memory>

#include "lamina/common/error.h"

namespace lamina {

std::string encode_jpeg(const std::vector<uint8_t>& pixels, int width, int height, int channels,
                        const JpegParams& params) {
  if (size_t(width) * size_t(height) * size_t(channels) != pixels.size() || (channels != 1 && channels != 3))
    throw Error(ErrorKind::usage, "encode_jpeg: pixels do not match the size");
  const std::unique_ptr<void, int (*)(tjhandle)> handle(tjInitCompress(), tjDestroy);
  if (!handle) throw Error(ErrorKind::bad_input, "turbojpeg: cannot start the compressor");
  unsigned char* out = nullptr;
  unsigned long size = 0;
  const int format = channels == 3 ? TJPF_RGB : TJPF_GRAY;
  const int sampling = channels == 1 ? TJSAMP_GRAY : params.subsample ? TJSAMP_420 : TJSAMP_444;
  const int status = tjCompress2(handle.get(), pixels.data(), width, 0, height, format, &out, &size, sampling,
                                 params.quality, TJFLAG_FASTDCT);
  const std::unique_ptr<unsigned char, void (*)(unsigned char*)> owned(out, tjFree);
  if (status != 0) throw Error(ErrorKind::bad_input, std::string("turbojpeg: ") + tjGetErrorStr2(handle.get()));
  return std::string(reinterpret_cast<const char*>(out), size);
}

}  // namespace lamina
