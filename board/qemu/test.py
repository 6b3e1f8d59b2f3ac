#!/usr/bin/python3
"""make qemu-test: scripted voxroot sessions on the emulated cluster.

Three node boards of two cores and a root board (board/qemu/cluster.py), once
with UART links and once with TCP links.  On the root board voxroot runs one
session a volume against the boards (--cluster-file): the built-in head (TCP)
or marker (UART), and a real MRI (anatomical.nii of Debian's python3-nibabel,
converted to 8 bits); every mode at two angles, a filter chain, the histogram,
the object saved.  The files come back as a tar over a pci-serial whose
chardev is a file on this machine, and each must equal, byte for byte, what
the host-built voxroot writes for the same script in one process.  The TCP run
also has a display board (voxtfg on virtio-gpu's /dev/fb0: its screendump must
equal the png backend's screen), measures the time from the first VM's start
to the first image and each node board's RSS during a 128^3 and a 512x512x128
render, and ends with the fault drill: the voxroot menu console on a second
pci-serial, driven from here through pyte, renders, board 2 is powered off
(QEMU monitor `quit`), and the root must name the lost node and its slices
within the documented bound and still answer.

Each check prints ok/FAIL, figures print as "figure: ..."; the last line is
"N passed, N failed", also appended to $VOX_RESULTS as "N M" (tests/run.sh's
convention).
A third variant boots one board alone for the GPIO check (board/qemu/gpio.sh): voxtfg
and voxnode on the virt machine's PL061 (/dev/gpiochip0) through libgpiod while voxroot
acquires a volume through them; the lines' consumer names and directions as the kernel
reports them (voxtfg --gpio-info) and the programs' own toggle counters (--stats).
  board/qemu/test.py HOST_BIN [uart] [tcp] [gpio]   (HOST_BIN: the host release programs)
"""
import array
import math
import os
import re
import shutil
import signal
import socket
import struct
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cluster  # noqa: E402

NIFTI = "/usr/lib/python3/dist-packages/nibabel/tests/data/anatomical.nii"
BOARDS, CORES = 3, 2
NODE_TIMEOUT_MS = 4000        # the nodes' child timeout on TCP: the drill's bound is made of it
UART_TIMEOUT_MS = 20000       # on the emulated UARTs a mean image crawls through three hops
MODES = ("view", "shade", "integrate", "layer", "mip", "minip", "mean", "cue")
ANGLES = ("20,30,0", "70,0,40")

results = {"passed": 0, "failed": 0}


def check(name, ok, detail=""):
    results["passed" if ok else "failed"] += 1
    print("%s %s%s" % ("ok  " if ok else "FAIL", name, (": " + detail) if detail else ""),
          flush=True)
    return ok


def nifti_to_raw(src, dst):
    """A NIfTI-1 volume (int16/uint8/float32) as 8-bit raw, min..max to 0..255.
    Returns (w, h, d)."""
    with open(src, "rb") as f:
        data = f.read()
    end = "<" if struct.unpack("<i", data[:4])[0] == 348 else ">"
    dim = struct.unpack(end + "8h", data[40:56])
    dtype = struct.unpack(end + "h", data[70:72])[0]
    off = int(struct.unpack(end + "f", data[108:112])[0])
    w, h, d = dim[1], dim[2], dim[3] if dim[0] >= 3 else 1
    code = {2: "B", 4: "h", 16: "f", 512: "H"}[dtype]
    vals = array.array(code)
    vals.frombytes(data[off:off + w * h * d * vals.itemsize])
    if (end == ">") != (sys.byteorder == "big"):
        vals.byteswap()
    lo, hi = min(vals), max(vals)
    scale = 255.0 / (hi - lo) if hi > lo else 0.0
    out = bytes(int((v - lo) * scale + 0.5) for v in vals)
    with open(dst, "wb") as f:
        f.write(out)
    return w, h, d


def session_scripts(dims):
    """The sessions, one a volume: every mode at two angles, filters, histogram, save.
    (Two voxroot runs, not one: a second `load` in one session on serving boards is
    refused, the new session being opened before the old one closes: docs/qemu.md.)"""
    scripts = {}
    for name, spec, thr in (("head", "phantom:head", 40), ("marker", "phantom:marker", 0),
                            ("mri", "raw:%dx%dx%d:mri.raw" % dims, 30)):
        lines = ["# board/qemu/test.py: run on the emulated boards and on the host",
                 "load %s" % spec, "threshold %d" % thr]
        if name == "mri":
            # the clipped centre: a mean image of 32x32 (9 bytes a pixel) crosses the
            # emulated UARTs within the root's reply bound (docs/qemu.md)
            lines.append("size 32")
        for mode in MODES:
            for i, rot in enumerate(ANGLES):
                lines.append("render %s %s; save %s-%s-%c.png" % (mode, rot, name, mode, "ab"[i]))
        lines += ["filter median,sobel", "histogram %s-hist.txt" % name,
                  "lut 2; render mip 20,30,0; save %s-filtered-mip.png; lut 0" % name,
                  "save-raw %s-filtered-mip.raw" % name]
        if name == "mri":
            lines += ["save-object mri-filtered.nrrd", "result-as-orig", "filter mean,max",
                      "save-object raw:mri-mean-max.raw"]
        scripts[name] = "\n".join(lines + ["quit"]) + "\n"
    return scripts


def host_reference(host_bin, scripts, mri, refdir):
    os.makedirs(refdir)
    shutil.copy(mri, os.path.join(refdir, "mri.raw"))
    for name, path in scripts:
        r = subprocess.run([os.path.join(host_bin, "voxroot"), "--script", path],
                           cwd=refdir, capture_output=True, text=True, timeout=120)
        if not check("host reference: %s (voxroot --script, one process)"
                     % os.path.basename(path), r.returncode == 0, r.stderr.strip()):
            return None
    if DISPLAY:
        r = subprocess.run([os.path.join(host_bin, "voxroot"), "--display", "png:screen.png",
                            "-c", DISPLAY_CMDS], cwd=refdir, capture_output=True, text=True,
                           timeout=120)
        check("host reference: the display's screen (voxroot --display png:, one process)",
              r.returncode == 0, r.stderr.strip())
    return sorted(f for f in os.listdir(refdir) if f not in ("mri.raw", "screen.png"))


# What each variant loads.  The head's 2 MiB cross the emulated 16550s at some
# 30 KB/s while QEMU's chardev sockets take the sender's bytes at once: the root's
# writes end long before board 0 has read them and its reply bound runs out
# (docs/qemu.md), so the UART run loads the built-in marker only: the MRI's load
# over the emulated UARTs is open (docs/qemu.md "Known": not answered after another
# session, or the root's 3 s silence bound run out during the load).
VOLUMES = {"tcp": ("head", "mri"), "uart": ("marker",)}

# The display board (TCP run): voxtfg on the generic kernel's virtio-gpu framebuffer, its
# screen (the monitor's screendump) against the png backend's for the same commands.
DISPLAY = os.path.exists(os.path.join(cluster.BIN, "voxtfg"))
DISPLAY_CMDS = "load phantom:head; threshold 40; render view 30,45,0; lut 2; quit"


def run_script(link):
    c = "/etc/voxproc/cluster.conf"
    s = ["C=%s" % c]
    if link == "tcp":
        s += ["voxroot --cluster-file $C -c 'load phantom:head; threshold 40; render view 20,30,0;"
              " save first.png; quit'",
              'echo "vox: first image $?"']
    s += [" && ".join("voxroot --cluster-file $C --script /vox/%s.vox" % v
                      for v in VOLUMES[link]),
          'echo "vox: session end $?"']
    if link == "tcp" and DISPLAY:
        s += ["voxroot --cluster-file $C --display tcp:%s -c '%s'" % (cluster.DISPLAY_ADDR,
                                                                      DISPLAY_CMDS),
              'echo "vox: display done $?"']
    if link == "tcp":
        s += ['echo "vox: phase ct512 begin"',
              "voxroot --cluster-file $C -c 'load phantom:ct512; threshold 40;"
              " render mip 90,0,30; save ct512.png; quit'",
              'echo "vox: phase ct512 end $?"',
              "stty -F /dev/vox/con 115200 rows 24 cols 80",
              'echo "vox: drill begin"',
              "TERM=vt100 voxroot --cluster-file $C --tty /dev/vox/con --baud 115200",
              'echo "vox: drill end $?"']
    return "\n".join(s) + "\n"


def png_rgb(path):
    """(width, height, RGB bytes) of an 8-bit grey or RGB PNG, non-interlaced."""
    import zlib
    data = open(path, "rb").read()
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            if depth != 8 or ctype not in (0, 2) or body[12]:
                raise ValueError("%s: PNG colour type %d depth %d not handled" % (path, ctype, depth))
            bpp = 3 if ctype == 2 else 1
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, stride, out, prev = zlib.decompress(idat), w * bpp, bytearray(), bytearray(w * bpp)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        out += line if bpp == 3 else bytes(v for v in line for _ in range(3))
        prev = line
    return w, h, bytes(out)


def ppm_rgb(path):
    """(width, height, RGB bytes) of a binary PPM (P6, maxval 255): QEMU's screendump."""
    data = open(path, "rb").read()
    fields, pos = [], 0
    while len(fields) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos)
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    w, h = int(fields[1]), int(fields[2])
    return w, h, data[pos + 1:pos + 1 + w * h * 3]


def display_check(c, refdir, rundir):
    """The display board's framebuffer equals the png backend's screen."""
    m = c.vms["root"].wait_for(r"^vox: display done (\d+)", 300)
    if not check("display: the root's session with --display tcp:%s exits 0"
                 % cluster.DISPLAY_ADDR, m is not None and m[1].group(1) == "0",
                 c.logtail("root")):
        return
    # The kernel's fbdev emulation sends what voxtfg wrote to the virtio-gpu host side
    # from a deferred worker: a dump right after voxtfg's flush can be a frame old.  So
    # the screen is compared once two dumps a second apart agree.
    last, stable, n = None, False, 0
    try:
        end = time.monotonic() + 30
        while time.monotonic() < end and not stable:
            n += 1
            ppm = os.path.join(rundir, "screen-%d.ppm" % n)
            c.screendump(ppm)
            fw, fh, fb = ppm_rgb(ppm)
            stable = fb == last
            last = fb
            time.sleep(1.0)
        pw, ph, pb = png_rgb(os.path.join(refdir, "screen.png"))
    except (RuntimeError, ValueError, OSError) as e:
        check("display: screendump of the display board", False, str(e))
        return
    check("display: the display board's screen settles (two screendumps alike)", stable,
          "%d dumps" % n)
    same = (fw, fh) == (pw, ph) and fb == pb
    diff = sum(1 for i in range(0, min(len(fb), len(pb)), 3) if fb[i:i + 3] != pb[i:i + 3])
    colours = len({pb[i:i + 3] for i in range(0, len(pb), 3)})
    check("display: the framebuffer (monitor screendump, %dx%d) equals the png backend's screen"
          % (fw, fh), same, "%d colours" % colours if same
          else "%d pixels differ; png %dx%d" % (diff, pw, ph))
    check("display: ... which shows the render (LUT 2: more than 64 colours)", colours > 64,
          "%d colours" % colours)


def compare(link, ref, refdir, outdir, got):
    """One check per reference file: present and byte-identical."""
    for f in ref:
        a = open(os.path.join(refdir, f), "rb").read()
        p = os.path.join(outdir, f)
        b = open(p, "rb").read() if os.path.exists(p) else None
        check("%s: %s equals the host's" % (link, f), a == b,
              "missing" if b is None else ("" if a == b else "differs (%d vs %d bytes)"
                                           % (len(b), len(a))))


def bauds_check(c):
    """The rates the emulated 16550 takes, as the boards read them back."""
    for name in ["board%d" % b for b in range(BOARDS)] + ["root"]:
        got = {m.group(1) + " " + m.group(2): m.group(3)
               for _, m in c.vms[name].grep(r"^vox: baud (\w+) (\d+) -> (\S+)")}
        ok = got and all((v == r.split()[1]) == (int(r.split()[1]) <= 115200)
                         for r, v in got.items())
        check("uart: %s reads back 50..115200 and refuses more" % name, bool(ok),
              ", ".join("%s->%s" % kv for kv in sorted(got.items())))


def rss_figures(c, t_end_128, t_end_512):
    """Each board's peak RSS (VmHWM) by the end of the 128^3 and the 512 phases."""
    figs = {}
    for b in range(BOARDS):
        lines = c.vms["board%d" % b].grep(r"^vox: rss board \d+ pid \d+ rss (\d+) kB hwm (\d+) kB")
        h128 = max([int(m.group(2)) for t, m in lines if t <= t_end_128] or [0])
        h512 = max([int(m.group(2)) for t, m in lines if t <= t_end_512] or [0])
        figs[b] = (h128, h512)
    return figs


def node_budget_kib(dims, board):
    """Two voxel sets of each of the board's nodes' slabs, two image planes (its own and
    one child's, view mode's 2 bytes a pixel) and 4 MiB, per node."""
    dx, dy, dz = dims
    n = BOARDS * CORES
    half = math.floor(math.sqrt((dx // 2) ** 2 + (dy // 2) ** 2 + (dz // 2) ** 2) + 0.55) + 1
    idd = 2 * half
    total = 0
    for k in range(CORES):
        s = board * CORES + k
        z0, z1 = s * dz // n, (s + 1) * dz // n
        total += 2 * dx * dy * (z1 - z0) + 2 * idd * idd * 2 + 4 * 1024 * 1024
    return total // 1024


class Console:
    """voxroot's menu console on the root board's /dev/vox/con, seen through pyte."""

    def __init__(self, port, timeout=30):
        import pyte
        self.screen = pyte.Screen(80, 24)
        self.stream = pyte.ByteStream(self.screen)
        end = time.monotonic() + timeout
        while True:
            try:
                self.sock = socket.create_connection(("127.0.0.1", port), 2)
                break
            except OSError:
                if time.monotonic() > end:
                    raise
                time.sleep(0.2)
        self.sock.settimeout(0.1)

    def pump(self):
        try:
            d = self.sock.recv(65536)
            if d:
                self.stream.feed(d)
        except socket.timeout:
            pass

    def text(self):
        return "\n".join(self.screen.display)

    def send(self, keys):
        self.sock.sendall(keys)

    def wait(self, pred, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            self.pump()
            if pred(self.text()):
                return time.monotonic()
        return None


def drill(c, con):
    """Power off board 2 during a render on the menu console; the root names it."""
    root = c.vms["root"]
    if not check("drill: the root board starts the menu console",
                 root.wait_for(r"^vox: drill begin", 120) is not None, c.logtail("root")):
        return
    ok = con.wait(lambda s: "F2 MAIN" in s, 20)
    if ok is None:
        con.send(b"\x0c")   # Ctrl-L: the whole screen again
        ok = con.wait(lambda s: "F2 MAIN" in s, 40)
    check("drill: the console draws its menus on /dev/vox/con", ok is not None, con.text()[-300:])
    con.send(b"L\r")
    con.wait(lambda s: "Phantom (" in s, 20)
    con.send(b"head\r")
    ok = con.wait(lambda s: "128x128x128" in s, 120)
    check("drill: Load Phantom head on the cluster", ok is not None, con.text())
    con.send(b"\x1b3")
    con.wait(lambda s: "-RENDER-" in s, 20)
    con.send(b"\r")
    ok = con.wait(lambda s: "Frame   0.0 ms" not in s, 60)
    check("drill: Render answers before the fault", ok is not None, con.text())
    n = BOARDS * CORES
    lost = 2 * CORES   # the first node of board 2, its parent on board 1
    z0 = lost * 128 // n
    want = "lost node %d (slices [%d,128))" % (lost + 1, z0)
    bound = (n - 1 + 2) * NODE_TIMEOUT_MS / 1000.0   # (height + 2) child timeouts
    con.send(b"\r")
    t0 = time.monotonic()
    c.power_off("board2")
    # the parent's merge.lost comes as a message window, then the render fails with it
    named = failed = None
    end = t0 + bound + 30
    while time.monotonic() < end and failed is None:
        con.pump()
        txt = con.text()
        if "render: " + want in txt:
            failed = time.monotonic()
        elif want in txt:
            named = named or time.monotonic()
            con.send(b" ")   # close the message window; the render's error follows
            con.wait(lambda s: False, 0.5)
    first = named or failed
    check("drill: board 2 powered off mid-render; the root names %s" % want, first is not None,
          con.text() if first is None else "after %.1f s" % (first - t0))
    if first:
        check("drill: ... within the bound of (height + 2) x %d ms = %.0f s"
              % (NODE_TIMEOUT_MS, bound), first - t0 <= bound, "%.1f s" % (first - t0))
    check("drill: the render fails with it (an error window, not a hang)", failed is not None,
          con.text() if failed is None else "after %.1f s" % (failed - t0))
    con.send(b" ")
    closed = con.wait(lambda s: "| Error" not in s, 10)
    check("drill: any key closes the error window", closed is not None, con.text())
    # a later render answers, whole, over the nodes the root still reaches (re-planned: the
    # nodes of boards 0 and 1, board 2's cut off behind its powered-off board)
    frame = lambda s: (re.findall(r"Frame\s+([0-9.]+) ms", s) or [""])[-1]
    before = frame(con.text())
    con.send(b"\x1b3")
    con.wait(lambda s: "-RENDER-" in s, 20)
    con.send(b"\r")
    again = con.wait(lambda s: "| Error" in s or frame(s) != before, 120)
    check("drill: a later Render answers over the boards left, without an error",
          again is not None and "| Error" not in con.text(), con.text())
    if "| Error" in con.text():
        con.send(b" ")
        con.wait(lambda s: "| Error" not in s, 10)
    # and a later command of another kind: COLOR, LUT 2 (the third entry)
    con.send(b"\x1b5")
    con.wait(lambda s: "-COLOR-" in s, 20)
    con.send(b"\x1b[B\x1b[B\r")
    later = con.wait(lambda s: "LUT     2" in s, 30)
    check("drill: a later command (COLOR, LUT 2) still gets its answer", later is not None,
          con.text())
    took = (first - t0) if first else None
    con.send(b" ")
    con.wait(lambda s: False, 2)
    con.send(b"@")
    m = root.wait_for(r"^vox: drill end (\d+)", bound + 60)
    check("drill: '@' quits the console, voxroot ends", m is not None, c.logtail("root"))
    return took


def run_variant(link, scripts, mri, ref, refdir, top):
    rundir = os.path.join(top, "build", "qemu", "test-" + link)
    shutil.rmtree(rundir, ignore_errors=True)
    os.makedirs(rundir)
    run = os.path.join(rundir, "run.sh")
    with open(run, "w") as f:
        f.write(run_script(link))
    out_tar = os.path.join(rundir, "out.tar")
    con_port = cluster.free_ports(1)[0] if link == "tcp" else None
    t_var = time.monotonic()
    with cluster.Cluster(link, rundir, BOARDS, CORES,
                         NODE_TIMEOUT_MS if link == "tcp" else UART_TIMEOUT_MS,
                         root_files=[(run, "/vox/run.sh"), (mri, "/out/mri.raw")]
                         + [(path, "/vox/%s.vox" % name) for name, path in scripts],
                         bauds=(50, 9600, 38400, 115200, 230400, 460800, 921600, 3000000)
                         if link == "uart" else (), display=DISPLAY and link == "tcp") as c:
        c.build()
        c.start_nodes()
        if c.display:
            c.start_display()
        root = c.start_root(out_tar, console_port=con_port, hold=True)
        # connected before voxroot draws: a chardev server without a client drops bytes
        con = Console(con_port) if con_port else None
        try:
            c.wait_ready()
        except RuntimeError as e:
            check("%s: every node board reports ready" % link, False, str(e))
            return
        ready = time.monotonic() - c.t_start
        check("%s: every node board reports ready" % link, True,
              "%.1f s after the first VM" % ready)
        if c.display:
            check("display: voxtfg on the display board's /dev/fb0 ready",
                  c.vms["display"].wait_for(r"^vox: display ready", 120) is not None,
                  c.logtail("display"))
        root.wait_for(r"^vox: root board held", 120)
        c.go()
        m = root.wait_for(r"^vox: first image (\d+)", 300) if link == "tcp" else None
        if link == "tcp" and check("tcp: first image at the root",
                                   m is not None and m[1].group(1) == "0", c.logtail("root")):
            # a figure, not a check: it is a speed goal (10 s) on a shared machine
            print("figure: first image %.1f s after the first VM's start (goal <= 10 s); "
                  "boards ready after %.1f s" % (m[0] - c.t_start, ready), flush=True)
        m = root.wait_for(r"^vox: session end (\d+)", 400)
        check("%s: %s on the cluster exit 0"
              % (link, " and ".join(v + ".vox" for v in VOLUMES[link])),
              m is not None and m[1].group(1) == "0", c.logtail("root"))
        t128 = m[0] if m else time.monotonic()
        if link == "uart":
            bauds_check(c)
        if c.display:
            display_check(c, refdir, rundir)
        if link == "tcp":
            m = root.wait_for(r"^vox: phase ct512 end (\d+)", 300)
            check("tcp: a 512x512x128 render on the cluster", m is not None and
                  m[1].group(1) == "0", c.logtail("root"))
            figs = rss_figures(c, t128, m[0] if m else time.monotonic())
            for b, (h128, h512) in sorted(figs.items()):
                for dims_, h, tag in (((128, 128, 128), h128, "128^3"),
                                      ((512, 512, 128), h512, "512x512x128")):
                    budget = node_budget_kib(dims_, b)
                    print("figure: rss board %d (%d nodes) peak %d kB during the %s renders; budget %d kB"
                          % (b, CORES, h, tag, budget), flush=True)
                    check("tcp: board %d RSS during %s <= its nodes' sets + planes + 4 MiB"
                          % (b, tag), 0 < h <= budget, "%d kB of %d kB" % (h, budget))
            drill(c, con)
        m = root.wait_for(r"powering off", 300)
        check("%s: the root board finishes and powers off" % link, m is not None,
              c.logtail("root"))
        root.proc.wait(60)
    check("%s: every VM stopped" % link, all(v.proc.poll() is not None for v in c.vms.values()))
    outdir = os.path.join(rundir, "out")
    try:
        got = cluster.read_tar(out_tar, outdir)
    except Exception as e:  # a tar cut short: say so, compare nothing
        check("%s: the root board's files arrive (tar over pci-serial)" % link, False, str(e))
        return
    check("%s: the root board's files arrive (tar over pci-serial)" % link, True,
          "%d files, %d bytes" % (len(got), os.path.getsize(out_tar)))
    compare(link, [f for f in ref if f.split("-")[0] in VOLUMES[link]], refdir, outdir, got)
    print("figure: %s variant %.0f s" % (link, time.monotonic() - t_var), flush=True)


# The GPIO check (board/qemu/gpio.sh, gpio.conf): the consumer name and direction gpioinfo
# would show for each configured line of the PL061, and the programs' own toggle counters
# for a 16-slice acquisition of 2 steps a slice followed by 3 renders.
GPIO_LINES = {0: ("voxproc-busy", "output"), 1: ("voxproc-busy", "output"),
              2: ("voxproc-step", "output"), 3: ("voxproc-dir", "output active-low"),
              4: ("voxproc-button", "input")}
GPIO_SLICES, GPIO_STEPS, GPIO_RENDERS = 16, 2, 3


def gcheck(name, ok, detail=""):
    """check(), its detail said only when it fails."""
    return check(name, ok, "" if ok else detail)


def gpio_variant(top):
    """One emulated board: voxtfg and voxnode on the PL061 through libgpiod, voxroot
    acquiring a volume through them; the lines as the kernel reports them, the counters."""
    rundir = os.path.join(top, "build", "qemu", "test-gpio")
    shutil.rmtree(rundir, ignore_errors=True)
    os.makedirs(rundir)
    here = os.path.dirname(os.path.abspath(__file__))
    c = cluster.Cluster("tcp", rundir, boards=1, cores=1)
    with c:
        img = os.path.join(rundir, "gpio.cpio.gz")
        subprocess.run([os.path.join(here, "initramfs.sh"), img, cluster.CACHE, "kernel-cloud",
                        cluster.BIN, "gpio", "%s=/etc/voxproc/gpio.conf"
                        % os.path.join(here, "gpio.conf"),
                        "%s=/vox/gpio.sh" % os.path.join(here, "gpio.sh")], check=True)
        vm = c._qemu("gpio", img, 384, [], [])
        done = vm.wait_for(r"^vox: gpio end", 300)
        gcheck("gpio: the board's check ran to its end", done is not None, c.logtail("gpio"))
        info = {int(m.group(1)): m.group(2).strip()
                for _, m in vm.grep(r"^vox: gpioinfo line (\d+): (.*)$")}
        chip = vm.grep(r"^vox: gpioinfo chip gpiochip0 \[(.*)\] (\d+) lines")
        gcheck("gpio: gpiochip0 is the PL061 (9030000.pl061, 8 lines)",
              bool(chip) and chip[0][1].group(1) == "9030000.pl061" and
              chip[0][1].group(2) == "8", c.logtail("gpio"))
        gcheck("gpio: the chip was read while the volume was acquired",
              bool(vm.grep(r"^vox: gpio info taken while voxroot ran")), c.logtail("gpio"))
        for line, (consumer, direction) in sorted(GPIO_LINES.items()):
            want = '"%s" %s' % (consumer, direction)
            gcheck("gpio: line %d shows %s" % (line, want), info.get(line) == want,
                  "gpioinfo said %r" % info.get(line))
        unused = [n for n in range(5, 8) if not info.get(n, "").startswith("unused")]
        gcheck("gpio: lines 5..7 unused", not unused, "%r" % [info.get(n) for n in unused])
        for prog in ("root", "voxnode", "voxtfg"):
            m = vm.grep(r"^vox: gpio %s exited (\d+)" % prog)
            gcheck("gpio: %s exits 0" % prog, bool(m) and m[0][1].group(1) == "0",
                  c.logtail("gpio", 20))
        tfg = "\n".join(m.group(1) for _, m in vm.grep(r"^vox: gpio tfg: (.*)$"))
        node = "\n".join(m.group(1) for _, m in vm.grep(r"^vox: gpio node: (.*)$"))
        moves = GPIO_SLICES - 1
        want_tfg = ["snapshots %d " % GPIO_SLICES, "moves %d " % GPIO_SLICES,
                    "steps %d" % (2 * moves * GPIO_STEPS),
                    "gpio busy: %d toggles" % (2 * GPIO_SLICES),
                    "gpio step: %d toggles" % (4 * moves * GPIO_STEPS),
                    "gpio dir: 2 toggles"]
        missing = [w for w in want_tfg if w not in tfg]
        gcheck("gpio: voxtfg --stats match the %d slices grabbed (%s)"
              % (GPIO_SLICES, "; ".join(want_tfg)), not missing, tfg.replace("\n", " | "))
        want_node = "gpio busy: %d toggles" % (2 * GPIO_RENDERS)
        gcheck("gpio: voxnode --stats: %s for %d renders" % (want_node, GPIO_RENDERS),
              want_node in node, node.replace("\n", " | "))
        vm.wait_for(r"powering off", 60)


def on_signal(signum, frame):
    raise SystemExit(128 + signum)


def main():
    signal.signal(signal.SIGTERM, on_signal)
    host_bin = os.path.abspath(sys.argv[1])
    links = sys.argv[2:] or ["uart", "tcp", "gpio"]
    top = cluster.TOP
    t0 = time.monotonic()
    work = os.path.join(top, "build", "qemu", "test")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    mri = os.path.join(work, "mri.raw")
    try:
        dims = nifti_to_raw(NIFTI, mri)
        check("real volume: %s as %dx%dx%d 8-bit" % ((os.path.basename(NIFTI),) + dims), True)
        scripts = []
        for name, text in session_scripts(dims).items():
            scripts.append((name, os.path.join(work, name + ".vox")))
            with open(scripts[-1][1], "w") as f:
                f.write(text)
        if "gpio" in links:
            gpio_variant(top)
        links = [v for v in links if v != "gpio"]
        refdir = os.path.join(work, "ref")
        ref = host_reference(host_bin, scripts, mri, refdir) if links else None
        if not DISPLAY:
            print("note: no display board (no voxtfg in %s)" % cluster.BIN, flush=True)
        if ref and links:
            for link in links:
                run_variant(link, scripts, mri, ref, refdir, top)
    except SystemExit:
        check("run interrupted", False)
        raise
    except Exception as e:
        check("qemu-test harness", False, "%s: %s" % (type(e).__name__, e))
    finally:
        print("qemu-test: %.0f s" % (time.monotonic() - t0))
        print("%d passed, %d failed" % (results["passed"], results["failed"]), flush=True)
        if os.environ.get("VOX_RESULTS"):
            with open(os.environ["VOX_RESULTS"], "a") as f:
                f.write("%d %d\n" % (results["passed"], results["failed"]))
    return 1 if results["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
