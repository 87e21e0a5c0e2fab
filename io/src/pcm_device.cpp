#include "earshot/io/pcm_device.hpp"

namespace earshot::io {

const char* to_string(SampleFormat format) {
  return format == SampleFormat::s16_le ? "S16_LE" : "S32_LE";
}

std::size_t bytes_per_sample(SampleFormat format) { return format == SampleFormat::s16_le ? 2 : 4; }

}  // namespace earshot::io
