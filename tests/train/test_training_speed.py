"""What makes training fast, checked for what it does, not for how fast it is (speed is
measured by `train.py --benchmark`, docs/TRAINING.md): the allocator's environment, the
re-execution onto it, and the benchmark's output format."""

import os
import pathlib
import re
import subprocess
import sys
import unittest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "train"))
from earshot_train import allocator  # noqa: E402


class Allocator(unittest.TestCase):
    def test_environments_add_and_undo_exactly_their_own_settings(self):
        base = {"LD_PRELOAD": "/opt/other.so", "GLIBC_TUNABLES": "glibc.foo=1", "HOME": "/h"}
        thp = allocator.environment_for("thp", base)
        self.assertEqual(thp["GLIBC_TUNABLES"], "glibc.foo=1:glibc.malloc.hugetlb=1")
        self.assertEqual(thp[allocator.VARIABLE], "thp")
        back = allocator.environment_for("system", thp)
        self.assertEqual(back["GLIBC_TUNABLES"], "glibc.foo=1")
        self.assertEqual(back["LD_PRELOAD"], "/opt/other.so")
        self.assertEqual(back["HOME"], "/h")
        if allocator.jemalloc_library():
            je = allocator.environment_for("jemalloc", base)
            self.assertTrue(je["LD_PRELOAD"].startswith(allocator.jemalloc_library()))
            self.assertTrue(je["LD_PRELOAD"].endswith("/opt/other.so"))
            self.assertEqual(je["MALLOC_CONF"], allocator.JEMALLOC_CONF)
            plain = allocator.environment_for("system", je)
            self.assertNotIn("MALLOC_CONF", plain)
            self.assertEqual(plain["LD_PRELOAD"], "/opt/other.so")

    def test_train_py_reexecutes_itself_onto_the_fast_allocator_once(self):
        env = {k: v for k, v in os.environ.items() if k != allocator.VARIABLE}
        result = subprocess.run(
            ["/usr/bin/python3", str(ROOT / "train/train.py"), "--benchmark", "mlp",
             "--batch", "8", "--benchmark-seconds", "0", "--precision", "fp32"],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=300)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn(f"allocator {allocator.best_choice()}", result.stderr)
        # The last line is the figure, as the tooling reads it.
        last = result.stdout.strip().splitlines()[-1]
        self.assertRegex(last, r"^\d+(\.\d+)? frames/s$")
        self.assertGreater(float(re.match(r"[\d.]+", last).group()), 0)


if __name__ == "__main__":
    unittest.main()
