#pragma once
// earshot model files (.eshm, docs/MODEL_FORMAT.md), written by train/: a trained
// network's tensors plus what it was trained for (feature settings, array geometry),
// behind a magic, a format version, the file's size and a CRC-32.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/core/feature_config.hpp"
#include "earshot/core/isa.hpp"
#include "earshot/core/localizer.hpp"
#include "earshot/core/networks.hpp"
#include "earshot/io/error.hpp"

namespace earshot::io {

// 1: float32 tensors; 2: int8 tensors too (quantized models). Both are read.
inline constexpr std::uint32_t kModelFormatVersion = 2;

struct ModelFile {
  NetworkArchitecture architecture = NetworkArchitecture::tsnn_gccfb;
  FeatureKind feature_kind = FeatureKind::gccfb;
  FeatureConfig features;
  std::string array_name;
  std::vector<Vec3> positions;  // metres, array frame, channel order
  std::string metadata;         // the TOML text as stored (training details included)
  TensorMap tensors;
  // [detection]: the likelihood threshold xi chosen for this model on a validation split
  // (`earshot model --set-threshold`), and which split; none in older models. With it,
  // how many frames' maps it was chosen for, averaged (core/likelihood_average.hpp); none:
  // each frame alone, as models made before the average.
  std::optional<double> detection_threshold;
  std::string threshold_chosen_on;
  std::optional<std::size_t> average_frames;
};

// Stores `threshold` (within (0, 1)), the frames averaged when it was chosen (none: each
// frame alone; else 1..kMaxAverageFrames) and where it was chosen in the model's
// [detection] metadata, replacing any there was (std::invalid_argument for a value out of
// range); the rest of the metadata text is kept as it is.
void set_detection_threshold(ModelFile& model, double threshold, const std::string& chosen_on,
                             std::optional<std::size_t> average_frames = std::nullopt);

// Model metadata text without its table `header` ("[quantization]": the header line and
// the lines up to the next table), trailing blank lines dropped; every other line is kept
// as it is (train/ and `earshot quantize` wrote them, so their layout stays).
std::string metadata_without_table(const std::string& metadata, std::string_view header);

// Which tensors to keep: every one (to rewrite or inspect a model), or only those a float
// or an int8 network reads (a daemon then never holds the weights it does not run).
enum class TensorSelection { all, float_network, int8_network };

// Throws FileError naming the file and what is wrong: not a model file, truncated, an
// unknown format version, a checksum mismatch (corrupt), bad metadata or tensors. Every
// tensor is checked (the checksum covers the whole file) whichever are kept.
ModelFile read_model_file(const std::filesystem::path& path,
                          TensorSelection selection = TensorSelection::all);

// Writes `model` (metadata and tensors as they are) in the current format version, whole
// or not at all. Throws FileError naming the file.
void write_model_file(const std::filesystem::path& path, const ModelFile& model);

// IEEE 802.3 CRC-32 (zlib's crc32), the checksum of model files; crc32_update continues
// a checksum over more data (crc32_update(crc32(a), b) == crc32(a then b)).
std::uint32_t crc32(const unsigned char* data, std::size_t size);
std::uint32_t crc32_update(std::uint32_t crc, const unsigned char* data, std::size_t size);

// Throws FileError naming the file and the setting when the model was made for other
// features or another array (positions compared to 0.1 mm).
void check_model_matches(const ModelFile& model, const std::filesystem::path& path,
                         const ArrayGeometry& array, const FeatureConfig& features);

// The shipped model of an architecture: $EARSHOT_MODEL_DIR, then the installed
// models, then the source tree's models/. Throws FileError listing where it looked.
std::filesystem::path shipped_model_path(NetworkArchitecture architecture);

struct NetworkOptions {
  Precision precision = Precision::int8;
  Isa isa = default_isa();  // the kernels of the features and of the network
};

// read + check + build: the network as a localization method for this array. int8 needs
// a quantized model (`earshot quantize`); FileError says so otherwise.
std::unique_ptr<Localizer> load_network_localizer(const std::filesystem::path& path,
                                                  const ArrayGeometry& array,
                                                  const NetworkOptions& options = {},
                                                  const FeatureConfig& features = {});

}  // namespace earshot::io
