"""Writing earshot model files, and reading their metadata back (format: docs/MODEL_FORMAT.md;
the C++ reader: io/model_file.cpp).

Layout, little-endian:
    magic "EARSHOTM" | u32 format version | u32 flags (0) | u64 file size in bytes
    u32 metadata length | metadata (UTF-8 TOML)
    u32 tensor count | per tensor: u32 name length, name (UTF-8), u32 type (1 = float32),
                                   u32 rank, u32 dims[rank], data (row-major)
    u32 CRC-32 (IEEE 802.3, as zlib.crc32) of every byte before it
"""

import os
import struct
import tomllib
import zlib

import numpy as np

MAGIC = b"EARSHOTM"
FORMAT_VERSION = 1
TYPE_FLOAT32 = 1
TYPE_INT8 = 2  # quantized weights (earshot quantize, format version 2)

# docs/DESIGN.md's feature settings: the C++ reader refuses a model whose settings differ from
# the ones it computes.
FEATURES = {"sample_rate_hz": 48000, "window": 8192, "hop": 4096, "max_delay": 25,
            "mel_bands": 40, "mel_min_hz": 100.0, "mel_max_hz": 8000.0}


def _toml_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value)} to TOML")


def metadata_toml(architecture, feature_kind, array_name, positions, training):
    lines = [f"architecture = {_toml_value(architecture)}", "",
             "[features]", f"kind = {_toml_value(feature_kind)}"]
    lines += [f"{k} = {_toml_value(v)}" for k, v in FEATURES.items()]
    lines += ["", "[array]", f"name = {_toml_value(array_name)}",
              f"positions = {_toml_value([list(map(float, p)) for p in positions])}",
              "", "[output]", "bins = 360", "sigma_deg = 8.0", "", "[training]"]
    lines += [f"{k} = {_toml_value(v)}" for k, v in training.items()]
    return "\n".join(lines) + "\n"


def write(path, metadata, tensors):
    """tensors: list of (name, float32 array). Written whole to a temporary file, then renamed."""
    body = bytearray()
    meta = metadata.encode("utf-8")
    body += struct.pack("<I", len(meta)) + meta
    body += struct.pack("<I", len(tensors))
    for name, array in tensors:
        array = np.ascontiguousarray(array, dtype="<f4")
        encoded = name.encode("utf-8")
        body += struct.pack("<I", len(encoded)) + encoded
        body += struct.pack("<II", TYPE_FLOAT32, array.ndim)
        body += struct.pack(f"<{array.ndim}I", *array.shape)
        body += array.tobytes()
    size = len(MAGIC) + 4 + 4 + 8 + len(body) + 4
    data = MAGIC + struct.pack("<IIQ", FORMAT_VERSION, 0, size) + bytes(body)
    data += struct.pack("<I", zlib.crc32(data) & 0xFFFFFFFF)
    assert len(data) == size
    tmp = str(path) + ".partial"
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


# earshotd's threshold for a model without [detection] (core/doa_coding.hpp).
DEFAULT_DETECTION_THRESHOLD = 0.5


def _checked_contents(path):
    """The bytes of a model file of version 1 or 2 and the offset of its metadata length,
    after the checks the C++ reader makes of the whole file: magic, version, size and
    CRC-32. ValueError naming the file otherwise."""
    with open(path, "rb") as f:
        data = f.read()
    header = len(MAGIC) + 4 + 4 + 8
    if len(data) < header + 4 + 4 or data[:len(MAGIC)] != MAGIC:
        raise ValueError(f"{path}: not an earshot model file")
    version, _, size = struct.unpack_from("<IIQ", data, len(MAGIC))
    if version not in (1, 2):
        raise ValueError(f"{path}: model format version {version}, expected 1 or 2")
    if size != len(data):
        raise ValueError(f"{path}: the header says {size} bytes, the file has {len(data)}")
    if struct.unpack_from("<I", data, size - 4)[0] != zlib.crc32(data[:size - 4]) & 0xFFFFFFFF:
        raise ValueError(f"{path}: corrupt model file: checksum mismatch")
    (length,) = struct.unpack_from("<I", data, header)
    if header + 4 + length > size - 4:
        raise ValueError(f"{path}: the metadata runs past the end of the file")
    return data, header


def read_metadata(path):
    """The metadata (a dict) of a model file of version 1 or 2 (checked as
    _checked_contents says). ValueError naming the file otherwise."""
    data, header = _checked_contents(path)
    (length,) = struct.unpack_from("<I", data, header)
    try:
        return tomllib.loads(data[header + 4:header + 4 + length].decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as e:
        raise ValueError(f"{path}: model metadata is not valid TOML ({e})") from e


def read_float_tensors(path):
    """{name: float32 array} of a model file's float tensors: a quantized file's int8
    weights are skipped (its float weights are kept beside them; their float scales come
    back with the rest).
    ValueError naming the file and the tensor for one that runs past the end, repeats or
    has an unknown type."""
    data, offset = _checked_contents(path)
    end = len(data) - 4

    def take(fmt, what):
        nonlocal offset
        if offset + struct.calcsize(fmt) > end:
            raise ValueError(f"{path}: {what} runs past the end of the file")
        values = struct.unpack_from(fmt, data, offset)
        offset += struct.calcsize(fmt)
        return values

    (length,) = take("<I", "the metadata length")
    offset += length
    (count,) = take("<I", "the tensor count")
    tensors, seen = {}, set()
    for index in range(count):
        (name_length,) = take("<I", f"tensor {index}'s name length")
        if offset + name_length > end:
            raise ValueError(f"{path}: tensor {index}'s name runs past the end of the file")
        name = data[offset:offset + name_length].decode("utf-8", errors="replace")
        offset += name_length
        kind, rank = take("<II", f"tensor '{name}'")
        if kind not in (TYPE_FLOAT32, TYPE_INT8) or not 1 <= rank <= 8:
            raise ValueError(f"{path}: tensor '{name}' has type {kind} and rank {rank}, "
                             "expected type 1 (float32) or 2 (int8) and rank 1 to 8")
        dims = take(f"<{rank}I", f"tensor '{name}'s dimensions")
        size = int(np.prod(dims)) * (4 if kind == TYPE_FLOAT32 else 1)
        if offset + size > end:
            raise ValueError(f"{path}: tensor '{name}' runs past the end of the file")
        if name in seen:
            raise ValueError(f"{path}: tensor '{name}' appears twice")
        seen.add(name)
        if kind == TYPE_FLOAT32:
            tensors[name] = np.frombuffer(data, dtype="<f4", count=size // 4,
                                          offset=offset).reshape(dims).astype(np.float32)
        offset += size
    return tensors


def detection_threshold(path):
    """The model's own detection threshold ([detection] threshold, `earshot model
    --set-threshold`), or earshotd's default for a model without one."""
    detection = read_metadata(path).get("detection")
    if detection is None:
        return DEFAULT_DETECTION_THRESHOLD
    threshold = detection.get("threshold") if isinstance(detection, dict) else None
    if not isinstance(threshold, (int, float)) or not 0.0 < threshold < 1.0:
        raise ValueError(f"{path}: model metadata: 'detection.threshold' is {threshold!r}, "
                         "expected a likelihood between 0 and 1")
    return float(threshold)


# Frames an average may span (core/likelihood_average.hpp's kMaxAverageFrames).
MAX_AVERAGE_FRAMES = 16


def average_frames(path):
    """How many frames' likelihood maps the model's threshold was chosen for, averaged
    ([detection] average_frames, `earshot model --set-threshold --average-frames`): what
    earshotd and `earshot localize` average by default; 1 for a model without one."""
    detection = read_metadata(path).get("detection")
    frames = detection.get("average_frames", 1) if isinstance(detection, dict) else 1
    if isinstance(frames, bool) or not isinstance(frames, int) or \
            not 1 <= frames <= MAX_AVERAGE_FRAMES:
        raise ValueError(f"{path}: model metadata: 'detection.average_frames' is {frames!r}, "
                         f"expected a whole number of frames from 1 to {MAX_AVERAGE_FRAMES}")
    return frames


def read_positions(geometry_toml):
    """(name, [[x, y, z], ...]) of an array geometry file (data/arrays/*.toml)."""
    with open(geometry_toml, "rb") as f:
        geometry = tomllib.load(f)
    return geometry["name"], [m["position"] for m in geometry["microphones"]]
