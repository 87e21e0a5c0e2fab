#!/usr/bin/python3
"""Features and targets of a data set for training: `earshot features` on every clip.

    /usr/bin/python3 train/prepare.py --set out/sim/train --out out/features/train
"""

import argparse
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from earshot_train import dataset  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--set", required=True, help="data set directory (frames.csv, audio/)")
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--earshot", default="build/host/tools/earshot",
                        help="the earshot CLI (default: %(default)s)")
    parser.add_argument("--array", default="pepper", help="array geometry for earshot features")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--frames", help="per-frame ground truth (default: SET/frames.csv), "
                                         "e.g. what train/sslr_import.py wrote")
    args = parser.parse_args()
    try:
        frames = dataset.prepare(args.set, args.out, args.earshot, args.array, args.jobs,
                                 frames_csv=args.frames)
    except dataset.DataError as error:
        sys.exit(f"prepare.py: {error}")
    print(f"{args.set}: {frames} frames -> {args.out}")


if __name__ == "__main__":
    main()
