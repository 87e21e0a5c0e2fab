"""data/specs/*-mixed-noise.toml are copies of train.toml and valid.toml (TOML has no
include) that may differ only in their name and the diffuse-to-fan range, and the moving
sets (moving.toml, valid-moving.toml) copies of test.toml and valid.toml with a [motion]
table, the same in both, and their own name, seed and clip count: a change to a split's spec
that is not made to its copy fails here."""

import tomllib
import unittest
from pathlib import Path

SPECS = Path(__file__).resolve().parents[2] / "data" / "specs"


def load(name):
    with open(SPECS / name, "rb") as f:
        return tomllib.load(f)


class MixedNoiseSpecs(unittest.TestCase):
    def test_each_differs_from_its_split_only_in_name_and_noise_mix(self):
        for split in ("train", "valid"):
            base, mixed = load(f"{split}.toml"), load(f"{split}-mixed-noise.toml")
            self.assertEqual(mixed["dataset"].pop("name"), f"{split}-mixed-noise")
            self.assertEqual(mixed["noise"].pop("diffuse_to_fan_db"), [-10.0, 30.0])
            self.assertEqual(base["noise"].pop("diffuse_to_fan_db"), [-10.0, 0.0])
            base["dataset"].pop("name")
            self.assertEqual(mixed, base, split)


class MovingSpecs(unittest.TestCase):
    def test_each_is_its_split_with_the_same_motion(self):
        motions = []
        for split, moving, name, seed in (("test", "moving", "moving", 8),
                                          ("valid", "valid-moving", "valid-moving", 9)):
            base, walks = load(f"{split}.toml"), load(f"{moving}.toml")
            motions.append(walks.pop("motion"))
            self.assertEqual(walks["dataset"].pop("name"), name)
            self.assertEqual(walks["dataset"].pop("seed"), seed)
            self.assertEqual(walks["dataset"].pop("clips"), 120)
            for key in ("name", "seed", "clips"):
                base["dataset"].pop(key)
            self.assertEqual(walks, base, moving)
        self.assertEqual(motions[0], motions[1])


if __name__ == "__main__":
    unittest.main()
