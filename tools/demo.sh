#!/bin/sh
# The main job on the built-in datasets: render each phantom in every mode,
# through the seed's colour tables, plus a turntable of the head.
#   tools/demo.sh BIN_DIR OUT_DIR
set -eu
bin=$1
out=$2
mkdir -p "$out"
vr="$bin/voxrender"

for mode in view shade integrate layer mip minip mean cue; do
	"$vr" phantom:head -o "$out/head-$mode.png" --mode "$mode" --rot 20,30,0 --threshold 40
done
# the exact reference ray caster (slow on purpose), the yardstick of the forward renderer
"$vr" phantom:head -o "$out/head-view-reference.png" --rot 20,30,0 --threshold 40 --method reference
"$vr" phantom:head -o "$out/head-cue-reference-linear.png" --mode cue --cue 60 --rot 20,30,0 \
	--threshold 40 --method reference-linear
"$vr" phantom:head -o "$out/head-cut.png" --rot 0,30,0 --zcut 112 --threshold 10 --lut 2
"$vr" phantom:ic -o "$out/ic-layer.png" --mode layer --rot 50,0,20 --lut 3
"$vr" phantom:ic -o "$out/ic-view.png" --rot 50,0,20 --lut 2
"$vr" phantom:pollen,noise=8 -o "$out/pollen-shade.png" --mode shade --rot 40,20,0 --threshold 20
"$vr" phantom:pollen -o "$out/pollen-mip.png" --mode mip --rot 70,0,0 --lut 2
"$vr" phantom:head -o "$out/turn.png" --frames 12 --step 0,30,0 --rot 10,0,0 --threshold 40 --slabs 4
# the same renders on local clusters: 2 boards x 4 cores over TCP (one voxnode process
# per board, ports chosen by the kernel) as a tree, and 4 boards x 2 cores over UART pty pairs
"$vr" phantom:head -o "$out/head-cluster.png" --rot 20,30,0 --threshold 40 --cluster 2x4,tcp,tree
"$vr" phantom:ct512 -o "$out/ct512-cluster.png" --mode mip --rot 90,0,30 --threshold 40 --cluster 4x2,uart
"$vr" phantom:head -o "$out/head-local.png" --rot 20,30,0 --threshold 40
cmp "$out/head-cluster.png" "$out/head-local.png" && echo "demo: the 8-node cluster's image equals the single-process one"
# beyond the seed's pictures (docs/geometry.md): lit surfaces, a colour transfer function
# composited front to back (an RGB PNG), perspective on the TCP cluster (the same bytes as
# here), a stereo pair with its anaglyph, and a cluster compositing by direct send (mesh)
"$vr" phantom:head -o "$out/head-lit.png" --mode lit --rot 20,30,0 --threshold 40
"$vr" phantom:head -o "$out/head-alpha.png" --tf ramp:30:200:0.08:ffb070 --method raycast --rot 20,30,0
"$vr" phantom:head -o "$out/head-eye-cluster.png" --method raycast --eye 150 --rot 20,30,0 \
	--threshold 40 --cluster 2x2,tcp,tree
"$vr" phantom:head -o "$out/head-eye.png" --method raycast --eye 150 --rot 20,30,0 --threshold 40
cmp "$out/head-eye-cluster.png" "$out/head-eye.png" && echo "demo: the cluster's perspective image equals the single-process one"
"$vr" phantom:head -o "$out/head-stereo.png" --method raycast --eye 150 --stereo 6 --mode mip --rot 20,30,0
"$vr" phantom:head -o "$out/head-mesh.png" --rot 20,30,0 --threshold 40 --cluster 1x4,pair,mesh
cmp "$out/head-mesh.png" "$out/head-local.png" && echo "demo: the mesh cluster's image (direct send) equals the single-process one"
# a scripted root session on a local cluster (2 boards x 2 cores over TCP): the command
# language of the menus (docs/root.md), a preview of the result on this console, and the
# display (docs/display.md) in this process, its screen written to root-screen.png at quit:
# each slice as it loads, the histogram plot, the renders with their parameter lines and
# axis cross, through the LUT selected last
"$bin/voxroot" --cluster 2x2,tcp,tree --display "png:$out/root-screen.png" --preview ascii \
	-c "load phantom:head; threshold 40; histogram;
	render view 20,30,0; save $out/root-head.png; filter median; lut 2; render mip 20,30,0;
	save $out/root-head-median-mip.png; save-object $out/root-head-median.nrrd; quit"
cmp "$out/root-head.png" "$out/head-local.png" && echo "demo: voxroot's image on the cluster equals voxrender's"
# real MRI volumes no one here wrote: python3-nibabel's test data (docs/data.md); 16-bit
# samples through the automatic window, 2.2 mm slices resampled to 2 mm cubic voxels
nib=/usr/lib/python3/dist-packages/nibabel/tests/data
"$vr" "$nib/example4d.nii.gz" -o "$out/mri-example4d-mip.png" --mode mip --lut 2
"$vr" "$nib/example4d.nii.gz" -o "$out/mri-example4d-side.png" --mode mip --rot 0,90,0
"$vr" "$nib/anatomical.nii" -o "$out/mri-anatomical-mip.png" --mode mip --rot 60,0,20
# filtered and written as a TIFF stack that Fiji opens with its 2 mm voxels, and as NIfTI
"$bin/voxfilter" "$nib/anatomical.nii" "$out/mri-anatomical-median.tif" --op median
"$bin/voxfilter" "$nib/anatomical.nii" "$out/mri-anatomical-median.nii.gz" --op median
"$vr" "$out/mri-anatomical-median.tif" -o "$out/mri-anatomical-median-mip.png" --mode mip
echo "demo: wrote $(ls "$out" | wc -l) images to $out/:"
ls "$out"
