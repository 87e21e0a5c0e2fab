"""train/earshot_train/model_file.py's metadata reader, which the report scripts use for
each model's detection threshold: on files its writer makes, with and without [detection],
and on damaged ones."""

import sys
import tempfile
import unittest
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "train"))
from earshot_train import model_file  # noqa: E402

METADATA = 'architecture = "mlp-gcc"\n\n[training]\nepochs = 3\n'


class ModelMetadata(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.path = Path(self.dir.name) / "m.eshm"

    def tearDown(self):
        self.dir.cleanup()

    def write(self, metadata):
        model_file.write(self.path, metadata, [("fc1.bias", np.zeros(3, dtype=np.float32))])

    def test_threshold_of_a_model_with_and_without_detection(self):
        self.write(METADATA)
        self.assertEqual(model_file.read_metadata(self.path)["training"]["epochs"], 3)
        self.assertEqual(model_file.detection_threshold(self.path), 0.5)
        self.write(METADATA + "\n[detection]\nthreshold = 0.4293\nchosen_on = 'valid'\n")
        self.assertEqual(model_file.detection_threshold(self.path), 0.4293)
        self.write(METADATA + "\n[detection]\nthreshold = 1.5\n")
        with self.assertRaisesRegex(ValueError, r"m\.eshm: .*'detection.threshold' is 1.5"):
            model_file.detection_threshold(self.path)

    def test_damaged_files_are_refused_by_name(self):
        self.write(METADATA)
        good = self.path.read_bytes()
        for name, data, message in [
                ("flipped", good[:40] + bytes([good[40] ^ 1]) + good[41:], "checksum mismatch"),
                ("cut", good[:-9], "the header says"),
                ("other", b"RIFF" + good[4:], "not an earshot model file"),
                ("v3", good[:8] + b"\x03" + good[9:], "version 3")]:
            bad = Path(self.dir.name) / f"{name}.eshm"
            bad.write_bytes(data)
            with self.assertRaisesRegex(ValueError, rf"{name}\.eshm: .*{message}"):
                model_file.read_metadata(bad)


if __name__ == "__main__":
    unittest.main()
