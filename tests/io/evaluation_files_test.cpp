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

}  // namespace
}  // namespace earshot::io
