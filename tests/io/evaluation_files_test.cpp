// The evaluation CSV files: hand-made ground truth and predictions with known answers,
// and every malformed input named by file and line.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "earshot/core/evaluation.hpp"
#include "earshot/io/evaluation_files.hpp"
#include "support/test_support.hpp"

namespace earshot::io {
namespace {

using ::testing::HasSubstr;

using testing::kHandMadePredictionsCsv;
using testing::kHandMadeTruthCsv;
using testing::write_text;

TEST(EvaluationFiles, HandMadeFilesGiveTheHandComputedMetrics) {
  testing::TempDir dir;
  write_text(dir / "gt.csv", kHandMadeTruthCsv);
  write_text(dir / "pred.csv", kHandMadePredictionsCsv);
  const GroundTruth truth = read_ground_truth(dir / "gt.csv");
  EXPECT_EQ(truth.frames.size(), 5u);
  EXPECT_EQ(truth.clips, 5u);
  const std::vector<EvaluatedFrame> frames = join(truth, read_predictions(dir / "pred.csv", truth));
  ASSERT_EQ(frames.size(), 5u);
  EXPECT_TRUE(frames[2].predictions.empty());  // clip c: missing rows = no prediction
  const KnownCountMetrics known = evaluate_known_count(frames, 5.0);
  EXPECT_NEAR(known.overall.mae_deg, 470.0 / 6.0, 1e-9);
  EXPECT_NEAR(known.overall.accuracy, 2.0 / 6.0, 1e-9);
  EXPECT_NEAR(known.two_sources.mae_deg, 50.0, 1e-9);
  const PrecisionRecallCurve curve = evaluate_unknown_count(frames, 5.0);
  EXPECT_NEAR(curve.best_f1.f1, 0.5, 1e-9);
  EXPECT_NEAR(curve.average_precision, 37.0 / 180.0, 1e-9);
}

// Every frame the stream gives, or the exception it throws, as text.
std::vector<EvaluatedFrame> streamed(const std::filesystem::path& truth,
                                     const std::filesystem::path& predictions) {
  FrameStream stream(truth, predictions);
  std::vector<EvaluatedFrame> frames;
  EvaluatedFrame frame;
  while (stream.next(frame)) frames.push_back(frame);
  return frames;
}

TEST(FrameStream, GivesTheFramesOfTheJoinOneAtATime) {
  testing::TempDir dir;
  write_text(dir / "gt.csv", kHandMadeTruthCsv);
  write_text(dir / "pred.csv", kHandMadePredictionsCsv);
  const GroundTruth truth = read_ground_truth(dir / "gt.csv");
  const std::vector<EvaluatedFrame> joined = join(truth, read_predictions(dir / "pred.csv", truth));
  FrameStream stream(dir / "gt.csv", dir / "pred.csv");
  EvaluatedFrame frame;
  for (const EvaluatedFrame& expected : joined) {
    ASSERT_TRUE(stream.next(frame));
    EXPECT_EQ(frame.true_azimuths_deg, expected.true_azimuths_deg);
    ASSERT_EQ(frame.predictions.size(), expected.predictions.size());
    for (std::size_t k = 0; k < frame.predictions.size(); ++k) {
      EXPECT_EQ(frame.predictions[k].azimuth_deg, expected.predictions[k].azimuth_deg);
      EXPECT_EQ(frame.predictions[k].score, expected.predictions[k].score);
    }
  }
  EXPECT_FALSE(stream.next(frame));
  EXPECT_EQ(stream.clips(), 5u);
}

TEST(FrameStream, FilesInAnotherOrderAreToldApartFromBadOnes) {
  testing::TempDir dir;
  write_text(dir / "gt.csv", kHandMadeTruthCsv);
  const auto throws_order = [&](const std::string& truth, const std::string& predictions) {
    write_text(dir / "t.csv", truth);
    write_text(dir / "p.csv", predictions);
    try {
      streamed(dir / "t.csv", dir / "p.csv");
    } catch (const NotInTruthOrder&) {
      return true;
    }
    return false;
  };
  const std::string header = "clip,frame,azimuth_deg,score\n";
  // Predictions of e before a's: localize given the files in another order.
  EXPECT_TRUE(throws_order(kHandMadeTruthCsv, header + "e,0,3,0.6\na,0,12,0.9\n"));
  // A prediction of a frame the truth does not have: between two frames, past the last.
  EXPECT_TRUE(
      throws_order("clip,frame,n_sources,azimuths_deg\nx,0,0,\nx,2,0,\n", header + "x,1,0,0.5\n"));
  EXPECT_TRUE(throws_order(kHandMadeTruthCsv, header + "z,0,3,0.6\n"));
  EXPECT_TRUE(throws_order(kHandMadeTruthCsv, header + "e,1,3,0.6\n"));
  // A truth whose clip comes back, or whose frames go back.
  EXPECT_TRUE(throws_order("clip,frame,n_sources,azimuths_deg\nx,0,0,\ny,0,0,\nx,1,0,\n", header));
  EXPECT_TRUE(throws_order("clip,frame,n_sources,azimuths_deg\nx,1,0,\nx,0,0,\n", header));
  // In order, with a clip's rows split by no other: fine, frames need not be contiguous.
  EXPECT_FALSE(throws_order("clip,frame,n_sources,azimuths_deg\nx,0,0,\nx,5,1,20\ny,3,0,\n",
                            header + "x,5,21,0.9\ny,3,-40,0.2\n"));
  // A malformed row is an error naming the file and line, as read_predictions says.
  write_text(dir / "bad.csv", header + "a,0,12,0.9\nb,0,500,0.8\n");
  try {
    streamed(dir / "gt.csv", dir / "bad.csv");
    ADD_FAILURE() << "accepted an azimuth of 500";
  } catch (const FileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.csv':3: azimuth 500 out of range"));
  }
  write_text(dir / "tracks.csv",
             "clip,frame,azimuth_deg,score,track_id\na,0,12,0.9,1\na,0,100,0.95,1\n");
  try {
    streamed(dir / "gt.csv", dir / "tracks.csv");
    ADD_FAILURE() << "accepted a track twice in a frame";
  } catch (const FileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("tracks.csv':3: track 1 twice in frame 0 of clip a"));
  }
  write_text(dir / "empty.csv", "clip,frame,n_sources,azimuths_deg\n");
  try {
    streamed(dir / "empty.csv", dir / "bad.csv");
    ADD_FAILURE() << "accepted an empty truth";
  } catch (const FileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("empty.csv': no frames after the header"));
  }
}

std::string truth_error(const std::string& text) {
  testing::TempDir dir;
  write_text(dir / "gt.csv", text);
  try {
    read_ground_truth(dir / "gt.csv");
  } catch (const FileError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string prediction_error(const std::string& text) {
  testing::TempDir dir;
  write_text(dir / "gt.csv", kHandMadeTruthCsv);
  write_text(dir / "pred.csv", text);
  try {
    read_predictions(dir / "pred.csv", read_ground_truth(dir / "gt.csv"));
  } catch (const FileError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(EvaluationFiles, BadGroundTruthIsNamedByLine) {
  EXPECT_THAT(truth_error(""), HasSubstr("empty file, expected the header"));
  EXPECT_THAT(truth_error("clip,frame,azimuth\n"), HasSubstr("gt.csv':1: header"));
  EXPECT_THAT(truth_error("clip,frame,n_sources,azimuths_deg\n"), HasSubstr("no frames"));
  const std::string header = "clip,frame,n_sources,azimuths_deg\n";
  EXPECT_THAT(truth_error(header + "a,0,1\n"), HasSubstr("gt.csv':2: 3 columns, expected 4"));
  EXPECT_THAT(truth_error(header + "a,0,1,10\na,x,1,10\n"),
              HasSubstr(":3: frame 'x', expected a non-negative integer"));
  EXPECT_THAT(truth_error(header + "a,0,1,190\n"),
              HasSubstr(":2: azimuth 190 out of range, expected degrees in (-180, 180]"));
  EXPECT_THAT(truth_error(header + "a,0,1,-180\n"), HasSubstr("out of range"));
  EXPECT_THAT(truth_error(header + "a,0,2,10\n"), HasSubstr("n_sources is 2 but 1 azimuth"));
  EXPECT_THAT(truth_error(header + "a,0,1,10\na,0,1,12\n"),
              HasSubstr(":3: clip a frame 0 appears twice"));
}

TEST(EvaluationFiles, BadPredictionsAreNamedByLine) {
  const std::string header = "clip,frame,azimuth_deg,score\n";
  EXPECT_THAT(prediction_error(""), HasSubstr("empty file"));
  EXPECT_THAT(prediction_error(header + "a,0,10\n"), HasSubstr("pred.csv':2: 3 columns"));
  EXPECT_THAT(prediction_error(header + "zz,0,10,0.5\n"),
              HasSubstr(":2: clip 'zz' is not in the ground truth"));
  EXPECT_THAT(prediction_error(header + "a,7,10,0.5\n"),
              HasSubstr(":2: clip a has no frame 7 in the ground truth"));
  EXPECT_THAT(prediction_error(header + "a,0,400,0.5\n"), HasSubstr("azimuth 400 out of range"));
  EXPECT_THAT(prediction_error(header + "a,0,10,nan\n"),
              HasSubstr("score 'nan', expected a finite"));
  EXPECT_EQ(prediction_error(header), "(no error)");  // a method that never detects anything
}

TEST(EvaluationFiles, SpeakerIdsAndTracksAreReadAndChecked) {
  testing::TempDir dir;
  const std::string header = "clip,frame,n_sources,azimuths_deg,speaker_ids\n";
  write_text(dir / "gt.csv", header + "a,0,2,10;-20,3;0\na,1,0,,\n");
  const GroundTruth truth = read_ground_truth(dir / "gt.csv");
  EXPECT_EQ(truth.speaker_ids.at({"a", 0}), (std::vector<std::uint32_t>{3, 0}));
  EXPECT_TRUE(truth.speaker_ids.at({"a", 1}).empty());
  EXPECT_THAT(truth_error(header + "a,0,2,10;-20,3\n"),
              HasSubstr(":2: n_sources is 2 but 1 speaker id"));
  EXPECT_THAT(truth_error(header + "a,0,2,10;-20,3;3\n"), HasSubstr(":2: speaker id 3 twice"));
  EXPECT_THAT(truth_error(header + "a,0,1,10,x\n"),
              HasSubstr(":2: speaker_ids 'x', expected a non-negative integer"));
  EXPECT_THAT(truth_error(header + "a,0,1,10\n"), HasSubstr(":2: 4 columns, expected 5"));
  EXPECT_TRUE(read_ground_truth(testing::test_data("gt_frames.csv")).speaker_ids.empty());

  const std::string tracked = "clip,frame,azimuth_deg,score,track_id\n";
  write_text(dir / "tracks.csv", tracked + "a,0,11,0.9,1\na,0,-19,0.8,2\n");
  const auto tracks = read_tracked_predictions(dir / "tracks.csv", truth);
  ASSERT_EQ(tracks.at({"a", 0}).size(), 2u);
  EXPECT_EQ(tracks.at({"a", 0})[1].track_id, 2u);
  EXPECT_DOUBLE_EQ(tracks.at({"a", 0})[1].azimuth_deg, -19.0);
  write_text(dir / "twice.csv", tracked + "a,0,11,0.9,1\na,0,-19,0.8,1\n");
  EXPECT_THROW(
      {
        try {
          read_tracked_predictions(dir / "twice.csv", truth);
        } catch (const FileError& e) {
          EXPECT_THAT(e.what(), HasSubstr("twice.csv':3: track 1 twice in frame 0 of clip a"));
          throw;
        }
      },
      FileError);
  write_text(dir / "plain.csv", "clip,frame,azimuth_deg,score\na,0,11,0.9\n");
  EXPECT_THROW(read_tracked_predictions(dir / "plain.csv", truth), FileError);
  // The per-frame metrics read both forms alike.
  EXPECT_EQ(read_predictions(dir / "tracks.csv", truth).at({"a", 0}).size(), 2u);
  EXPECT_EQ(read_predictions(dir / "plain.csv", truth).at({"a", 0}).size(), 1u);
  // ... and refuse a track given twice in a frame, as the track metrics do.
  EXPECT_THROW(read_predictions(dir / "twice.csv", truth), FileError);
}

}  // namespace
}  // namespace earshot::io
