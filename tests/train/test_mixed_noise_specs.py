"""data/specs/*-mixed-noise.toml are copies of train.toml and valid.toml (TOML has no
include) that may differ only in their name and the diffuse-to-fan range: a change to a
split's spec that is not made to its copy fails here."""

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


if __name__ == "__main__":
    unittest.main()
