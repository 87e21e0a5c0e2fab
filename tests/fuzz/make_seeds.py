"""Writes the fuzzers' seed corpus (tests/fuzz/corpus/<target>/): one small valid input per
parser, and a few near misses, so that libFuzzer starts from the formats rather than from
nothing. The committed seeds are this script's output; rerun it after a format changes.

    /usr/bin/python3 tests/fuzz/make_seeds.py
"""

import shutil
import struct
import wave
import zlib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests/fuzz/corpus"


def u32(v):
    return struct.pack("<I", v)


def model_bytes(metadata, tensors):
    """docs/MODEL_FORMAT.md, version 1 (float32 tensors)."""
    b = bytearray(b"EARSHOTM" + u32(1) + u32(0) + bytes(8))
    b += u32(len(metadata)) + metadata.encode()
    b += u32(len(tensors))
    for name, shape, values in tensors:
        b += u32(len(name)) + name.encode() + u32(1) + u32(len(shape))
        for d in shape:
            b += u32(d)
        b += np.asarray(values, dtype="<f4").tobytes()
    b[16:20] = u32(len(b) + 4)
    return bytes(b + u32(zlib.crc32(bytes(b))))


PEPPER_METADATA = (
    'architecture = "mlp-gcc"\n[features]\nkind = "gcc"\nsample_rate_hz = 48000\n'
    "window = 8192\nhop = 4096\nmax_delay = 25\nmel_bands = 40\nmel_min_hz = 100.0\n"
    'mel_max_hz = 8000.0\n[array]\nname = "pepper"\npositions = [[-0.0267, 0.0343, 0.0], '
    "[-0.0267, -0.0343, 0.0], [0.0313, 0.0343, 0.0], [0.0313, -0.0343, 0.0]]\n")


def write(target, name, data):
    folder = CORPUS / target
    folder.mkdir(parents=True, exist_ok=True)
    (folder / name).write_bytes(data)


def wav16(path_frames, channels=4, rate=48000):
    samples = (np.sin(np.arange(path_frames * channels) * 0.01) * 8000).astype("<i2")
    import io
    out = io.BytesIO()
    with wave.open(out, "wb") as w:
        w.setnchannels(channels)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(samples.tobytes())
    return out.getvalue()


def npy(array):
    import io
    out = io.BytesIO()
    np.save(out, array)
    return out.getvalue()


def main():
    if CORPUS.exists():
        shutil.rmtree(CORPUS)
    model = model_bytes(PEPPER_METADATA, [("fc1.weight", [2, 3], [0.1, -0.2, 0.3, 0.4, 0.5, -0.6]),
                                          ("fc1.bias", [2], [0.0, 1.0])])
    write("model_file", "tiny-mlp.eshm", model)
    write("model_file", "bad-crc.eshm", model[:-1] + bytes([model[-1] ^ 0xFF]))
    write("npy_file", "float32-2x3.npy", npy(np.arange(6, dtype="<f4").reshape(2, 3)))
    write("npy_file", "float32-scalar.npy", npy(np.float32(1.5)))
    write("geometry_file", "pepper.toml", (ROOT / "data/arrays/pepper.toml").read_bytes())
    write("evaluation_files", "truth.csv",
          b"clip,frame,n_sources,azimuths_deg\na,0,1,10\na,1,2,10;-170\nb,0,0,\n")
    write("evaluation_files", "predictions.csv",
          b"clip,frame,azimuth_deg,score\na,0,12.0,0.9\na,1,-168.5,0.4\na,1,9.0,0.8\n")
    write("evaluation_files", "truth-with-ids.csv",
          b"clip,frame,n_sources,azimuths_deg,speaker_ids\na,0,1,10,0\na,1,2,10;-170,0;1\nb,0,0,,\n")
    write("evaluation_files", "tracks.csv",
          b"clip,frame,azimuth_deg,score,track_id\na,0,12.0,0.9,1\na,1,-168.5,0.4,2\na,1,9.0,0.8,1\n")
    write("evaluation_files", "joints.csv",
          b"time_s,HeadYaw,HeadPitch\n0.00,0.100000,0\n0.01,0.110000,0\n0.02,0.120000,-0.05\n")
    write("audio_file", "pcm16-4ch-9000.wav", wav16(9000))
    write("audio_file", "pcm16-4ch-100.wav", wav16(100))
    write("audio_file", "pcm16-2ch-100.wav", wav16(100, channels=2))
    write("config", "earshotd.toml", (ROOT / "systemd/earshotd.toml").read_bytes())
    write("config", "srp-phat.toml", b'[localization]\nmethod = "srp-phat"\nthreshold = 0.7\n')
    write("dataset_spec", "test.toml", (ROOT / "data/specs/test.toml").read_bytes())
    for target in sorted(p.name for p in CORPUS.iterdir()):
        files = list((CORPUS / target).iterdir())
        print(f"{target}: {len(files)} seeds, {sum(f.stat().st_size for f in files)} bytes")


if __name__ == "__main__":
    main()
