"""scripts/eval_output.py, the report scripts' one reader of `earshot eval`'s tables, on a
report written here in its format (tools/eval_command.cpp)."""

import sys
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))
import eval_output  # noqa: E402

REPORT = """ground truth frames.csv: 2 clips, 10 frames (N=0: 4, N=1: 6, N>=2: 0), 6 sources

Known number of sources (frames with N >= 1; E_a = 5 deg)
                  overall        N = 1          N = 2
method                MAE   ACC      MAE   ACC      MAE   ACC
tsnn                21.60 0.600    18.10 0.661        -     -
srp-phat            54.85 0.240    63.46 0.231        -     -
                        6              6              0        (frames)

Unknown number of sources (all frames; threshold swept)
method                AP  bestF1  precision     recall  threshold  predictions
tsnn               0.579   0.647      0.780      0.553     0.5033          189
srp-phat           0.040   0.193      0.156      0.255     0.6891          126

Frames without a source (N = 0): share with a detection
method                  at xi    at bestF1
tsnn                   0.0150       0.0125
srp-phat               0.8862       0.8421
                            4               (frames; xi = 0.5)

Tracks (a track and a speaker correspond within 20 deg; CLEAR-MOT, IDF1)
method              MOTA    MOTP   IDF1    IDP    IDR   IDSW     FM  tracks   false     missed
tsnn               0.483    2.77  0.640  0.941  0.485     31    419     141       6    25 of 135
srp-phat          -0.210   4.05  0.312  0.402  0.255    112    871     310      95    61 of 135
                  median identity switches per speaker and clip: 0 1.5
"""


class Parse(unittest.TestCase):
    def test_every_table_of_the_methods_asked_for(self):
        known, unknown, quiet = eval_output.parse(REPORT, {"tsnn", "srp-phat"})
        self.assertEqual(known["tsnn"], [21.60, 0.600, 18.10, 0.661, None, None])
        self.assertEqual(known["srp-phat"][:2], [54.85, 0.240])
        self.assertEqual(unknown["tsnn"], [0.579, 0.647, 0.780, 0.553, 0.5033, 189.0])
        # The tracks table's rows, of the same method names, are not taken for these.
        self.assertEqual(quiet["tsnn"], [0.0150, 0.0125])
        self.assertEqual(quiet["srp-phat"], [0.8862, 0.8421])

    def test_a_method_not_asked_for_or_without_a_row_is_absent(self):
        known, unknown, quiet = eval_output.parse(REPORT, {"tsnn", "gevd-music"})
        for table in (known, unknown, quiet):
            self.assertEqual(set(table), {"tsnn"})


class ParseTracks(unittest.TestCase):
    def test_each_row_and_its_median_in_row_order(self):
        rows = eval_output.parse_tracks(REPORT, {"tsnn", "srp-phat"})
        self.assertEqual(rows["tsnn"], {
            "MOTA": 0.483, "MOTP": 2.77, "IDF1": 0.640, "IDP": 0.941, "IDR": 0.485,
            "IDSW": 31, "FM": 419, "tracks": 141, "false": 6, "missed": 25, "speakers": 135,
            "median": 0.0})
        self.assertEqual(rows["srp-phat"]["MOTA"], -0.210)
        self.assertEqual(rows["srp-phat"]["missed"], 61)
        self.assertEqual(rows["srp-phat"]["median"], 1.5)

    def test_only_the_methods_asked_for(self):
        self.assertEqual(set(eval_output.parse_tracks(REPORT, {"srp-phat", "mlp"})),
                         {"srp-phat"})

    def test_a_report_without_tracks_has_no_rows(self):
        self.assertEqual(eval_output.parse_tracks(REPORT.split("Tracks (")[0], {"tsnn"}), {})

    def test_a_table_without_its_median_line_is_refused(self):
        cut = REPORT.split("                  median identity")[0]
        with self.assertRaisesRegex(ValueError, "2 rows of tracks but no line of median"):
            eval_output.parse_tracks(cut, {"tsnn"})

    def test_a_median_line_that_does_not_match_its_rows_is_refused(self):
        broken = REPORT.replace("clip: 0 1.5", "clip: 0")
        with self.assertRaisesRegex(ValueError, "1 median identity switches for 2 rows"):
            eval_output.parse_tracks(broken, {"tsnn"})


if __name__ == "__main__":
    unittest.main()
