#!/usr/bin/env bash
# Lays out the real posed captures listed in scripts/captures/README.md, from the public
# repositories they come from, as layouts vidloc reads (TUM RGB-D, transforms.json, COLMAP text).
#
# usage: scripts/captures/lay-out.sh            (everything from the default source paths)
#
# Sources: each variable names either a bare git directory (what the `fetch` tool writes,
# /work/.mirror/<owner>+<name>/repo; the pinned commit below is extracted with `git archive`) or
# a checked-out work tree of that repository (used in place, at whatever commit it is):
#   GPU_ODOMETRY    jmstark/gpu_odometry            (data/: TUM RGB-D freiburg1_rpy)
#   DATASET_PERSO   Vincent7140/dataset_perso       (frame_*.png + transforms.json)
#   TSDF_FUSION     andyzeng/tsdf-fusion-python     (data/: 1000 7-Scenes redkitchen frames)
#   COMPUTERVISION  niconielsen32/ComputerVision    (VisualOdometry/KITTI_sequence_2)
#   KITTI_WORKSHOP  senth-srmist/test_repo          (ODOMETRY/: KITTI odometry 00, frames 0..90)
# Output:
#   OUT             where the captures go (default /work/captures); keep it outside the repository
#   SRC             where extracted sources and derived intermediates go (default $OUT/_sources);
#                   the TUM captures' rgb.txt/depth.txt name images there by absolute path, so
#                   keep it in place
#   VIDLOC          the vidloc binary for the final `dataset check` (default target/release/vidloc;
#                   skipped when missing)
# Deterministic: the same sources give the same files (checksums in $OUT/_manifests/, leaving out
# the .vidloc-cache/ folders vidloc writes into a dataset). Re-running replaces each capture
# folder whole (its .vidloc-cache/ included): do not re-run while a training run reads one.
set -euo pipefail

HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
OUT=${OUT:-/work/captures}
SRC=${SRC:-$OUT/_sources}
GPU_ODOMETRY=${GPU_ODOMETRY:-/work/.mirror/jmstark+gpu_odometry/repo}
DATASET_PERSO=${DATASET_PERSO:-/work/.mirror/Vincent7140+dataset_perso/repo}
TSDF_FUSION=${TSDF_FUSION:-/work/.mirror/andyzeng+tsdf-fusion-python/repo}
COMPUTERVISION=${COMPUTERVISION:-/work/.mirror/niconielsen32+ComputerVision/repo}
KITTI_WORKSHOP=${KITTI_WORKSHOP:-/work/.mirror/senth-srmist+test_repo/repo}
VIDLOC=${VIDLOC:-$ROOT/target/release/vidloc}

# Commits the README's numbers were produced from.
GPU_ODOMETRY_COMMIT=aec7c853676c7d809d9fd89e728c3f54b725a63e
DATASET_PERSO_COMMIT=3db5ced2dc16cdd1d95f37f84958face30c7f347
TSDF_FUSION_COMMIT=3f22a940d90f684145b1f29b1feaa92e09eb1db6
COMPUTERVISION_COMMIT=37b279fa44e28fe3ea859bc8f14f5353a6b93e54
KITTI_WORKSHOP_COMMIT=4379a36da755f8b2eb384af2e96be5a6b2a355d5

python3 -c 'import numpy, PIL' 2>/dev/null || python3 -m pip install --user numpy pillow
mkdir -p "$OUT" "$SRC"

# source VAR_VALUE NAME COMMIT PATH... -> prints the directory holding PATH...
source_dir() {
  local from=$1 name=$2 commit=$3; shift 3
  if [ -f "$from/HEAD" ] && [ -d "$from/objects" ]; then  # a git directory, no work tree
    local dest="$SRC/$name"
    rm -rf "$dest" && mkdir -p "$dest"
    # Files outside PATH... may be absent from a partial mirror; git then warns, which is harmless.
    git --git-dir="$from" archive --format=tar "$commit" -- "$@" 2>/dev/null | tar -x -C "$dest"
    echo "$dest"
  else
    echo "$from"
  fi
}
need() { for p in "$@"; do [ -e "$p" ] || { echo "missing $p" >&2; exit 1; }; done; }

echo "== sources"
gpu=$(source_dir "$GPU_ODOMETRY" gpu_odometry "$GPU_ODOMETRY_COMMIT" data)
perso=$(source_dir "$DATASET_PERSO" dataset_perso "$DATASET_PERSO_COMMIT" .)
tsdf=$(source_dir "$TSDF_FUSION" tsdf-fusion-python "$TSDF_FUSION_COMMIT" data LICENSE README.md)
cv=$(source_dir "$COMPUTERVISION" ComputerVision "$COMPUTERVISION_COMMIT" VisualOdometry/KITTI_sequence_2)
kw=$(source_dir "$KITTI_WORKSHOP" test_repo "$KITTI_WORKSHOP_COMMIT" ODOMETRY)
need "$gpu/data/rgb.txt" "$perso/transforms.json" "$tsdf/data/frame-000749.pose.txt" \
     "$cv/VisualOdometry/KITTI_sequence_2/poses.txt" "$kw/ODOMETRY/00.txt" "$kw/ODOMETRY/image_00/000090.png"

echo "== fr1_rpy (TUM RGB-D, 2 s chunks, every 3rd test)"
rm -rf "$OUT/fr1_rpy"
python3 "$ROOT/scripts/tum-chunks.py" "$gpu/data" "$OUT/fr1_rpy" 2.0 3 | tail -2

echo "== rooftop, rooftop-portrait (transforms.json, OPENCV distortion)"
python3 "$HERE/captures.py" transforms "$perso" "$OUT/rooftop" rooftop 50 3
python3 "$HERE/captures.py" transforms "$perso" "$OUT/rooftop-portrait" rooftop 48 3 --portrait
python3 "$HERE/captures.py" transforms "$perso" "$OUT/rooftop-tall" rooftop 48 3 --tall

echo "== 7scenes_redkitchen (7-Scenes frames 0..749 as TUM RGB-D, 2 s chunks, every 3rd test)"
python3 "$HERE/captures.py" sevenscenes "$tsdf/data" "$SRC/derived/redkitchen_tum" 0 750
rm -rf "$OUT/7scenes_redkitchen"
python3 "$ROOT/scripts/tum-chunks.py" "$SRC/derived/redkitchen_tum" "$OUT/7scenes_redkitchen" 2.0 3 | tail -2
cp "$SRC/derived/redkitchen_tum/camera.txt" "$OUT/7scenes_redkitchen/camera.txt"

echo "== redkitchen-tall, redkitchen-lens (the same 7-Scenes frames as phone-style transforms.json captures)"
python3 "$HERE/captures.py" sevenscenes_phone "$tsdf/data" "$OUT/redkitchen-tall" redkitchen 0 750 60 3 --tall
python3 "$HERE/captures.py" sevenscenes_phone "$tsdf/data" "$OUT/redkitchen-lens" redkitchen 0 750 60 3 \
  --lens -0.28,0.08,0.0008,-0.0006

echo "== redkitchen-short (the 250 later 7-Scenes frames, 750..999, none used above: chunks of 15, shorter than a clip)"
python3 "$HERE/captures.py" sevenscenes_phone "$tsdf/data" "$OUT/redkitchen-short" redkitchen 750 250 15 3

echo "== kitti_seq2 (COLMAP text, KITTI odometry excerpt)"
python3 "$HERE/captures.py" kitti "$cv/VisualOdometry/KITTI_sequence_2" "$OUT/kitti_seq2" kitti_seq2 15 3

echo "== kitti00 (COLMAP text, KITTI odometry sequence 00 frames 0..90 with the benchmark's poses/00.txt)"
python3 "$HERE/captures.py" kitti_odometry "$kw/ODOMETRY/image_00" "$kw/ODOMETRY/00.txt" \
  "$kw/ODOMETRY/calib.txt" "$OUT/kitti00" kitti00 23 3

captures="fr1_rpy rooftop rooftop-portrait rooftop-tall 7scenes_redkitchen redkitchen-tall redkitchen-lens redkitchen-short kitti_seq2 kitti00"
mkdir -p "$OUT/_manifests"
for c in $captures; do
  (cd "$OUT" && find "$c" -type f -not -path '*/.vidloc-cache/*' | LC_ALL=C sort | xargs sha256sum) \
    > "$OUT/_manifests/$c.sha256"
done
(cd "$OUT" && find _sources/derived -type f | LC_ALL=C sort | xargs sha256sum) > "$OUT/_manifests/derived.sha256"

if [ -x "$VIDLOC" ]; then
  for c in $captures; do
    echo "== vidloc dataset check $c"
    "$VIDLOC" dataset check --data "$OUT/$c" 2>&1 | grep -v '^note:' | tail -3
  done
else
  echo "(no $VIDLOC: dataset check skipped)"
fi
