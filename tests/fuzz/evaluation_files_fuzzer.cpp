// libFuzzer target: the ground-truth and prediction CSVs of `earshot eval` and the joint
// states of `earshot localize --joints`. The input is read as ground truth, then as
// predictions and as tracks against a fixed truth of clips a and b (with speaker ids),
// then as joint states.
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
  return 0;
}
