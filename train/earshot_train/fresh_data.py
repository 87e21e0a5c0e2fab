"""Training data made afresh for every epoch: `earshot sim` on the train spec with the
epoch's own seed, then `earshot features` (dataset.prepare), in a scratch folder that the
next epoch replaces.

A fixed split is memorised: the shipped TSNN-GCCFB placed 0.743 of the sources of its own
training clips within 5 deg, 0.627 of new clips of the same spec (same voices and texts,
another seed) and 0.605 of the test split's (docs/TRAINING.md). New clips every epoch
leave nothing to memorise but the voices. Each epoch's data is a function of the spec, the
seed and the clip count, so a run resumed in another session regenerates it bit for bit.
"""

import hashlib
import pathlib
import shutil
import subprocess

from . import dataset


class FreshData:
    """data_for(step) -> (features, targets) of the clips seeded first_seed + step."""

    def __init__(self, spec, clips, first_seed, scratch, earshot, array, kind, jobs):
        self.spec = pathlib.Path(spec)
        if not self.spec.is_file():
            raise dataset.DataError(f"{self.spec}: no such data-set spec")
        self.clips, self.first_seed = clips, first_seed
        self.scratch = pathlib.Path(scratch)
        self.earshot, self.array, self.kind, self.jobs = earshot, array, kind, jobs

    def fingerprint(self):
        """What a checkpoint records of its train data: the spec's text, the seeds and the
        size (the speech recordings the spec names are not hashed)."""
        digest = hashlib.sha256(self.spec.read_bytes()).hexdigest()[:16]
        return f"spec {digest}, seeds {self.first_seed}+, {self.clips} clips"

    def describe(self):
        return f"{self.spec} (seeds {self.first_seed}+, {self.clips} clips an epoch)"

    def seed_of(self, step):
        return self.first_seed + step

    def data_for(self, step):
        self.remove()
        sim_dir, features_dir = self.scratch / "sim", self.scratch / "features"
        command = [self.earshot, "sim", "--spec", str(self.spec), "--out", str(sim_dir),
                   "--seed", str(self.seed_of(step)), "--clips", str(self.clips),
                   "--jobs", str(self.jobs)]
        # The simulator's progress bar and summary go to the terminal as they come.
        if subprocess.run(command).returncode != 0:
            raise dataset.DataError(f"`{' '.join(command)}` failed (see its message above)")
        dataset.prepare(sim_dir, features_dir, self.earshot, self.array, self.jobs,
                        kinds=(self.kind,))
        # The gathered array is all training reads: the audio and the per-clip feature
        # files (as large again) go now.
        shutil.rmtree(sim_dir / "audio")
        shutil.rmtree(features_dir / "clips")
        features, targets, _ = dataset.load(features_dir, self.kind)
        return features, targets

    def remove(self):
        if self.scratch.exists():
            shutil.rmtree(self.scratch)
