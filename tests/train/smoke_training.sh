#!/usr/bin/env bash
# The whole training chain on a clean machine, smoke-sized: a tiny simulated set, its
# features from `earshot features`, one short epoch per architecture, export, the C++
# forward pass against PyTorch's on the exported golden frames, and localization.
#   smoke_training.sh EARSHOT_CLI SOURCE_DIR
set -euo pipefail
earshot=$1
src=$2
python=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

cat >"$tmp/spec.toml" <<SPEC
[dataset]
name = "smoke"
seed = 11
clips = 4
clip_seconds = [2.0, 2.5]
[room]
size_min = [3.5, 3.5, 2.6]
size_max = [4.5, 4.0, 3.0]
rt60 = [0.15, 0.25]
[array]
height = [1.1, 1.3]
wall_margin = 0.6
[sources]
count_weights = [1, 1, 1]
speech_dir = "$src/data/speech"
speech_files = ["librispeech_1553_140047-0000.flac", "vctk_p287_004.flac"]
synthetic_fraction = 0.0
[noise]
snr_db = [10.0, 20.0]
SPEC

"$earshot" sim --spec "$tmp/spec.toml" --out "$tmp/set" --jobs 2
"$python" "$src/train/prepare.py" --set "$tmp/set" --out "$tmp/features" --earshot "$earshot"
for arch in mlp cnn tsnn; do
  "$python" "$src/train/train.py" --arch "$arch" --train "$tmp/features" \
    --valid "$tmp/features" --out "$tmp/$arch.eshm" --epochs 1 --stage1-epochs 1 \
    --batch 16 --max-batches 2 --checkpoints "$tmp/checkpoints" --golden "$tmp/$arch"
  "$earshot" model "$tmp/$arch.eshm" --golden "$tmp/$arch"
  # int8 (the default) needs the quantized model; float runs on the exported one.
  "$earshot" quantize "$tmp/$arch.eshm" --calibration "$tmp/set/audio" --out "$tmp/$arch-int8.eshm"
  for precision in int8 float; do
    model="$tmp/$arch.eshm"
    [ "$precision" = int8 ] && model="$tmp/$arch-int8.eshm"
    "$earshot" localize --method "$arch" --model "$model" --precision "$precision" \
      --threshold 0 "$tmp"/set/audio/*.wav >"$tmp/$arch-$precision.csv"
    rows=$(($(wc -l <"$tmp/$arch-$precision.csv") - 1))
    frames=$(($(wc -l <"$tmp/set/frames.csv") - 1))
    echo "$arch ($precision): $rows predictions for $frames frames"
    # Every frame has at least one local maximum at threshold 0.
    if [ "$rows" -lt "$frames" ]; then
      echo "smoke_training: $arch ($precision) gave $rows predictions for $frames frames" >&2
      exit 1
    fi
  done
done
# scripts/choose_threshold.py --for peaks stores the best-F1 threshold `earshot eval` gives
# for the int8 model's predictions (localized above at threshold 0, as the script does).
"$python" "$src/scripts/choose_threshold.py" --earshot "$earshot" --model "$tmp/tsnn-int8.eshm" \
  --method tsnn --set "$tmp/set" --for peaks --chosen-on smoke --out "$tmp/tsnn-threshold.eshm"
expected=$("$earshot" eval --gt "$tmp/set/frames.csv" "$tmp/tsnn-int8.csv" |
  awk '/^Unknown number/ { u = 1 } u && $1 == "tsnn-int8" { print $6; exit }')
echo "best-F1 threshold of the smoke TSNN: $expected"
test -n "$expected"
"$earshot" model "$tmp/tsnn-threshold.eshm" | grep -F \
  "detection threshold: $(printf '%.4g' "$expected") (chosen on smoke (best F1 of the peaks, int8))"
# --for tracks: of the grid's thresholds without a track in a speaker-free clip, the one
# whose tracks, every one counted, have the best F1; recomputed here with awk and eval, for
# the shipped TSNN (the smoke one finds nobody: refused below), its maps averaged over 3
# frames (--average-frames, stored with the threshold).
free_clips=$(awk -F, 'NR > 1 && $8 == 0 { print $1 }' "$tmp/set/clips.csv")
test -n "$free_clips"
best="" best_f1=-1
for t in 0.3 0.5 0.7; do
  "$earshot" localize --method tsnn --threshold "$t" --average-frames 3 --track "$tmp"/set/audio/*.wav \
    >"$tmp/tracks-$t.csv"
  if tail -n +2 "$tmp/tracks-$t.csv" | cut -d, -f1 | grep -xFf <(printf '%s\n' $free_clips) >/dev/null; then
    continue  # a phantom track: not a candidate
  fi
  awk -F, 'BEGIN { OFS = "," } NR > 1 { $4 = 1 } { print }' "$tmp/tracks-$t.csv" >"$tmp/tsnn.csv"
  f1=$("$earshot" eval --gt "$tmp/set/frames.csv" "$tmp/tsnn.csv" |
    awk '/^Unknown number/ { u = 1 } u && $1 == "tsnn" { print $3; exit }')
  if awk -v a="$f1" -v b="$best_f1" 'BEGIN { exit !(a >= b) }'; then best=$t best_f1=$f1; fi
done
echo "threshold of the shipped TSNN's best tracks on the smoke set: $best (F1 $best_f1)"
test -n "$best"
"$python" "$src/scripts/choose_threshold.py" --earshot "$earshot" --model "$src/models/tsnn-gccfb.eshm" \
  --method tsnn --set "$tmp/set" --grid 0.3:0.7:0.2 --tolerance 0 --margin 0 --average-frames 3 \
  --chosen-on smoke --out "$tmp/tsnn-tracks.eshm"
"$earshot" model "$tmp/tsnn-tracks.eshm" | grep -F \
  "detection threshold: $best (chosen on smoke (F1 of every track, int8), for maps averaged over 3 frames)"
# train/'s reader of the model files (the reports' source of each model's K) agrees.
"$python" - "$src/train" "$tmp/tsnn-tracks.eshm" "$tmp/tsnn-threshold.eshm" <<'PY'
import sys
sys.path.insert(0, sys.argv[1])
from earshot_train import model_file
assert model_file.average_frames(sys.argv[2]) == 3, model_file.average_frames(sys.argv[2])
assert model_file.average_frames(sys.argv[3]) == 1, "a threshold set without K: single frames"
PY
if "$python" "$src/scripts/choose_threshold.py" --earshot "$earshot" --model "$tmp/tsnn-int8.eshm" \
  --method tsnn --set "$tmp/set" --grid 0.3:0.9:0.2 --out "$tmp/never.eshm" 2>"$tmp/tracks.log"; then
  exit 1
fi
grep -E "no threshold of the grid without phantom tracks finds a speaker|every threshold of the grid publishes tracks" \
  "$tmp/tracks.log"
# --margin: a threshold just above one with phantom tracks is no candidate (hand-made rows:
# threshold, F1, precision, recall, phantom frames).
(cd "$src/scripts" && "$python" - <<'PY'
import choose_threshold as c
rows = [(0.1, 0.50, 0, 0, 3), (0.2, 0.70, 0, 0, 0), (0.3, 0.69, 0, 0, 0), (0.4, 0.60, 0, 0, 0)]
assert c.pick_for_tracks(rows, 0.005, 0)[0] == 0.2, "margin 0: the best without phantoms"
assert c.pick_for_tracks(rows, 0.005, 1)[0] == 0.3, "margin 1: 0.2 is next to 0.1's phantoms"
assert c.pick_for_tracks(rows, 0.1, 1)[0] == 0.4, "the highest within the tolerance"
try:
    c.pick_for_tracks(rows, 0.005, 3)
    raise AssertionError("margin 3 leaves no candidate")
except ValueError as e:
    assert "within 3 of the grid's steps" in str(e), e
PY
)
# ... and refuses a test split by name, writing nothing.
mkdir -p "$tmp/test"
if "$python" "$src/scripts/choose_threshold.py" --earshot "$earshot" --model "$tmp/tsnn-int8.eshm" \
  --method tsnn --set "$tmp/test" --out "$tmp/never.eshm" 2>"$tmp/threshold-test.log"; then exit 1; fi
grep -F "refusing to choose a threshold on a test split" "$tmp/threshold-test.log"
test ! -e "$tmp/never.eshm"
# Resuming a finished run trains nothing more and exports the same model.
"$python" "$src/train/train.py" --arch mlp --train "$tmp/features" --valid "$tmp/features" \
  --out "$tmp/mlp-again.eshm" --epochs 1 --batch 16 --max-batches 2 \
  --checkpoints "$tmp/checkpoints" --resume 2>"$tmp/resume.log"
grep "resumed after 1 of 1 epochs" "$tmp/resume.log"
"$earshot" model "$tmp/mlp-again.eshm" --golden "$tmp/mlp"
# Its metadata keeps the training time of the epochs it was trained in, not this run's.
"$earshot" model "$tmp/mlp-again.eshm" >"$tmp/mlp-again.txt"
"$python" - "$tmp/checkpoints/mlp-gcc-last.pt" "$tmp/mlp-again.txt" <<'PY'
import re, sys, torch
history = torch.load(sys.argv[1])["history"]
text = open(sys.argv[2]).read()
total = float(re.search(r"training_seconds = ([0-9.]+)", text).group(1))
seconds = [h["seconds"] for h in history]
assert seconds and total == round(sum(seconds), 1), (total, history)
PY
# Resuming on other data than the checkpoint's is refused, naming the split.
cp -r "$tmp/features" "$tmp/other"
echo "extra,0" >>"$tmp/other/clips.csv"
if "$python" "$src/train/train.py" --arch mlp --train "$tmp/other" --valid "$tmp/features" \
  --out "$tmp/mlp-other.eshm" --epochs 2 --batch 16 --max-batches 2 \
  --checkpoints "$tmp/checkpoints" --resume 2>"$tmp/other.log"; then
  echo "smoke_training: resuming on other train data was accepted" >&2
  exit 1
fi
grep "was trained with other train data than $tmp/other" "$tmp/other.log"
test ! -e "$tmp/mlp-other.eshm"
# An unfinished run exports its best epoch so far without training.
"$python" "$src/train/train.py" --arch tsnn --train "$tmp/features" --valid "$tmp/features" \
  --out "$tmp/tsnn-early.eshm" --stage1-epochs 1 --epochs 5 --batch 16 --max-batches 2 \
  --checkpoints "$tmp/checkpoints" --resume --export-only 2>"$tmp/export.log"
grep "exporting after 2 of 6 epochs" "$tmp/export.log"
"$earshot" model "$tmp/tsnn-early.eshm" --golden "$tmp/tsnn"
# Fresh clips every epoch (--train-spec), fine-tuning a checkpoint (--init): epoch k
# trains on `earshot sim --seed 1000+k --clips 2`, and the scratch folder goes at the end.
fresh=(--arch mlp --train-spec "$tmp/spec.toml" --epoch-clips 2 --valid "$tmp/features"
  --out "$tmp/mlp-fresh.eshm" --epochs 2 --passes 2 --batch 16 --max-batches 2
  --scratch "$tmp/scratch" --earshot "$earshot" --checkpoints "$tmp/fresh-checkpoints")
"$python" "$src/train/train.py" "${fresh[@]}" --init "$tmp/checkpoints/mlp-gcc-last.pt" \
  2>"$tmp/fresh.log"
grep "starting from $tmp/checkpoints/mlp-gcc-last.pt" "$tmp/fresh.log"
grep "mlp full 2 pass 2" "$tmp/fresh.log" >/dev/null
test ! -e "$tmp/scratch"
"$earshot" sim --spec "$tmp/spec.toml" --out "$tmp/seed1001" --seed 1001 --clips 2
"$python" - "$tmp/fresh-checkpoints/mlp-gcc-last.pt" "$tmp/seed1001/frames.csv" <<'PY'
import sys, torch
history = torch.load(sys.argv[1])["history"]
frames = sum(1 for _ in open(sys.argv[2])) - 1
assert [h["seed"] for h in history] == [1000, 1001], history
assert history[1]["frames"] == frames, (history[1]["frames"], frames)
assert [h["passes"] for h in history] == [2, 2], history
PY
"$earshot" model "$tmp/mlp-fresh.eshm" | grep -F 'initialized_from = "mlp-gcc-last.pt"'
# Fine-tuning a model file, here the quantized smoke MLP-GCC (--init FILE.eshm): its batch
# norms are rebuilt from the first epoch's fresh frames; a file of another network is
# refused, naming it.
"$python" "$src/train/train.py" "${fresh[@]}" --epochs 1 --init "$tmp/mlp-int8.eshm" \
  --out "$tmp/mlp-tuned.eshm" --checkpoints "$tmp/tuned-checkpoints" 2>"$tmp/tuned.log"
grep -F "starting from $tmp/mlp-int8.eshm (batch norms from" "$tmp/tuned.log"
"$earshot" model "$tmp/mlp-tuned.eshm" | grep -F 'initialized_from = "mlp-int8.eshm"'
if "$python" "$src/train/train.py" "${fresh[@]}" --arch cnn --epochs 1 --init "$tmp/mlp-int8.eshm" \
  --out "$tmp/cnn-tuned.eshm" --checkpoints "$tmp/tuned-checkpoints" 2>"$tmp/tuned-cnn.log"; then
  echo "smoke_training: --init with a model file of another network was accepted" >&2
  exit 1
fi
grep -F -e "--init $tmp/mlp-int8.eshm: $tmp/mlp-int8.eshm: a model of architecture 'mlp-gcc', expected 'cnn-gccfb'" \
  "$tmp/tuned-cnn.log"
test ! -e "$tmp/cnn-tuned.eshm"
# Resuming after the spec changed is refused: its clips would not be the same.
echo "# changed" >>"$tmp/spec.toml"
if "$python" "$src/train/train.py" "${fresh[@]}" --epochs 3 --resume 2>"$tmp/fresh-other.log"; then
  echo "smoke_training: resuming on a changed spec was accepted" >&2
  exit 1
fi
grep "was trained with other train data than $tmp/spec.toml" "$tmp/fresh-other.log"
# scripts/accuracy_by_condition.py on perfect predictions (the truth itself, score 1):
# every condition's row says MAE 0 and ACC 1, and every group holds every clip with speech.
{
  echo "clip,frame,azimuth_deg,score"
  tail -n +2 "$tmp/set/frames.csv" | while IFS=, read -r clip frame n azimuths ids; do
    for a in ${azimuths//;/ }; do echo "$clip,$frame,$a,1.0"; done
  done
} >"$tmp/perfect.csv"
"$python" "$src/scripts/accuracy_by_condition.py" --set "$tmp/set" --earshot "$earshot" \
  "$tmp/perfect.csv" >"$tmp/conditions.md"
cat "$tmp/conditions.md"
sed '/^$/q' "$tmp/conditions.md" >"$tmp/by-condition.md"  # the first table
rows=$(grep -c '^| SNR' "$tmp/by-condition.md")
test "$rows" -ge 1
test "$(grep '^| ' "$tmp/by-condition.md" | tail -n +3 | grep -vc '| 0.0° | 1.000 |$')" -eq 0
# The error table: every one-speaker frame of the truth within 5 deg; the truth turned by
# 7 deg (wrapped into [-180, 180)) puts every one in the 5-10 deg column.
one_speaker=$(tail -n +2 "$tmp/set/frames.csv" | awk -F, '$3 == 1' | wc -l)
test "$one_speaker" -ge 1
grep -qF "| perfect ($one_speaker frames) | 1.000 | 0.000 | 0.000 | 0.000 | 0.000 | 0.000 | 0.000 |" \
  "$tmp/conditions.md"
awk -F, 'NR == 1 { print; next } { a = $3 + 7; if (a >= 180) a -= 360; print $1 "," $2 "," a "," $4 }' \
  "$tmp/perfect.csv" >"$tmp/turned.csv"
"$python" "$src/scripts/accuracy_by_condition.py" --set "$tmp/set" --earshot "$earshot" \
  "$tmp/turned.csv" >"$tmp/turned.md"
grep -qF "| turned ($one_speaker frames) | 0.000 | 1.000 | 0.000 | 0.000 | 0.000 | 0.000 | 0.000 |" \
  "$tmp/turned.md"
speech_clips=$(tail -n +2 "$tmp/set/sources.csv" | cut -d, -f1 | sort -u | wc -l)
for group in SNR RT60 "farthest speaker" "speakers: one in|speakers: two"; do
  test "$(grep -E "^\| ($group)" "$tmp/conditions.md" | awk -F'|' '{s += $3} END {print s}')" \
    -eq "$speech_clips"
done
# scripts/noise_floor_gate.py on the perfect predictions plus a phantom in every frame of
# every clip without a speaker: margin 0 keeps everything, 200 dB closes every frame.
noise_clips=$(awk -F, 'NR > 1 && $8 == 0 { print $1 }' "$tmp/set/clips.csv")
test -n "$noise_clips"
cp "$tmp/perfect.csv" "$tmp/phantoms.csv"
for clip in $noise_clips; do
  awk -F, -v c="$clip" '$1 == c { print c "," $2 ",90.0,0.9" }' "$tmp/set/frames.csv" \
    >>"$tmp/phantoms.csv"
done
noise_frames=$(grep -cFf <(printf '%s,\n' $noise_clips) "$tmp/set/frames.csv")
all_frames=$(($(wc -l <"$tmp/set/frames.csv") - 1))
with_source=$(tail -n +2 "$tmp/set/frames.csv" | awk -F, '$3 > 0' | wc -l)
"$python" "$src/scripts/noise_floor_gate.py" --set "$tmp/set" --earshot "$earshot" \
  --windows 2 --margins 0,200 "$tmp/phantoms.csv" >"$tmp/gate.md"
cat "$tmp/gate.md"
grep -qF "| phantoms, no gate |  |  | 0 | 0 | 0.00° | 1.000 |" "$tmp/gate.md"
grep -qE "^\| phantoms, no gate \|.*\| $noise_frames \|$" "$tmp/gate.md"
grep -qE "^\| phantoms \| 2 \(0.2 s\) \| 0 dB \| [0-9]+ \| 0 \| 0.00° \| 1.000 \|.*\| $noise_frames \|$" \
  "$tmp/gate.md"
grep -qF "| phantoms | 2 (0.2 s) | 200 dB | $all_frames | $with_source | 180.00° | 0.000 | 0.000 | 0.000 | 0 |" \
  "$tmp/gate.md"
"$python" "$src/train/plot_curves.py" "$tmp/checkpoints/tsnn-gccfb-last.pt" --out "$tmp/curves.svg"
grep -q "<svg" "$tmp/curves.svg"
# The format follows --out's name; any other name is refused before anything is written.
"$python" "$src/train/plot_curves.py" "$tmp/checkpoints/tsnn-gccfb-last.pt" --out "$tmp/curves.png"
test "$(head -c 8 "$tmp/curves.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a
if "$python" "$src/train/plot_curves.py" "$tmp/checkpoints/tsnn-gccfb-last.pt" \
  --out "$tmp/curves.jpg" 2>"$tmp/plot-format.log"; then exit 1; fi
grep -F "plot_curves.py: --out $tmp/curves.jpg: expected a name ending in .svg or .png" \
  "$tmp/plot-format.log"
test ! -e "$tmp/curves.jpg"
# Against frames trained on: a checkpoint from before per-epoch frame counts needs
# --epoch-frames; the x positions are the running sums of frames times passes.
"$python" - "$tmp/checkpoints/tsnn-gccfb-last.pt" "$tmp/old-last.pt" <<'PY'
import sys, torch
state = torch.load(sys.argv[1])
for h in state["history"]:
    del h["frames"], h["passes"]
torch.save(state, sys.argv[2])
PY
if "$python" "$src/train/plot_curves.py" "$tmp/old-last.pt" --by frames \
  --out "$tmp/by-frames.svg" 2>"$tmp/plot.log"; then exit 1; fi
grep -F "$tmp/old-last.pt: stage1 epoch 1 has no frame count" "$tmp/plot.log"
"$python" "$src/train/plot_curves.py" "$tmp/old-last.pt" "$tmp/fresh-checkpoints/mlp-gcc-last.pt" \
  --by frames --epoch-frames 100 --labels fixed fresh --out "$tmp/by-frames.svg"
grep -q "<svg" "$tmp/by-frames.svg"
"$python" - "$src/train" "$tmp/fresh-checkpoints/mlp-gcc-last.pt" "$tmp/old-last.pt" <<'PY'
import sys, torch
sys.path.insert(0, sys.argv[1])
from plot_curves import x_positions
fresh = torch.load(sys.argv[2])["history"]
expected = [2 * fresh[0]["frames"], 2 * (fresh[0]["frames"] + fresh[1]["frames"])]
assert x_positions("f", fresh, "frames", None) == expected, fresh
old = torch.load(sys.argv[3])["history"]
assert x_positions("o", old, "frames", 100) == [100 * (i + 1) for i in range(len(old))]
assert x_positions("o", old, "epoch", None) == list(range(1, len(old) + 1))
PY
echo "smoke training: all three architectures trained, exported, quantized, loaded and run"
