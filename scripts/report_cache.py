"""A report's cached outputs, remade when what they were made from changed: each output has
a stamp beside it (<output>.stamp), a digest of its command and of its input files' contents.
A CSV made with an earlier model is therefore never reused for a newer one, as happened once
to ACCURACY.md's reference-clip section.

Contents, not modification times: rebuilding earshot after a commit that changed no code
must not re-run every baseline (about 75 CPU-minutes for ACCURACY.md). The binary's
`--version` names the git commit it was built from, so that revision (and the build id,
which hashes it) is left out of the binary's digest (Program); anything else that differs
in the binary makes it new. The revision lives in a fixed-size array of its own
(tools/revision.hpp), so a revision of another length ("-dirty", then committed) moves
nothing else: a report made from an uncommitted tree stays cached once it is committed
(before 2026-12-25 it did not)."""

import hashlib
import os
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "train"))
from earshot_train import model_file  # noqa: E402  (the models' detection thresholds)

# The shipped model of each network (models/).
MODEL_FILES = {"tsnn": "tsnn-gccfb.eshm", "cnn": "cnn-gccfb.eshm", "mlp": "mlp-gcc.eshm"}
DEFAULT_DETECTION_THRESHOLD = model_file.DEFAULT_DETECTION_THRESHOLD


def detection_threshold(network):
    """The shipped model's own detection threshold (what earshotd uses for it); a damaged
    model ends the report with a message naming the file."""
    try:
        return model_file.detection_threshold(ROOT / "models" / MODEL_FILES[network])
    except ValueError as e:
        sys.exit(f"{pathlib.Path(sys.argv[0]).stem}: {e}")


def average_frames(network):
    """The frames the shipped model's threshold was chosen for, averaged (what earshotd
    averages for it by default); a damaged model ends the report naming the file."""
    try:
        return model_file.average_frames(ROOT / "models" / MODEL_FILES[network])
    except ValueError as e:
        sys.exit(f"{pathlib.Path(sys.argv[0]).stem}: {e}")


class Program(str):
    """An executable input (a path): its digest leaves out the revision its `--version`
    prints ("earshot 0.1.0 (git a67fe46cc74b)"), which every commit changes."""


def localize_inputs(earshot, method, audio):
    """What an `earshot localize` output depends on: the binary, the audio and, for a
    network (a -float suffix names the same model), its shipped model."""
    network = method[:-len("-float")] if method.endswith("-float") else method
    inputs = [Program(earshot), *audio]
    if network in MODEL_FILES:
        inputs.append(ROOT / "models" / MODEL_FILES[network])
    return inputs


_digests = {}  # (path, size, mtime, program) -> digest: a report asks for the same audio often


def revision(program):
    """The git revision `program --version` names, or None when it names none."""
    try:
        out = subprocess.run([program, "--version"], capture_output=True, text=True,
                             check=True, timeout=60).stdout
    except (OSError, subprocess.SubprocessError) as e:
        sys.exit(f"{pathlib.Path(sys.argv[0]).stem}: cannot run {program} --version: {e}")
    found = re.search(r"\(git ([^)\s]+)\)", out)
    return found.group(1) if found else None


# An ELF GNU build-id note (little-endian): name size 4, descriptor size, type 3
# (NT_GNU_BUILD_ID), "GNU\0", then the descriptor, a hash of the whole binary, revision included.
BUILD_ID_NOTE = re.compile(rb"\x04\0\0\0([\x01-\x40])\0\0\0\x03\0\0\0GNU\0", re.DOTALL)


def without_revision(data, rev):
    """A program's bytes with its revision string and its build id (which hashes that
    string) zeroed, so two builds of one source tree at two commits compare equal."""
    data = bytearray(data.replace(rev.encode(), b"\0" * len(rev)))
    note = BUILD_ID_NOTE.search(data, 0, 65536)  # the notes come first, after the headers
    if note:
        data[note.end():note.end() + note.group(1)[0]] = bytes(note.group(1)[0])
    return bytes(data)


def file_digest(path, program=False):
    """SHA-256 of the file's contents; of a program's, without its revision (and build id)."""
    s = os.stat(path)
    key = (path, s.st_size, s.st_mtime_ns, program)
    if key not in _digests:
        data = pathlib.Path(path).read_bytes()
        rev = revision(path) if program else None
        if rev:
            data = without_revision(data, rev)
        _digests[key] = hashlib.sha256(data).hexdigest()
    return _digests[key]


def stamp(command, files):
    """A digest of the command and of each file's absolute path and contents."""
    h = hashlib.sha256()
    for part in command:
        h.update(str(part).encode() + b"\0")
    named = sorted((os.path.abspath(f), isinstance(f, Program)) for f in files)
    for path, program in named:
        h.update(f"{path}\0{file_digest(path, program)}\0".encode())
    return h.hexdigest()


def fresh(out, command, files):
    """True when out exists and was made by this command from these files as they are."""
    out = pathlib.Path(out)
    stamp_file = out.with_name(out.name + ".stamp")
    return out.exists() and stamp_file.exists() and stamp_file.read_text() == stamp(command, files)


def record(out, command, files):
    """Writes out's stamp, after out itself was written whole."""
    out = pathlib.Path(out)
    stamp_file = out.with_name(out.name + ".stamp")
    tmp = stamp_file.with_name(stamp_file.name + ".partial")
    tmp.write_text(stamp(command, files))
    os.replace(tmp, stamp_file)
