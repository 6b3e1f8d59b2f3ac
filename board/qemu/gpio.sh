#!/bin/sh
# /vox/gpio.sh: the GPIO check of an emulated board (board/qemu/test.py, the gpio
# variant of make qemu-test).  The virt machine's PL061 is /dev/gpiochip0 (label
# 9030000.pl061, 8 lines); /etc/voxproc/gpio.conf puts the display's busy, step, dir
# and button lines and board 0's busy line on it.  voxtfg (libgpiod, a synthetic
# grabber) and voxnode --serve run here, voxroot acquires a volume through them over
# loopback and renders, and voxtfg --gpio-info reads the chip while the volume is
# acquired, as gpioinfo would.  Everything goes to the console as "vox: ..." lines.
conf=/etc/voxproc/gpio.conf
now() { cut -d' ' -f1 /proc/uptime; }

mkfifo /run/tfgports /run/nodeports
voxtfg --config $conf --gpio gpiod --grab synth:32x16,noise=0 --backend png:/tmp/screen.png \
	--once --stats --port-fd 3 3>/run/tfgports >/tmp/tfg.out 2>&1 &
tfg=$!
grep -q '^ready' /run/tfgports || echo "vox: error: voxtfg did not report ready"
voxnode --serve --config $conf --board 0 --gpio gpiod --stats --port-fd 3 3>/run/nodeports \
	>/tmp/node.out 2>&1 &
node=$!
grep -q '^ready' /run/nodeports || echo "vox: error: voxnode did not report ready"
echo "vox: gpio servers up at $(now) s"

voxroot -c "cluster file:$conf; grab-volume 16 1 2; render; render mip; render; quit" \
	>/tmp/root.out 2>&1 &
root=$!
echo "vox: gpio grab begin at $(now) s"
sleep 2
voxtfg --gpio-info gpiochip0 >/tmp/info.txt 2>&1
echo "vox: gpio info rc $? at $(now) s"
if kill -0 $root 2>/dev/null; then
	echo "vox: gpio info taken while voxroot ran"
fi
while read -r l; do echo "vox: gpioinfo $l"; done </tmp/info.txt
wait $root
echo "vox: gpio root exited $? at $(now) s"
kill -TERM $node
wait $node
echo "vox: gpio voxnode exited $?"
wait $tfg
echo "vox: gpio voxtfg exited $?"
for f in tfg node root; do
	while read -r l; do echo "vox: gpio $f: $l"; done </tmp/$f.out
done
echo "vox: gpio end"
