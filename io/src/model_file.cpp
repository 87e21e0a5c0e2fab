#include "earshot/io/model_file.hpp"

#include <toml++/toml.h>
#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "earshot/core/likelihood_average.hpp"
#include "earshot/core/network_localizer.hpp"
#include "earshot/core/quantization.hpp"
#include "earshot/core/quantized_networks.hpp"
#include "earshot/io/atomic_file.hpp"
#include "earshot/io/toml_number.hpp"

namespace earshot::io {

namespace {

constexpr char kMagic[8] = {'E', 'A', 'R', 'S', 'H', 'O', 'T', 'M'};
constexpr std::size_t kHeaderBytes = 8 + 4 + 4 + 8;
constexpr std::size_t kChecksumBytes = 4;
constexpr std::uint32_t kTypeFloat32 = static_cast<std::uint32_t>(TensorType::float32);
constexpr std::uint32_t kTypeInt8 = static_cast<std::uint32_t>(TensorType::int8);

// A little-endian unsigned integer of `width` bytes at `b`.
std::uint64_t le(const unsigned char* b, std::size_t width) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < width; ++i) v |= std::uint64_t{b[i]} << (8 * i);
  return v;
}

// Reads exactly `size` bytes or throws naming the file: a file that shrinks while it is
// read is an error, not a short model.
void read_exactly(std::istream& in, const std::filesystem::path& path, void* to, std::size_t size) {
  in.read(static_cast<char*>(to), static_cast<std::streamsize>(size));
  if (static_cast<std::size_t>(in.gcount()) != size) {
    throw FileError(quoted(path) + ": read error (the file ended early or cannot be read)");
  }
}

// Little-endian fields in order from a stream; every read is bounds-checked against the
// body's end. It streams, so that loading a model never holds the whole file (7 MB for
// TSNN-GCCFB) beside its tensors, and skipped tensors are never in memory at all.
class Reader {
 public:
  Reader(const std::filesystem::path& path, std::istream& in, std::size_t begin, std::size_t end)
      : path_(path), in_(in), at_(begin), end_(end) {
    in_.seekg(static_cast<std::streamoff>(begin));
  }

  std::uint64_t uint(std::size_t width, const std::string& what) {
    need(width, what);
    unsigned char b[8];
    read(b, width);
    return le(b, width);
  }
  std::string text(std::size_t size, const std::string& what) {
    need(size, what);
    std::string s(size, '\0');
    read(s.data(), size);
    return s;
  }
  void floats(std::vector<float>& out, std::size_t count, const std::string& what) {
    if (count > (end_ - at_) / 4) fail(what);
    out.resize(count);
    read(out.data(), 4 * count);
    if constexpr (std::endian::native == std::endian::big) {
      for (float& v : out) {
        std::uint32_t bits;
        std::memcpy(&bits, &v, 4);
        bits = __builtin_bswap32(bits);
        std::memcpy(&v, &bits, 4);
      }
    }
  }
  void int8s(std::vector<std::int8_t>& out, std::size_t count, const std::string& what) {
    need(count, what);
    out.resize(count);
    read(out.data(), count);
  }
  void skip(std::size_t size, const std::string& what) {
    need(size, what);
    at_ += size;
    in_.seekg(static_cast<std::streamoff>(at_));
  }
  std::size_t remaining() const { return end_ - at_; }

 private:
  void need(std::size_t size, const std::string& what) {
    if (size > end_ - at_) fail(what);
  }
  void read(void* to, std::size_t size) {
    read_exactly(in_, path_, to, size);
    at_ += size;
  }
  [[noreturn]] void fail(const std::string& what) {
    throw FileError(quoted(path_) + ": corrupt model file: " + what +
                    " runs past the end "
                    "of the tensor data");
  }
  const std::filesystem::path& path_;
  std::istream& in_;
  std::size_t at_, end_;
};

// Whether a network of `selection` reads a tensor: an int8 network reads no float
// weights (`.weight` beside `.weight_int8`), a float network no quantization tensors.
bool selected(const std::string& name, TensorType type, TensorSelection selection) {
  switch (selection) {
    case TensorSelection::int8_network:
      return !(type == TensorType::float32 && name.ends_with(".weight"));
    case TensorSelection::float_network: return !is_quantization_tensor(name);
    case TensorSelection::all: break;
  }
  return true;
}

// The checksum of the first `size` bytes of `in`, read in blocks.
std::uint32_t crc32_of_stream(std::istream& in, const std::filesystem::path& path,
                              std::size_t size) {
  std::vector<unsigned char> block(1 << 16);
  std::uint32_t crc = 0;
  in.seekg(0);
  for (std::size_t done = 0; done < size;) {
    const std::size_t n = std::min(block.size(), size - done);
    read_exactly(in, path, block.data(), n);
    crc = crc32_update(crc, block.data(), n);
    done += n;
  }
  return crc;
}

template <typename T>
T required(const toml::table& table, const std::string& key, const std::filesystem::path& path) {
  const toml::node* node = table.at_path(key).node();
  std::optional<T> value;
  if constexpr (std::is_same_v<T, double>) {
    if (node) value = toml_number(*node);
  } else {
    if (node) value = node->value<T>();
  }
  if (!value) {
    throw FileError(quoted(path) + ": model metadata: '" + key + "' is missing or not " +
                    (std::is_same_v<T, std::string> ? "a string" : "a number"));
  }
  return *value;
}

// [detection]: optional (models made before it have none).
void parse_detection(const toml::table& root, ModelFile& model, const std::filesystem::path& path) {
  const toml::node* detection = root.get("detection");
  if (detection == nullptr) return;
  if (!detection->is_table()) {
    throw FileError(quoted(path) + ": model metadata: 'detection' is not a table");
  }
  const double threshold = required<double>(root, "detection.threshold", path);
  if (!(threshold > 0.0 && threshold < 1.0)) {
    throw FileError(quoted(path) + ": model metadata: 'detection.threshold' is " +
                    std::to_string(threshold) + ", expected a likelihood between 0 and 1");
  }
  model.detection_threshold = threshold;
  if (const toml::node* chosen_on = root.at_path("detection.chosen_on").node()) {
    if (!chosen_on->is_string()) {
      throw FileError(quoted(path) + ": model metadata: 'detection.chosen_on' is not a string");
    }
    model.threshold_chosen_on = **chosen_on->as_string();
  }
  if (const toml::node* frames = root.at_path("detection.average_frames").node()) {
    const std::optional<std::int64_t> value = frames->value_exact<std::int64_t>();
    if (!value || *value < 1 || static_cast<std::uint64_t>(*value) > kMaxAverageFrames) {
      throw FileError(quoted(path) + ": model metadata: 'detection.average_frames' is " +
                      (value ? std::to_string(*value) : std::string("not an integer")) +
                      ", expected a whole number of frames from 1 to " +
                      std::to_string(kMaxAverageFrames));
    }
    model.average_frames = static_cast<std::size_t>(*value);
  }
}

void parse_metadata(ModelFile& model, const std::filesystem::path& path) {
  toml::table root;
  try {
    root = toml::parse(model.metadata);
  } catch (const toml::parse_error& e) {
    std::ostringstream where;
    where << e.source().begin;
    throw FileError(quoted(path) + ": model metadata is not valid TOML (" +
                    std::string(e.description()) + " at " + where.str() + ")");
  }
  try {
    model.architecture =
        architecture_from_string(required<std::string>(root, "architecture", path));
    model.feature_kind =
        feature_kind_from_string(required<std::string>(root, "features.kind", path));
  } catch (const std::invalid_argument& e) {
    throw FileError(quoted(path) + ": model metadata: " + e.what());
  }
  FeatureConfig& f = model.features;
  f.sample_rate_hz =
      static_cast<int>(required<std::int64_t>(root, "features.sample_rate_hz", path));
  f.window = static_cast<std::size_t>(required<std::int64_t>(root, "features.window", path));
  f.hop = static_cast<std::size_t>(required<std::int64_t>(root, "features.hop", path));
  f.max_delay = static_cast<int>(required<std::int64_t>(root, "features.max_delay", path));
  f.mel_bands = static_cast<std::size_t>(required<std::int64_t>(root, "features.mel_bands", path));
  f.mel_min_hz = required<double>(root, "features.mel_min_hz", path);
  f.mel_max_hz = required<double>(root, "features.mel_max_hz", path);
  model.array_name = required<std::string>(root, "array.name", path);
  const toml::array* positions = root.at_path("array.positions").as_array();
  if (!positions || positions->empty()) {
    throw FileError(quoted(path) + ": model metadata: 'array.positions' is missing or empty");
  }
  for (std::size_t m = 0; m < positions->size(); ++m) {
    const toml::array* p = (*positions)[m].as_array();
    double c[3] = {0.0, 0.0, 0.0};
    bool ok = p && p->size() == 3;
    for (std::size_t k = 0; ok && k < 3; ++k) {
      const std::optional<double> value = toml_number((*p)[k]);
      ok = value.has_value();
      if (ok) c[k] = *value;
    }
    const Vec3 v{c[0], c[1], c[2]};
    if (!ok) {
      throw FileError(quoted(path) + ": model metadata: 'array.positions[" + std::to_string(m) +
                      "]' is not three numbers (metres)");
    }
    model.positions.push_back(v);
  }
  parse_detection(root, model, path);
}

std::string position_text(const Vec3& p) {
  char text[64];
  std::snprintf(text, sizeof text, "(%.4f, %.4f, %.4f)", p.x, p.y, p.z);
  return text;
}

}  // namespace

std::string metadata_without_table(const std::string& metadata, std::string_view header) {
  std::istringstream in(metadata);
  std::string text, line;
  for (bool in_table = false; std::getline(in, line);) {
    const std::string::size_type first = line.find_first_not_of(" \t");
    if (first != std::string::npos && line[first] == '[') {
      in_table = line.compare(first, header.size(), header) == 0;
    }
    if (!in_table) text += line + '\n';
  }
  text.erase(text.find_last_not_of(" \t\n") + 1);
  return text;
}

void set_detection_threshold(ModelFile& model, double threshold, const std::string& chosen_on,
                             std::optional<std::size_t> average_frames) {
  if (!(threshold > 0.0 && threshold < 1.0)) {
    throw std::invalid_argument("detection threshold " + std::to_string(threshold) +
                                ": expected a likelihood between 0 and 1");
  }
  if (average_frames) {
    if (const char* error = average_frames_error(*average_frames)) {
      throw std::invalid_argument(std::to_string(*average_frames) + " " + error);
    }
  }
  // The text less any [detection] table (a second one would not parse), plus the new one
  // after one blank line: the rest keeps its layout and numbers.
  std::string text = metadata_without_table(model.metadata, "[detection]");
  char number[32];
  const auto written = std::to_chars(number, number + sizeof number, threshold);  // shortest
  std::ostringstream table;
  table << "\n\n[detection]\nthreshold = " << std::string(number, written.ptr)
        << "\nchosen_on = " << toml::value<std::string>(chosen_on) << '\n';
  if (average_frames) table << "average_frames = " << *average_frames << '\n';
  text += table.str();
  try {
    (void)toml::parse(text);
  } catch (const toml::parse_error& e) {
    throw std::invalid_argument("the model's metadata does not take a [detection] table (" +
                                std::string(e.description()) + ")");
  }
  model.metadata = text;
  model.detection_threshold = threshold;
  model.threshold_chosen_on = chosen_on;
  model.average_frames = average_frames;
}

std::uint32_t crc32_update(std::uint32_t crc, const unsigned char* data, std::size_t size) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  crc ^= 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) crc = table[(crc ^ data[i]) & 0xFFu] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

std::uint32_t crc32(const unsigned char* data, std::size_t size) {
  return crc32_update(0, data, size);
}

ModelFile read_model_file(const std::filesystem::path& path, TensorSelection selection) {
  require_file(path, "a model file (.eshm)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(quoted(path) + ": cannot open the model file");
  std::error_code error;
  const std::uintmax_t size_on_disk = std::filesystem::file_size(path, error);
  if (error) throw FileError(quoted(path) + ": cannot read its size: " + error.message());
  // On a 32-bit userland (Pepper) a size_t cannot hold a file over 4 GB: refused, not wrapped.
  if (size_on_disk > std::numeric_limits<std::size_t>::max()) {
    throw FileError(quoted(path) + ": " + std::to_string(size_on_disk) +
                    " bytes, too large for a model file here");
  }
  const auto file_size = static_cast<std::size_t>(size_on_disk);
  unsigned char header[kHeaderBytes] = {};
  read_exactly(in, path, header, std::min(file_size, kHeaderBytes));
  if (file_size < sizeof kMagic || std::memcmp(header, kMagic, sizeof kMagic) != 0) {
    throw FileError(quoted(path) +
                    ": not an earshot model file (it does not start with "
                    "\"EARSHOTM\"; models are written by train/train.py)");
  }
  if (file_size < kHeaderBytes + kChecksumBytes) {
    throw FileError(quoted(path) + ": truncated model file: " + std::to_string(file_size) +
                    " bytes, shorter than the header");
  }
  const std::uint64_t version = le(header + 8, 4);
  if (version < 1 || version > kModelFormatVersion) {
    throw FileError(quoted(path) + ": model format version " + std::to_string(version) +
                    ", this earshot reads versions 1 to " + std::to_string(kModelFormatVersion) +
                    " (docs/MODEL_FORMAT.md)");
  }
  const std::uint64_t declared = le(header + 16, 8);
  if (declared != file_size) {
    throw FileError(
        quoted(path) +
        (declared > file_size ? ": truncated model file: " : ": model file too long: ") +
        std::to_string(file_size) + " bytes, its header says " + std::to_string(declared));
  }
  const std::size_t body_end = file_size - kChecksumBytes;
  const std::uint32_t computed = crc32_of_stream(in, path, body_end);
  unsigned char trailer[kChecksumBytes];
  read_exactly(in, path, trailer, kChecksumBytes);
  const auto stored = static_cast<std::uint32_t>(le(trailer, kChecksumBytes));
  if (stored != computed) {
    char text[96];
    std::snprintf(text, sizeof text, "CRC-32 %08x of the content, %08x stored", computed, stored);
    throw FileError(quoted(path) + ": corrupt model file: checksum mismatch (" + text + ")");
  }

  ModelFile model;
  Reader reader(path, in, kHeaderBytes, body_end);
  model.metadata =
      reader.text(static_cast<std::size_t>(reader.uint(4, "the metadata length")), "the metadata");
  parse_metadata(model, path);
  const std::uint64_t count = reader.uint(4, "the tensor count");
  std::set<std::string> skipped;  // names not kept, still checked for duplicates
  for (std::uint64_t t = 0; t < count; ++t) {
    const std::string label = "tensor " + std::to_string(t);
    std::string name = reader.text(static_cast<std::size_t>(reader.uint(4, label)), label);
    const std::uint64_t type = reader.uint(4, name);
    // int8 tensors (quantized models) came with version 2.
    if (type != kTypeFloat32 && !(type == kTypeInt8 && version >= 2)) {
      throw FileError(quoted(path) + ": tensor '" + name + "' has type " + std::to_string(type) +
                      ", expected 1 (float32)" + (version >= 2 ? " or 2 (int8)" : ""));
    }
    Tensor tensor;
    tensor.type = static_cast<TensorType>(type);
    const std::uint64_t rank = reader.uint(4, name);
    if (rank == 0 || rank > 8) {
      throw FileError(quoted(path) + ": tensor '" + name + "' has rank " + std::to_string(rank) +
                      ", expected 1 to 8");
    }
    std::uint64_t elements = 1;
    for (std::uint64_t d = 0; d < rank; ++d) {
      const std::uint64_t dim = reader.uint(4, name);
      elements *= dim;
      if (dim == 0 || elements > reader.remaining()) {
        throw FileError(quoted(path) + ": corrupt model file: tensor '" + name +
                        "' is larger than the file");
      }
      tensor.shape.push_back(static_cast<std::size_t>(dim));
    }
    const auto values = static_cast<std::size_t>(elements);
    const std::string what = "tensor '" + name + "'";
    if (!selected(name, tensor.type, selection)) {
      reader.skip(tensor.type == TensorType::int8 ? values : 4 * values, what);
      if (!skipped.insert(name).second) {
        throw FileError(quoted(path) + ": tensor '" + name + "' appears twice");
      }
      continue;
    }
    if (tensor.type == TensorType::int8) {
      reader.int8s(tensor.int8s, values, what);
    } else {
      reader.floats(tensor.values, values, what);
    }
    if (skipped.contains(name) || !model.tensors.emplace(name, std::move(tensor)).second) {
      throw FileError(quoted(path) + ": tensor '" + name + "' appears twice");
    }
  }
  if (reader.remaining() != 0) {
    throw FileError(quoted(path) + ": corrupt model file: " + std::to_string(reader.remaining()) +
                    " bytes after the last tensor");
  }
  return model;
}

void write_model_file(const std::filesystem::path& path, const ModelFile& model) {
  std::vector<unsigned char> bytes(kMagic, kMagic + sizeof kMagic);
  auto put = [&bytes](std::uint64_t value, std::size_t width) {
    for (std::size_t i = 0; i < width; ++i)
      bytes.push_back(static_cast<unsigned char>(value >> (8 * i)));
  };
  auto put_bytes = [&bytes](const void* data, std::size_t size) {
    const auto* b = static_cast<const unsigned char*>(data);
    bytes.insert(bytes.end(), b, b + size);
  };
  put(kModelFormatVersion, 4);
  put(0, 4);  // flags
  put(0, 8);  // the file size, filled in below
  put(model.metadata.size(), 4);
  put_bytes(model.metadata.data(), model.metadata.size());
  put(model.tensors.size(), 4);
  for (const auto& [name, tensor] : model.tensors) {
    put(name.size(), 4);
    put_bytes(name.data(), name.size());
    put(static_cast<std::uint32_t>(tensor.type), 4);
    put(tensor.shape.size(), 4);
    for (std::size_t dim : tensor.shape) put(dim, 4);
    if (tensor.type == TensorType::int8) {
      put_bytes(tensor.int8s.data(), tensor.int8s.size());
    } else {
      for (float v : tensor.values) {
        std::uint32_t bits;
        std::memcpy(&bits, &v, 4);
        put(bits, 4);
      }
    }
  }
  const std::uint64_t size = bytes.size() + kChecksumBytes;
  for (std::size_t i = 0; i < 8; ++i) bytes[16 + i] = static_cast<unsigned char>(size >> (8 * i));
  put(crc32(bytes.data(), bytes.size()), 4);
  write_file_atomically(path, [&bytes](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  });
}

void check_model_matches(const ModelFile& model, const std::filesystem::path& path,
                         const ArrayGeometry& array, const FeatureConfig& features) {
  const std::string made = quoted(path) + ": the model was made for ";
  if (model.feature_kind != input_kind(model.architecture)) {
    throw FileError(made + to_string(model.feature_kind) + " features, but " +
                    to_string(model.architecture) + " takes " +
                    to_string(input_kind(model.architecture)));
  }
  const FeatureConfig& m = model.features;
  auto differ = [&](const char* key, double trained, double here) {
    if (std::abs(trained - here) > 1e-9 * std::max(1.0, std::abs(here))) {
      char text[160];
      std::snprintf(text, sizeof text, "features.%s = %g, this earshot computes %g", key, trained,
                    here);
      throw FileError(made + text);
    }
  };
  differ("sample_rate_hz", m.sample_rate_hz, features.sample_rate_hz);
  differ("window", static_cast<double>(m.window), static_cast<double>(features.window));
  differ("hop", static_cast<double>(m.hop), static_cast<double>(features.hop));
  differ("max_delay", m.max_delay, features.max_delay);
  differ("mel_bands", static_cast<double>(m.mel_bands), static_cast<double>(features.mel_bands));
  differ("mel_min_hz", m.mel_min_hz, features.mel_min_hz);
  differ("mel_max_hz", m.mel_max_hz, features.mel_max_hz);
  if (model.positions.size() != array.size()) {
    throw FileError(made + "the array '" + model.array_name + "' of " +
                    std::to_string(model.positions.size()) + " microphones, not '" + array.name() +
                    "' of " + std::to_string(array.size()));
  }
  for (std::size_t i = 0; i < array.size(); ++i) {
    const Vec3& a = model.positions[i];
    const Vec3& b = array.microphone(i).position;
    if (std::abs(a.x - b.x) > 1e-4 || std::abs(a.y - b.y) > 1e-4 || std::abs(a.z - b.z) > 1e-4) {
      throw FileError(made + "the array '" + model.array_name + "' (microphone " +
                      std::to_string(i) + " at " + position_text(a) + " m), not '" + array.name() +
                      "' (at " + position_text(b) + " m)");
    }
  }
}

std::filesystem::path shipped_model_path(NetworkArchitecture architecture) {
  const std::string file = std::string(to_string(architecture)) + ".eshm";
  std::vector<std::filesystem::path> places;
  if (const char* dir = std::getenv("EARSHOT_MODEL_DIR"); dir && *dir) places.emplace_back(dir);
  places.emplace_back(EARSHOT_INSTALLED_MODEL_DIR);
  places.emplace_back(EARSHOT_SOURCE_MODEL_DIR);
  std::string looked;
  for (const std::filesystem::path& dir : places) {
    if (std::filesystem::exists(dir / file)) return dir / file;
    looked += (looked.empty() ? "" : ", ") + quoted(dir);
  }
  throw FileError("no shipped model " + file + " in " + looked +
                  " (set EARSHOT_MODEL_DIR or pass --model)");
}

std::unique_ptr<Localizer> load_network_localizer(const std::filesystem::path& path,
                                                  const ArrayGeometry& array,
                                                  const NetworkOptions& options,
                                                  const FeatureConfig& features) {
  const ModelFile model =
      read_model_file(path, options.precision == Precision::int8 ? TensorSelection::int8_network
                                                                 : TensorSelection::float_network);
  check_model_matches(model, path, array, features);
  if (options.precision == Precision::int8 &&
      !has_int8_tensors(model.architecture, model.tensors)) {
    throw FileError(quoted(path) +
                    ": the model has no int8 tensors: quantize it with "
                    "`earshot quantize` or choose --precision float");
  }
  try {
    std::unique_ptr<Network> network =
        options.precision == Precision::int8
            ? make_int8_network(model.architecture, model.tensors, features,
                                int8_kernels(options.isa))
            : make_network(model.architecture, model.tensors, features, float_kernels(options.isa));
    auto localizer = std::make_unique<NetworkLocalizer>(std::move(network), array, features,
                                                        feature_kernels(options.isa));
    if (model.detection_threshold) {
      localizer->set_detection_threshold(static_cast<float>(*model.detection_threshold));
    }
    localizer->set_average_frames(model.average_frames);
    return localizer;
  } catch (const std::invalid_argument& e) {
    throw FileError(quoted(path) + ": " + e.what());
  }
}

}  // namespace earshot::io
