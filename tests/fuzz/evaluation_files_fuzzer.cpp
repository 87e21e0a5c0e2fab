// libFuzzer target: the ground-truth and prediction CSVs of `earshot eval` and the joint
// states of `earshot localize --joints`. The input is read as ground truth, then as
// predictions and as tracks against a fixed truth of clips a and b (with speaker ids),
// then as joint states, and streamed (FrameStream) as predictions and as a truth.
#include <vector>

#include "earshot/core/evaluation.hpp"
#include "earshot/io/evaluation_files.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace earshot;
  fuzz::parse_input(data, size, ".csv",
                    [](const std::filesystem::path& path) { (void)io::read_ground_truth(path); });
  static const io::GroundTruth truth = [] {
    const std::filesystem::path path = fuzz::input_file("-truth.csv");
    const std::string text =
        "clip,frame,n_sources,azimuths_deg,speaker_ids\na,0,1,10,0\na,1,2,10;-170,0;1\nb,0,0,,\n";
    fuzz::write_input(path, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    io::GroundTruth t = io::read_ground_truth(path);
    std::filesystem::remove(path);
    return t;
  }();
  fuzz::parse_input(data, size, ".csv", [](const std::filesystem::path& path) {
    (void)io::read_predictions(path, truth);
  });
  fuzz::parse_input(data, size, ".csv", [](const std::filesystem::path& path) {
    (void)io::read_tracked_predictions(path, truth);
  });
  fuzz::parse_input(data, size, ".csv",
                    [](const std::filesystem::path& path) { (void)io::read_joint_states(path); });
  // Streamed as `earshot eval` reads them: the input as predictions against the fixed
  // truth, and as a truth against fixed predictions; every frame scored as eval scores it.
  const auto stream = [](const std::filesystem::path& truth_path,
                         const std::filesystem::path& predictions_path) {
    io::FrameStream frames(truth_path, predictions_path);
    KnownCountAccumulator known;
    std::vector<ScoredOutcome> outcomes;
    EvaluatedFrame frame;
    while (frames.next(frame)) {
      known.add(frame);
      judge_frame(frame, 5.0, outcomes);
    }
    (void)known.metrics();
  };
  const auto fixed = [](const char* extension, const std::string& text) {
    const std::filesystem::path path = fuzz::input_file(extension);
    fuzz::write_input(path, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    return path;
  };
  const std::filesystem::path truth_file = fixed(
      "-truth.csv",
      "clip,frame,n_sources,azimuths_deg,speaker_ids\na,0,1,10,0\na,1,2,10;-170,0;1\nb,0,0,,\n");
  const std::filesystem::path predictions_file =
      fixed("-predictions.csv", "clip,frame,azimuth_deg,score\na,0,12,0.9\nb,0,50,0.3\n");
  fuzz::parse_input<io::NotInTruthOrder>(
      data, size, ".csv", [&](const std::filesystem::path& path) { stream(truth_file, path); });
  fuzz::parse_input<io::NotInTruthOrder>(
      data, size, ".csv",
      [&](const std::filesystem::path& path) { stream(path, predictions_file); });
  std::filesystem::remove(truth_file);
  std::filesystem::remove(predictions_file);
  return 0;
}
