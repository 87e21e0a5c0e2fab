"""scripts/report_cache.py's stamps: made from contents (a touched file is not new, a file
with one byte changed is), from absolute paths (a relative and an absolute name of one file
agree), and blind to the revision a program's --version prints and to the build id that
hashes it, but to nothing else of the program."""

import os
import stat
import struct
import sys
import tempfile
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))
import report_cache  # noqa: E402


class ReportCache(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.root = Path(self.dir.name)
        self.new_report()

    @staticmethod
    def new_report():
        """Forget the digests one report process keeps (a file rewritten within the
        filesystem's timestamp granularity may keep its size and time)."""
        report_cache._digests.clear()

    def tearDown(self):
        self.dir.cleanup()

    def program(self, name, revision, extra=""):
        """A stand-in for earshot: a script printing `--version` as tools/version.hpp.in
        does, whose own text holds the revision (as the binary's .rodata does)."""
        path = self.root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(f'#!/bin/sh\n{extra}echo "earshot 0.1.0 (git {revision})"\n')
        path.chmod(path.stat().st_mode | stat.S_IXUSR)
        return report_cache.Program(path)

    def file(self, name, content):
        path = self.root / name
        path.write_bytes(content)
        return path

    def test_a_programs_revision_is_left_out(self):
        a = self.program("a/earshot", "a67fe46cc74b")
        b = self.program("b/earshot", "854e8e6d5908")
        c = self.program("c/earshot", "854e8e6d5908", extra=": another build\n")
        digest = report_cache.file_digest
        self.assertEqual(digest(str(a), program=True), digest(str(b), program=True))
        self.assertNotEqual(digest(str(b), program=True), digest(str(c), program=True))
        # The same file as a plain input: its revision counts.
        self.assertNotEqual(digest(str(a)), digest(str(b)))

    def test_the_build_id_that_hashes_the_revision_is_left_out(self):
        def elf(build_id, rev, tail=b""):
            note = struct.pack("<III", 4, 20, 3)  # name size, descriptor size, NT_GNU_BUILD_ID
            return b"\x7fELF" + bytes(60) + note + b"GNU\0" + build_id + b"code" + rev + tail
        a = elf(bytes(range(20)), b"a67fe46cc74b")
        b = elf(bytes(range(100, 120)), b"854e8e6d5908")
        self.assertEqual(report_cache.without_revision(a, "a67fe46cc74b"),
                         report_cache.without_revision(b, "854e8e6d5908"))
        c = elf(bytes(range(100, 120)), b"854e8e6d5908", tail=b"!")
        self.assertNotEqual(report_cache.without_revision(a, "a67fe46cc74b"),
                            report_cache.without_revision(c, "854e8e6d5908"))

    def test_stamps_follow_contents_not_times(self):
        audio = self.file("clip.wav", b"RIFF0123")
        model = self.file("m.eshm", b"weights")
        command = ["earshot", "localize", "--method", "tsnn"]
        before = report_cache.stamp(command, [audio, model])
        os.utime(audio, ns=(1, 1))  # touched: same bytes, another time
        self.new_report()
        self.assertEqual(report_cache.stamp(command, [audio, model]), before)
        model.write_bytes(b"weightz")  # one byte changed, same size
        self.new_report()
        self.assertNotEqual(report_cache.stamp(command, [audio, model]), before)
        self.assertNotEqual(report_cache.stamp(command + ["--track"], [audio]),
                            report_cache.stamp(command, [audio]))

    def test_relative_and_absolute_names_agree(self):
        audio = self.file("clip.wav", b"RIFF0123")
        cwd = os.getcwd()
        try:
            os.chdir(self.root)
            relative = report_cache.stamp(["x"], ["clip.wav"])
        finally:
            os.chdir(cwd)
        self.assertEqual(relative, report_cache.stamp(["x"], [audio]))

    def test_fresh_after_record_until_an_input_changes(self):
        earshot = self.program("earshot", "a67fe46cc74b")
        audio = self.file("clip.wav", b"RIFF0123")
        out = self.file("tsnn.csv", b"frame,azimuth\n")
        inputs = report_cache.localize_inputs(str(earshot), "cnn-float", [audio])
        self.assertIsInstance(inputs[0], report_cache.Program)
        self.assertEqual(Path(inputs[-1]).name, "cnn-gccfb.eshm")  # -float: the same model
        inputs = inputs[:-1]  # the shipped model is not this test's to change
        self.assertFalse(report_cache.fresh(out, ["localize"], inputs))  # no stamp yet
        report_cache.record(out, ["localize"], inputs)
        self.assertTrue(report_cache.fresh(out, ["localize"], inputs))
        # Rebuilt at another commit, nothing else changed: still fresh.
        self.program("earshot", "854e8e6d5908")
        self.new_report()
        self.assertTrue(report_cache.fresh(out, ["localize"], inputs))
        audio.write_bytes(b"RIFF9999")
        self.new_report()
        self.assertFalse(report_cache.fresh(out, ["localize"], inputs))
        self.assertFalse((self.root / "tsnn.csv.stamp.partial").exists())


if __name__ == "__main__":
    unittest.main()
