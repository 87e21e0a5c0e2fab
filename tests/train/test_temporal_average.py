"""scripts/temporal_average.py's averaging, decoding and clip table on hand-computed cases
(the decoding rule is core/doa_coding.hpp's)."""

import sys
import tempfile
import unittest
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))
import temporal_average as ta  # noqa: E402


class CausalAverage(unittest.TestCase):
    def test_means_of_the_last_frames_restart_at_each_clip(self):
        # Two clips, of 4 and 2 frames; one bin carries the frame number.
        rows = np.array([[1.0], [2.0], [3.0], [4.0], [10.0], [20.0]], dtype=np.float32)
        clips = [("a", 0, 4), ("b", 4, 2)]
        got = ta.causal_average(rows, clips, 3)[:, 0]
        # a: 1, (1+2)/2, (1+2+3)/3, (2+3+4)/3; b starts again: 10, (10+20)/2.
        np.testing.assert_allclose(got, [1.0, 1.5, 2.0, 3.0, 10.0, 15.0], rtol=1e-6)

    def test_one_frame_is_the_input(self):
        rows = np.random.default_rng(1).random((7, 360), dtype=np.float32)
        np.testing.assert_array_equal(ta.causal_average(rows, [("a", 0, 7)], 1), rows)

    def test_more_frames_than_the_clip_averages_all_of_it(self):
        rows = np.array([[2.0], [4.0]], dtype=np.float32)
        np.testing.assert_allclose(ta.causal_average(rows, [("a", 0, 2)], 5)[:, 0], [2.0, 3.0])


class Decode(unittest.TestCase):
    def row(self, values):
        row = np.zeros((1, 360), dtype=np.float32)
        for b, v in values.items():
            row[0, b] = v
        return row

    def test_peaks_best_first_and_neighbours_suppressed(self):
        # 100 and 108 are 8 bins apart: 108 is not a peak; 117 is 9 from 108, 17 from 100.
        peaks = ta.decode(self.row({100: 0.9, 108: 0.5, 117: 0.6, 200: 0.7}))[0]
        self.assertEqual(peaks, [(100, 0.8999999761581421), (200, 0.699999988079071),
                                 (117, 0.6000000238418579)])

    def test_the_neighbourhood_wraps_around_the_circle(self):
        # 355 and 3 are 8 bins apart across 0.
        self.assertEqual([b for b, _ in ta.decode(self.row({355: 0.4, 3: 0.8}))[0]], [3])

    def test_equal_values_go_to_the_lowest_bin(self):
        self.assertEqual([b for b, _ in ta.decode(self.row({50: 0.5, 54: 0.5}))[0]], [50])
        # Across 0 the lowest index wins, not the earlier one on the circle.
        self.assertEqual([b for b, _ in ta.decode(self.row({358: 0.5, 2: 0.5}))[0]], [2])
        # Equal scores of distinct peaks: lowest bin first.
        self.assertEqual([b for b, _ in ta.decode(self.row({300: 0.5, 30: 0.5}))[0]], [30, 300])

    def test_threshold_is_strict_and_at_most_ten(self):
        self.assertEqual(ta.decode(self.row({10: 0.3}), threshold=0.3)[0], [])
        twelve = self.row({b * 30: 0.1 + b * 0.01 for b in range(12)})
        peaks = ta.decode(twelve)[0]
        self.assertEqual(len(peaks), 10)
        self.assertEqual([b for b, _ in peaks], [330, 300, 270, 240, 210, 180, 150, 120, 90, 60])

    def test_azimuths_in_the_half_open_circle(self):
        self.assertEqual([ta.azimuth_of_bin(b) for b in (0, 90, 180, 181, 270, 359)],
                         [0.0, 90.0, 180.0, -179.0, -90.0, -1.0])


class BaseFrame(unittest.TestCase):
    def test_a_map_turns_by_the_yaw_between_bins(self):
        row = np.zeros((3, 360), dtype=np.float32)
        row[:, 10] = 1.0
        turned = ta.turn(row, [30.0, 0.5, -15.0])
        # Heard at 10 with the head turned 30 degrees left: at 40 in the base frame.
        self.assertEqual(np.flatnonzero(turned[0]).tolist(), [40])
        self.assertAlmostEqual(float(turned[0, 40]), 1.0, places=6)
        # Half a bin: shared by 10 and 11.
        np.testing.assert_allclose(turned[1, [10, 11]], [0.5, 0.5], rtol=1e-6)
        self.assertAlmostEqual(float(turned[1].sum()), 1.0, places=6)
        # Turned right past 0: 10 - 15 = -5, bin 355.
        self.assertEqual(np.flatnonzero(turned[2]).tolist(), [355])

    def write(self, text):
        path = Path(tempfile.mkdtemp()) / "clip.csv"
        path.write_text(text)
        return path

    def test_yaws_at_the_frame_middles(self):
        # Frame k's middle: (4096 k + 4095.5) / 48000 s; yaw 1 rad a second from 0.
        path = self.write("time_s,HeadYaw,HeadPitch\n0,0,0\n1,1,0\n")
        middles = np.array([4095.5, 8191.5]) / 48000
        np.testing.assert_allclose(ta.read_yaws(path, 2), np.degrees(middles), rtol=1e-9)

    def test_refuses_a_pitch_and_a_gap(self):
        with self.assertRaises(SystemExit) as e:
            ta.read_yaws(self.write("time_s,HeadYaw,HeadPitch\n0,0,0.1\n1,0,0\n"), 2)
        self.assertIn("the head pitches", str(e.exception))
        # Frame 17's middle is at 1.536 s, the first more than 0.5 s after the last state.
        with self.assertRaises(SystemExit) as e:
            ta.read_yaws(self.write("time_s,HeadYaw,HeadPitch\n0,0,0\n1,0,0\n"), 21)
        self.assertIn("no joint state within 0.5 s of frame 17 (1.536 s)", str(e.exception))


class FromPeaks(unittest.TestCase):
    def write(self, name, text):
        folder = Path(tempfile.mkdtemp())
        (folder / name).write_text(text)
        return folder / name

    def test_maps_are_the_envelope_of_bumps_above_the_floor(self):
        clips = [("a", 0, 2)]
        peaks = self.write("p.csv", "clip,frame,azimuth_deg,score\na,0,10,-0.5\n"
                           "a,0,-170,1.5\na,1,20,0.5\n")
        maps, floor = ta.maps_from_peaks(peaks, clips)
        self.assertAlmostEqual(floor, -0.5 - 1e-6, places=9)
        # Frame 0: 2.0 above the floor at 190 (-170), 1e-6 at 10; 8 degrees off a peak
        # is exp(-1) of it.
        self.assertAlmostEqual(float(maps[0, 190]), 2.0 + 1e-6, places=5)
        self.assertAlmostEqual(float(maps[0, 198]), (2.0 + 1e-6) * np.exp(-1.0), places=5)
        self.assertAlmostEqual(float(maps[1, 20]), 1.0 + 1e-6, places=5)
        # Decoded and written back on the method's scale.
        peaks_of_frame = ta.decode(maps)[0]
        self.assertEqual(peaks_of_frame[0][0], 190)
        self.assertAlmostEqual(peaks_of_frame[0][1] + floor, 1.5, places=5)

    def test_names_a_peak_outside_the_truth(self):
        peaks = self.write("p.csv", "clip,frame,azimuth_deg,score\na,2,10,0.5\n")
        with self.assertRaises(SystemExit) as e:
            ta.maps_from_peaks(peaks, [("a", 0, 2)])
        self.assertIn("p.csv:2: clip a frame 2 is not in the truth", str(e.exception))

    def test_clips_of_the_truth(self):
        truth = self.write("f.csv", "clip,frame,n_sources,azimuths_deg\na,0,0,\na,1,0,\n"
                           "b,0,1,10\n")
        self.assertEqual(ta.read_truth_clips(truth), [("a", 0, 2), ("b", 2, 1)])
        # A frame out of order is named by train/'s reader (dataset.read_frames_csv).
        truth = self.write("f.csv", "clip,frame,n_sources,azimuths_deg\na,0,0,\na,2,0,\n")
        with self.assertRaises(SystemExit) as e:
            ta.read_truth_clips(truth)
        self.assertIn("f.csv:3: frame 2 of clip a, expected 1", str(e.exception))


class ClipsTable(unittest.TestCase):
    def write(self, text):
        folder = Path(tempfile.mkdtemp())
        (folder / "clips.csv").write_text(text)
        return folder

    def test_reads_a_table_that_covers_the_frames(self):
        folder = self.write("clip,first_frame,frames\na,0,3\nb,3,2\n")
        self.assertEqual(ta.read_clips(folder, 5), [("a", 0, 3), ("b", 3, 2)])

    def test_names_the_row_of_a_gap_and_a_short_table(self):
        folder = self.write("clip,first_frame,frames\na,0,3\nb,4,2\n")
        with self.assertRaises(SystemExit) as e:
            ta.read_clips(folder, 6)
        self.assertIn("clips.csv:3: clip b starts at frame 4", str(e.exception))
        folder = self.write("clip,first_frame,frames\na,0,3\n")
        with self.assertRaises(SystemExit) as e:
            ta.read_clips(folder, 5)
        self.assertIn("its clips hold 3 frames, the features 5", str(e.exception))

    def test_frame_counts_argument(self):
        self.assertEqual(ta.frame_counts("1,3,5"), [1, 3, 5])
        for bad in ("0,2", "2,2", "x", ""):
            with self.assertRaises(Exception):
                ta.frame_counts(bad)


if __name__ == "__main__":
    unittest.main()
