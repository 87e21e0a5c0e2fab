"""scripts/tracking_report.py's reading of `earshot eval --tracks`: a row it needs that is
missing, or a row without its median identity switches, ends the report with a message
that says which of the two it is."""

import sys
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))
import tracking_report  # noqa: E402
from test_eval_output import REPORT  # noqa: E402


class TrackRow(unittest.TestCase):
    def test_a_row_and_its_median(self):
        row = tracking_report.track_row(REPORT, "srp-phat")
        self.assertEqual((row["IDSW"], row["median"]), (112, 1.5))

    def test_a_method_without_a_row(self):
        with self.assertRaisesRegex(SystemExit, "no tracks row for mlp"):
            tracking_report.track_row(REPORT, "mlp")

    def test_a_row_without_the_median_line(self):
        cut = REPORT.split("                  median identity")[0]
        with self.assertRaisesRegex(SystemExit, "2 rows of tracks but no line of median "
                                                "identity switches under them"):
            tracking_report.track_row(cut, "tsnn")

    def test_a_median_line_that_does_not_match_its_rows(self):
        with self.assertRaisesRegex(SystemExit, "1 median identity switches for 2 rows"):
            tracking_report.track_row(REPORT.replace("clip: 0 1.5", "clip: 0"), "tsnn")


if __name__ == "__main__":
    unittest.main()
