"""train/'s targets and validation numbers on hand-computed cases."""

import math
import pathlib
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "train"))
from earshot_train import dataset, metrics  # noqa: E402


class Targets(unittest.TestCase):
    def test_the_coding_of_design_md(self):
        t = dataset.encode_likelihood([10.0])
        self.assertAlmostEqual(t[10], 1.0, places=6)
        self.assertAlmostEqual(t[18], math.exp(-1.0), places=6)   # d = sigma
        self.assertAlmostEqual(t[2], math.exp(-1.0), places=6)
        self.assertAlmostEqual(t[26], math.exp(-4.0), places=6)   # d = 2 sigma
        self.assertLess(t[190], 1e-30)

    def test_wraps_around_the_circle_and_takes_the_max_over_sources(self):
        t = dataset.encode_likelihood([-178.0, 90.5])
        self.assertAlmostEqual(t[182], 1.0, places=6)               # -178 = 182
        self.assertAlmostEqual(t[174], math.exp(-1.0), places=6)
        self.assertAlmostEqual(t[190], math.exp(-1.0), places=6)
        self.assertAlmostEqual(t[90], math.exp(-0.25 / 64), places=6)
        self.assertAlmostEqual(t[91], math.exp(-0.25 / 64), places=6)

    def test_no_source_is_all_zero(self):
        self.assertEqual(float(np.abs(dataset.encode_likelihood([])).max()), 0.0)

    def test_frames_csv_errors_name_the_line(self):
        with tempfile.TemporaryDirectory() as d:
            path = pathlib.Path(d) / "frames.csv"
            path.write_text("clip,frame,n_sources,azimuths_deg\na,0,1,10\na,2,0,\n")
            with self.assertRaisesRegex(dataset.DataError, r"frames.csv:3: frame 2 of clip a, expected 1"):
                dataset.read_frames_csv(path)
            path.write_text("clip,frame,n_sources,azimuths_deg\na,0,2,10\n")
            with self.assertRaisesRegex(dataset.DataError, r"frames.csv:2: n_sources 2 but 1 azimuths"):
                dataset.read_frames_csv(path)


class Fingerprint(unittest.TestCase):
    def test_changes_with_the_labels_and_the_features_and_only_with_them(self):
        with tempfile.TemporaryDirectory() as d:
            d = pathlib.Path(d)
            (d / "clips.csv").write_text("clip,frames\na,3\n")
            np.save(d / "targets.npy", np.zeros((3, 360), dtype=np.float32))
            features = np.arange(3 * 306, dtype=np.float32).reshape(3, 6, 51)
            np.save(d / "gcc.npy", features)
            first = dataset.fingerprint(d, "gcc", sample_bytes=64)
            self.assertEqual(dataset.fingerprint(d, "gcc", sample_bytes=64), first)
            targets = np.zeros((3, 360), dtype=np.float32)
            targets[1, 7] = 1.0
            np.save(d / "targets.npy", targets)
            labels = dataset.fingerprint(d, "gcc", sample_bytes=64)
            self.assertNotEqual(labels, first)
            features[-1, -1, -1] += 1.0                     # the last bytes of the file
            np.save(d / "gcc.npy", features)
            self.assertNotEqual(dataset.fingerprint(d, "gcc", sample_bytes=64), labels)
            (d / "clips.csv").unlink()
            with self.assertRaisesRegex(dataset.DataError, r"no clips.csv"):
                dataset.fingerprint(d, "gcc")


class Metrics(unittest.TestCase):
    def test_known_and_unknown_number_of_sources(self):
        prediction = np.zeros((3, 360), dtype=np.float32)
        prediction[0, 12] = 0.9           # truth 10: error 2, correct
        prediction[1, 100] = 0.8          # truth 40 and 100: 100 right,
        prediction[1, 70] = 0.4           # 70 is 30 off 40 and under xi = 0.5
        prediction[2, 200] = 0.7          # no source: a false alarm
        azimuths = np.array([[10.0, np.nan], [40.0, 100.0], [np.nan, np.nan]], dtype=np.float32)
        s = metrics.summary(prediction, azimuths)
        self.assertAlmostEqual(s["mae"], (2 + 30 + 0) / 3)
        self.assertAlmostEqual(s["acc"], 2 / 3)
        self.assertAlmostEqual(s["precision"], 2 / 3)   # 12, 100 right; 200 wrong
        self.assertAlmostEqual(s["recall"], 2 / 3)      # 40 missed


if __name__ == "__main__":
    unittest.main()
