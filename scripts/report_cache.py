"""A report's cached outputs, remade when what they were made from changed: each output has
a stamp beside it (<output>.stamp) naming its inputs (the command, and every input file's
size and modification time). A CSV made with an earlier model is therefore never reused
for a newer one, as happened once to ACCURACY.md's reference-clip section."""

import hashlib
import os
import pathlib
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


def localize_inputs(earshot, method, audio):
    """What an `earshot localize` output depends on: the binary, the audio and, for a
    network (a -float suffix names the same model), its shipped model."""
    network = method[:-len("-float")] if method.endswith("-float") else method
    inputs = [earshot, *audio]
    if network in MODEL_FILES:
        inputs.append(ROOT / "models" / MODEL_FILES[network])
    return inputs


def stamp(command, files):
    """A digest of the command and of each file's path, size and modification time."""
    h = hashlib.sha256()
    for part in command:
        h.update(str(part).encode() + b"\0")
    for f in sorted(str(p) for p in files):
        s = os.stat(f)
        h.update(f"{f}\0{s.st_size}\0{s.st_mtime_ns}\0".encode())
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
