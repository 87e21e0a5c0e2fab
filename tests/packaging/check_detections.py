"""Checks earshotd's JSON lines for the bundled sample against its ground truth.

The sample (data/samples/pepper_one_speaker.wav) is tests/data/ref_one_speaker.wav: the
first detection must lie within 5 degrees of the labelled azimuth in at least 80 % of
the labelled frames (the bound earshotd's own tests hold the shipped network to).

    /usr/bin/python3 tests/packaging/check_detections.py OUT.jsonl [WHAT]
"""
import csv
import json
import pathlib
import sys

CLIP = "ref_one_speaker"
GT = pathlib.Path(__file__).resolve().parents[1] / "data" / "gt_frames.csv"


def angular_distance(a: float, b: float) -> float:
    d = abs(a - b) % 360.0
    return min(d, 360.0 - d)


def main() -> int:
    if len(sys.argv) not in (2, 3):
        print(__doc__, file=sys.stderr)
        return 2
    path = pathlib.Path(sys.argv[1])
    what = sys.argv[2] if len(sys.argv) == 3 else str(path)
    truth = {}
    with GT.open(newline="") as f:
        for row in csv.DictReader(f):
            if row["clip"] == CLIP and int(row["n_sources"]) > 0:
                truth[int(row["frame"])] = float(row["azimuths_deg"].split(";")[0])
    frames = []
    for number, line in enumerate(path.read_text().splitlines(), 1):
        try:
            frames.append(json.loads(line))
        except json.JSONDecodeError as error:
            print(f"{what}: line {number} is not JSON ({error}): {line[:80]}", file=sys.stderr)
            return 1
    labelled = found = 0
    for frame in frames:
        azimuth = truth.get(frame["frame_index"])
        if azimuth is None:
            continue
        labelled += 1
        sources = frame["sources"]
        if sources and angular_distance(sources[0]["azimuth_deg"], azimuth) <= 5.0:
            found += 1
    ok = len(frames) == 34 and labelled > 20 and found * 10 >= labelled * 8
    print(f"{what}: {len(frames)} frames, the speaker within 5 deg in {found} of {labelled} "
          f"labelled frames: {'ok' if ok else 'FAILED'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
