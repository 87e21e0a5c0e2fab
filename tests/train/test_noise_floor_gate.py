"""scripts/noise_floor_gate.py's floor and levels against hand-computed cases (the whole
script, with `earshot eval`, runs in smoke_training.sh)."""

import math
import subprocess
import sys
import tempfile
import unittest
import wave
from pathlib import Path

import numpy as np

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"
sys.path.insert(0, str(SCRIPTS))
import noise_floor_gate  # noqa: E402


def write_wav(path, samples, rate=48000, width=2):
    """samples: [frames, channels] of int16 values."""
    with wave.open(str(path), "wb") as w:
        w.setnchannels(samples.shape[1])
        w.setsampwidth(width)
        w.setframerate(rate)
        if width == 2:
            w.writeframes(samples.astype("<i2").tobytes())
        else:
            w.writeframes(b"\0" * width * samples.size)


class OpenFrames(unittest.TestCase):
    def test_a_frame_passes_only_above_the_floor_of_its_window(self):
        levels = [-40.0, -40.0, -30.0, -41.0, -35.0]
        # Floors over the last two frames: -40, -40, -40, -41, -41; margin 3 dB.
        self.assertEqual(noise_floor_gate.open_frames(levels, 2, 3.0),
                         [False, False, True, False, True])
        # A one-frame window is the frame itself: only margin 0 passes it.
        self.assertEqual(noise_floor_gate.open_frames(levels, 1, 0.5), [False] * 5)
        self.assertEqual(noise_floor_gate.open_frames(levels, 1, 0.0), [True] * 5)

    def test_digital_silence_never_passes_and_the_sound_after_it_does(self):
        levels = [-math.inf, -math.inf, -60.0, -60.0]
        # Within a window of silence the floor is -inf: any sound passes.
        self.assertEqual(noise_floor_gate.open_frames(levels, 3, 200.0),
                         [False, False, True, True])
        self.assertEqual(noise_floor_gate.open_frames(levels, 2, 200.0),
                         [False, False, True, False])
        self.assertEqual(noise_floor_gate.open_frames(levels, 3, 0.0),
                         [False, False, True, True])


class NoiseOnlyDetections(unittest.TestCase):
    def test_frames_of_noise_only_clips_with_a_score_at_the_threshold_or_above(self):
        # (clip, frame, azimuth, score): two peaks in frame 0 of "n" count once; an empty
        # score is a frame without a peak; clip "s" has a speaker and is not counted.
        rows = [["n", "0", "10", "0.40"], ["n", "0", "50", "0.30"], ["n", "1", "", ""],
                ["n", "2", "90", "0.325"], ["n", "3", "90", "0.32"], ["s", "0", "0", "0.9"]]
        self.assertEqual(noise_floor_gate.noise_only_detections(rows, {"n"}, 0.5), 0)
        self.assertEqual(noise_floor_gate.noise_only_detections(rows, {"n"}, 0.325), 2)
        self.assertEqual(noise_floor_gate.noise_only_detections(rows, {"n"}, 0.3), 3)
        self.assertEqual(noise_floor_gate.noise_only_detections(rows, {"n", "s"}, 0.5), 1)


class FrameLevels(unittest.TestCase):
    def test_levels_of_two_overlapping_frames(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "two.wav"
            # 12288 samples, 2 channels: 0.25 of full scale for 4096 samples, then 0.5.
            x = np.full((12288, 2), 16384, dtype=np.int64)
            x[:4096] = 8192
            write_wav(path, x)
            levels = noise_floor_gate.frame_levels_db(path)
        # Frame 0 [0, 8192): half at 0.25^2, half at 0.5^2; frame 1 [4096, 12288): all 0.5^2.
        self.assertEqual(len(levels), 2)
        self.assertAlmostEqual(levels[0], 10 * math.log10((0.0625 + 0.25) / 2), places=9)
        self.assertAlmostEqual(levels[1], 10 * math.log10(0.25), places=9)

    def test_digital_silence_is_minus_infinity_and_a_short_clip_has_no_frame(self):
        with tempfile.TemporaryDirectory() as tmp:
            silent, short = Path(tmp) / "silent.wav", Path(tmp) / "short.wav"
            write_wav(silent, np.zeros((8192, 4), dtype=np.int64))
            write_wav(short, np.ones((8191, 4), dtype=np.int64))
            self.assertEqual(list(noise_floor_gate.frame_levels_db(silent)), [-math.inf])
            self.assertEqual(len(noise_floor_gate.frame_levels_db(short)), 0)

    def test_other_formats_are_refused_naming_the_file(self):
        with tempfile.TemporaryDirectory() as tmp:
            wide, slow = Path(tmp) / "wide.wav", Path(tmp) / "slow.wav"
            write_wav(wide, np.zeros((8192, 1), dtype=np.int64), width=3)
            write_wav(slow, np.zeros((8192, 1), dtype=np.int64), rate=44100)
            text = Path(tmp) / "text.wav"
            text.write_text("not audio")
            for path, expected in ((wide, "expected 16-bit PCM WAV, got 24-bit"),
                                   (slow, "expected 48 kHz, got 44100 Hz"),
                                   (text, "not a WAV file this script reads")):
                with self.assertRaises(SystemExit) as caught:
                    noise_floor_gate.frame_levels_db(path)
                self.assertIn(str(path), str(caught.exception))
                self.assertIn(expected, str(caught.exception))


class CommandLine(unittest.TestCase):
    def test_a_missing_set_and_bad_lists_are_refused(self):
        script = str(SCRIPTS / "noise_floor_gate.py")
        with tempfile.TemporaryDirectory() as tmp:
            missing = subprocess.run([sys.executable, script, "--set", tmp, "x.csv"],
                                     capture_output=True, text=True)
            self.assertNotEqual(missing.returncode, 0)
            self.assertIn(f"{tmp}/clips.csv: no such file", missing.stderr)
            bad = subprocess.run([sys.executable, script, "--set", tmp, "--margins", "1,a",
                                  "x.csv"], capture_output=True, text=True)
            self.assertNotEqual(bad.returncode, 0)
            self.assertIn("expected comma-separated numbers, got '1,a'", bad.stderr)


if __name__ == "__main__":
    unittest.main()
