#!/bin/sh
# The lit-surface figures of docs/geometry.md ("Lit surfaces"): the real MRI
# (python3-nibabel's example4d, docs/data.md) in the depth-shaded mode
# before and the lit mode after, and the head phantom under two lights.
#   tools/figures_lit.sh BIN_DIR OUT_DIR     (docs/figures)
set -eu
bin=$1
out=$2
mkdir -p "$out"
vr="$bin/voxrender"
mri=/usr/lib/python3/dist-packages/nibabel/tests/data/example4d.nii.gz
at="--threshold 60 --rot 200,30,0 --size 192"

"$vr" "$mri" -o "$out/lit-mri-shade.png" --mode shade $at 2>/dev/null
"$vr" "$mri" -o "$out/lit-mri-view.png" --mode view $at 2>/dev/null
"$vr" "$mri" -o "$out/lit-mri-lit.png" --mode lit $at 2>/dev/null
"$vr" "$mri" -o "$out/lit-mri-lit-linear.png" --mode lit --method raycast-linear $at 2>/dev/null
"$vr" phantom:head -o "$out/lit-head-shade.png" --mode shade --threshold 40 --rot 30,45,60
"$vr" phantom:head -o "$out/lit-head-lit.png" --mode lit --threshold 40 --rot 30,45,60
"$vr" phantom:head -o "$out/lit-head-light.png" --mode lit --threshold 40 --rot 30,45,60 \
	--light 1,-1,0
# perspective and stereo (the ray caster): the pair side by side and the red-cyan anaglyph
"$vr" phantom:head -o "$out/lit-head-stereo.png" --mode lit --threshold 40 --rot 20,30,0 \
	--method raycast --eye 200 --stereo 8
echo "figures_lit: $out/lit-*.png"
