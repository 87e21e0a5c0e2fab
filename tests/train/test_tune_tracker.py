"""scripts/tune_tracker.py end to end on a two-clip split made of the reference clips (one
speaker, noise only): its shipped row scores what `earshot localize --track` publishes
(scored the same way, every track counted: the other path through the product), the
noise-only clip has no phantom frame, every setting tried gets its row, and a test split or a
bad setting is refused. Needs the host build: $EARSHOT and $EARSHOTD name the binaries."""

import csv
import os
import shutil
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import choose_threshold  # noqa: E402
import eval_output  # noqa: E402

EARSHOT = os.environ.get("EARSHOT", str(ROOT / "build/host/tools/earshot"))
EARSHOTD = os.environ.get("EARSHOTD", str(ROOT / "build/host/daemon/earshotd"))
SCRIPT = ROOT / "scripts/tune_tracker.py"
DATA = ROOT / "tests/data"


def make_split(folder):
    """out/sim-like split: audio/, clips.csv, frames.csv with speaker ids."""
    (folder / "audio").mkdir(parents=True)
    for clip in ("ref_one_speaker", "ref_noise_only"):
        shutil.copy(DATA / f"{clip}.wav", folder / "audio" / f"{clip}.wav")
    with open(folder / "clips.csv", "w", newline="") as f:
        f.write("clip,n_sources,kind\nref_one_speaker,1,speech\nref_noise_only,0,noise\n")
    with open(DATA / "gt_frames.csv", newline="") as f, \
            open(folder / "frames.csv", "w", newline="") as g:
        writer = csv.writer(g, lineterminator="\n")
        writer.writerow(["clip", "frame", "n_sources", "azimuths_deg", "speaker_ids"])
        for r in csv.DictReader(f):
            if r["clip"] in ("ref_one_speaker", "ref_noise_only"):
                ids = "0" if int(r["n_sources"]) == 1 else ""
                writer.writerow([r["clip"], r["frame"], r["n_sources"], r["azimuths_deg"], ids])


def run_script(*args):
    return subprocess.run([sys.executable, str(SCRIPT), "--earshot", EARSHOT, "--earshotd",
                           EARSHOTD, *map(str, args)], capture_output=True, text=True)


class TuneTracker(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.work = Path(tempfile.mkdtemp())
        cls.split = cls.work / "valid"
        make_split(cls.split)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.work)

    def localize_f1(self):
        """F1 of every track `earshot localize --track` publishes on the split."""
        tracks, scored = self.work / "tracks.csv", self.work / "localize.csv"
        subprocess.run([EARSHOT, "localize", "--method", "tsnn", "--track", "--out", tracks,
                        *sorted((self.split / "audio").glob("*.wav"))], check=True,
                       capture_output=True)
        choose_threshold.every_track_counts(tracks, scored, set())  # every score set to 1
        text = subprocess.run([EARSHOT, "eval", "--gt", self.split / "frames.csv", scored],
                              check=True, capture_output=True, text=True).stdout
        return eval_output.parse(text, {"localize"})[1]["localize"][1]

    def test_the_shipped_row_is_what_localize_publishes(self):
        out = self.work / "table.md"
        result = run_script("--set", self.split, "--confirm", "3/4,2/3", "--out", out)
        self.assertEqual(result.returncode, 0, result.stderr)
        rows = [line for line in out.read_text().splitlines() if line.startswith("| 3/4")
                or line.startswith("| 2/3")]
        self.assertEqual(len(rows), 2, out.read_text())
        shipped = [r for r in rows if "(shipped)" in r]
        self.assertEqual(len(shipped), 1, rows)
        cells = [c.strip() for c in shipped[0].split("|")[1:-1]]
        f1 = float(cells[4].split()[0])
        self.assertGreater(f1, 0.5)  # the reference clip's speaker is found
        self.assertAlmostEqual(f1, self.localize_f1(), places=3)
        self.assertEqual(cells[9], "0")  # no track in the noise-only clip
        self.assertEqual(result.stdout, out.read_text())

    def test_a_test_split_is_refused(self):
        test = self.work / "test"
        if not test.exists():
            shutil.copytree(self.split, test)
        result = run_script("--set", test)
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("refusing to tune on a test split", result.stderr)

    def test_bad_settings_are_refused_naming_them(self):
        for option, value, message in (("--confirm", "4/3", "'4/3': expected 1 <= HITS"),
                                       ("--confirm", "3", "'3': expected HITS/FRAMES"),
                                       ("--sigma", "0,2", "'0,2': expected positive numbers"),
                                       ("--jobs", "0", "'0': expected a whole number of at least 1")):
            result = run_script("--set", self.split, option, value)
            self.assertNotEqual(result.returncode, 0)
            self.assertIn(message, result.stderr)


if __name__ == "__main__":
    unittest.main()
