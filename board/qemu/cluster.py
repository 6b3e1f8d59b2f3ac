#!/usr/bin/env python3
"""An emulated voxproc cluster: qemu-system-aarch64 -M virt boards on this machine.

Node boards 0..B-1 of C cores (C vCPUs each, so the in-board pairs are used) in
a pipeline, and the root controller on a board of its own, joined point to
point as the cluster file says:

  uart  one pci-serial per hop, over a chardev socket on 127.0.0.1: the
        downstream board's QEMU listens, the upstream board's connects.
        Inside, /dev/vox/up is a board's link to its parent, /dev/vox/down
        the one to its child (the root board's to board 0).
  tcp   one virtio-net socket netdev per hop (the downstream QEMU listens on
        127.0.0.1:P, the upstream one connects): a two-host Ethernet segment
        169.254.S.0/24 per hop S = b + 1 above board b, board b at
        169.254.S.2, its parent at 169.254.S.1.  Nothing else is on these
        segments: the boards' network is invisible to this machine.

No bridge, tap, binfmt or other state of this machine is touched; QEMU gets
-nodefaults (no user-mode NIC).  Every VM dies with this process
(PR_SET_PDEATHSIG) and is stopped by pid on every way out.

  board/qemu/cluster.py [--link uart|tcp] [--boards B] [--cores C]
      boots the cluster with the root board's console on this terminal: the
      voxroot menu console (docs/root.md) on the root board's ttyAMA0 working
      on the emulated boards; '@' quits it and everything is torn down.
The library part (class Cluster) is what board/qemu/test.py drives.
"""
import argparse
import ctypes
import os
import queue
import re
import shutil
import signal
import socket
import subprocess
import sys
import tarfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.dirname(os.path.dirname(HERE))
CACHE = os.path.join(TOP, "build", "qemu", "cache")
BIN = os.path.join(TOP, "build", "aarch64-linux-gnu-release", "bin")   # make cross
PORT = 7000          # tcp: core k of a board listens on 169.254.S.2:PORT+k
DISPLAY_NET = 10     # the display board's segment with the root: 169.254.10.0/24
DISPLAY_ADDR = "169.254.%d.2:7100" % DISPLAY_NET
BAUD = 115200        # uart: the fastest rate the guest's 8250 driver sets on pci-serial
SLOT_UP, SLOT_DOWN, SLOT_OUT, SLOT_CON = 0x10, 0x11, 0x12, 0x13


def die_with_parent():
    """In the child before exec: SIGKILL when this process goes, however it goes."""
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


def free_ports(n):
    """n distinct TCP ports on 127.0.0.1 the kernel had free a moment ago."""
    socks, ports = [], []
    for _ in range(n):
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        socks.append(s)
        ports.append(s.getsockname()[1])
    for s in socks:
        s.close()
    return ports


def listening(port):
    """Is something listening on 127.0.0.1:port (from /proc/net/tcp, not by connecting)?"""
    want = ":%04X" % port
    with open("/proc/net/tcp") as f:
        for line in f.readlines()[1:]:
            w = line.split()
            if w[1].endswith(want) and w[3] == "0A":
                return True
    return False


# A tree whose cluster files know `key FILE` (link/auth.h) gets one: a fresh random
# key per run, in every board's image at KEY_PATH, mode 0600.
AUTH = os.path.exists(os.path.join(TOP, "firmware", "link", "auth.h"))
KEY_PATH = "/etc/voxproc/cluster.key"


def cluster_file(link, boards, cores, key=AUTH):
    """The one cluster file of every board and the root (docs/cluster.md)."""
    lines = ["# emulated boards (board/qemu/cluster.py), %s links" % link, "topology pipeline"]
    if key:
        lines.append("key %s" % KEY_PATH)
    for b in range(boards):
        if link == "tcp":
            lines.append("board %d cores %d link tcp 169.254.%d.2:%d" % (b, cores, b + 1, PORT))
        else:
            lines.append("board %d cores %d link uart /dev/vox/up %d from /dev/vox/down"
                         % (b, cores, BAUD))
    return "\n".join(lines) + "\n"


def mac(board, end):
    """The MAC of board's NIC towards its parent (end 2) or its child (end 1)."""
    return "52:54:00:00:%02x:%02x" % (board + 1, end)


class VM:
    """One qemu-system-aarch64 process, its console read line by line."""

    def __init__(self, name, argv, logpath, interactive=False, stdin=False):
        self.name = name
        self.lines = []          # (monotonic time, text)
        self.cond = threading.Condition()
        self.log = open(logpath, "w")
        self.t0 = time.monotonic()
        kw = {} if interactive else {"stdin": subprocess.PIPE if stdin else subprocess.DEVNULL,
                                     "stdout": subprocess.PIPE,
                                     "stderr": subprocess.STDOUT}
        self.proc = subprocess.Popen(argv, preexec_fn=die_with_parent, **kw)
        self.reader = None
        if not interactive:
            self.reader = threading.Thread(target=self._read, daemon=True)
            self.reader.start()

    def _read(self):
        for raw in iter(self.proc.stdout.readline, b""):
            text = raw.decode("utf-8", "replace").rstrip("\r\n")
            now = time.monotonic()
            with self.cond:
                self.lines.append((now, text))
                self.cond.notify_all()
            self.log.write("%8.3f %s\n" % (now - self.t0, text))
            self.log.flush()
        with self.cond:
            self.cond.notify_all()

    def wait_for(self, pattern, timeout):
        """(time, match) of the first console line matching pattern, or None."""
        rx = re.compile(pattern)
        end = time.monotonic() + timeout
        seen = 0
        with self.cond:
            while True:
                for t, text in self.lines[seen:]:
                    m = rx.search(text)
                    if m:
                        return t, m
                seen = len(self.lines)
                left = end - time.monotonic()
                if left <= 0 or (self.proc.poll() is not None and
                                 (self.reader is None or not self.reader.is_alive())):
                    return None
                self.cond.wait(min(left, 0.5))

    def grep(self, pattern):
        rx = re.compile(pattern)
        with self.cond:
            return [(t, m) for t, text in self.lines for m in [rx.search(text)] if m]

    def stop(self, grace=5.0):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(grace)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if self.reader:
            self.reader.join(5)
        self.log.close()


class Cluster:
    """B node boards and a root board; start(), then stop() (always: use `with`)."""

    def __init__(self, link, rundir, boards=3, cores=2, node_timeout_ms=4000, root_files=(),
                 bauds=(), interactive=False, node_mem=256, root_mem=384,
                 display=False):
        self.link, self.rundir, self.boards, self.cores = link, rundir, boards, cores
        self.node_timeout_ms = node_timeout_ms
        self.root_files = list(root_files)
        self.bauds = list(bauds)
        self.interactive = interactive
        self.node_mem, self.root_mem = node_mem, root_mem
        self.display = display
        self.display_port = free_ports(1)[0] if display else None
        self.vms = {}
        self.t_start = None
        os.makedirs(rundir, exist_ok=True)
        self.conf = os.path.join(rundir, "cluster.conf")
        with open(self.conf, "w") as f:
            f.write(cluster_file(link, boards, cores))
        self.files = ["%s=/etc/voxproc/cluster.conf" % self.conf]
        if AUTH:
            keyfile = os.path.join(rundir, "cluster.key")
            fd = os.open(keyfile, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
            os.write(fd, os.urandom(32).hex().encode() + b"\n")
            os.close(fd)
            self.files.append("%s=%s" % (keyfile, KEY_PATH))
        self.ports = free_ports(boards)   # hop b: the socket above board b
        self.kernel = self._find("kernel-cloud", "boot/vmlinuz-*")

    @staticmethod
    def _find(pkg, pattern):
        import glob
        hits = sorted(glob.glob(os.path.join(CACHE, pkg, pattern)))
        if not hits:
            raise RuntimeError("%s not fetched: run board/qemu/fetch.sh %s" % (pkg, CACHE))
        return hits[-1]

    def build(self):
        """One initramfs per role: node (voxnode), root (voxroot + its files) and, with a
        display, display (voxtfg, the generic kernel's DRM modules)."""
        self.node_img = os.path.join(self.rundir, "node.cpio.gz")
        self.root_img = os.path.join(self.rundir, "root.cpio.gz")
        ib = os.path.join(HERE, "initramfs.sh")
        subprocess.run([ib, self.node_img, CACHE, "kernel-cloud", BIN, "node"] + self.files,
                       check=True)
        subprocess.run([ib, self.root_img, CACHE, "kernel-cloud", BIN, "root"] + self.files
                       + ["%s=%s" % (src, dest) for src, dest in self.root_files], check=True)
        if self.display:
            self.display_img = os.path.join(self.rundir, "display.cpio.gz")
            self.display_kernel = self._find("kernel-generic", "boot/vmlinuz-*")
            subprocess.run([ib, self.display_img, CACHE, "kernel-generic", BIN, "display"]
                           + self.files, check=True)

    def start_display(self):
        """Boot the display board: virtio-gpu (/dev/fb0, 1280x800x32), voxtfg on fbdev,
        reached by the root board over its own segment (the QEMU here listens)."""
        m = "52:54:00:00:%02x:02" % DISPLAY_NET
        devs = ["-device", "virtio-gpu-pci,romfile=",
                "-netdev", "socket,id=disp,listen=127.0.0.1:%d" % self.display_port,
                "-device", "virtio-net-pci,netdev=disp,mac=%s,addr=0x8,romfile=" % m]
        append = ["vox.net=%s,%s/24" % (m, DISPLAY_ADDR.split(":")[0]), "vox.listen=" + DISPLAY_ADDR,
                  "vt.global_cursor_default=0"]
        vm = self._qemu("display", self.display_img, 256, append, devs, kernel=self.display_kernel)
        end = time.monotonic() + 10
        while not listening(self.display_port):
            if time.monotonic() > end or vm.proc.poll() is not None:
                raise RuntimeError("display: QEMU does not listen (%s)" % self.logtail("display"))
            time.sleep(0.05)
        return vm

    def screendump(self, path):
        """What the display board shows, as a PPM: the monitor's screendump."""
        self._monitor("display", "screendump %s" % path)
        end = time.monotonic() + 20
        while time.monotonic() < end:
            if os.path.exists(path) and os.path.getsize(path) >= 1280 * 800 * 3:
                return path
            time.sleep(0.1)
        raise RuntimeError("screendump %s: no picture" % path)

    def _qemu(self, name, img, mem, append, devs, interactive=False, stdin=False, kernel=None):
        mon = os.path.join(self.rundir, name + ".mon")
        argv = ["qemu-system-aarch64", "-M", "virt", "-cpu", "cortex-a72", "-smp", str(self.cores),
                "-m", str(mem), "-nodefaults", "-display", "none", "-no-reboot",
                "-kernel", kernel or self.kernel, "-initrd", img,
                "-append", "console=ttyAMA0 rdinit=/init quiet " + " ".join(append),
                "-serial", "stdio", "-monitor", "unix:%s,server=on,wait=off" % mon] + devs
        vm = VM(name, argv, os.path.join(self.rundir, name + ".log"), interactive, stdin)
        vm.monitor = mon
        self.vms[name] = vm
        return vm

    def _hop_devs(self, hop, end, board):
        """QEMU options and cmdline words for hop `hop` (above board `hop`) at one end:
        end 'down' is the board below (it listens), 'up' the board or root above."""
        port = self.ports[hop]
        if self.link == "uart":
            cid = "hop%d" % hop
            slot = SLOT_UP if end == "down" else SLOT_DOWN
            srv = ",server=on,wait=off" if end == "down" else ""
            return (["-chardev", "socket,id=%s,host=127.0.0.1,port=%d%s" % (cid, port, srv),
                     "-device", "pci-serial,chardev=%s,addr=0x%x" % (cid, slot)],
                    ["vox.tty=%x,%s" % (slot, "up" if end == "down" else "down")])
        nid = "hop%d" % hop
        sock = ("listen=127.0.0.1:%d" if end == "down" else "connect=127.0.0.1:%d") % port
        m = mac(hop, 2 if end == "down" else 1)
        return (["-netdev", "socket,id=%s,%s" % (nid, sock),
                 "-device", "virtio-net-pci,netdev=%s,mac=%s,addr=0x%x,romfile="
                 % (nid, m, 8 if end == "down" else 9)],
                ["vox.net=%s,169.254.%d.%d/24" % (m, hop + 1, 2 if end == "down" else 1)])

    def _board_args(self, b):
        devs, append = [], ["vox.board=%d" % b, "vox.timeout=%d" % self.node_timeout_ms]
        for hop, end in [(b, "down")] + ([(b + 1, "up")] if b + 1 < self.boards else []):
            d, a = self._hop_devs(hop, end, b)
            devs += d
            append += a
        if self.bauds:
            append.append("vox.bauds=" + ",".join(str(r) for r in self.bauds))
        return devs, append

    def start_nodes(self):
        """Boot the node boards, last first: each one's QEMU listens before the next
        connects (wait_ready() waits for their voxnodes)."""
        self.t_start = time.monotonic()
        for b in reversed(range(self.boards)):
            devs, append = self._board_args(b)
            self._qemu("board%d" % b, self.node_img, self.node_mem, append, devs)
            end = time.monotonic() + 10
            while not listening(self.ports[b]):
                if time.monotonic() > end or self.vms["board%d" % b].proc.poll() is not None:
                    raise RuntimeError("board %d: QEMU does not listen on 127.0.0.1:%d (%s)"
                                       % (b, self.ports[b], self.logtail("board%d" % b)))
                time.sleep(0.05)

    def wait_ready(self, ready_timeout=120):
        for b in range(self.boards):
            if not self.vms["board%d" % b].wait_for(r"^vox: board %d ready" % b, ready_timeout):
                raise RuntimeError("board %d not ready within %d s: %s"
                                   % (b, ready_timeout, self.logtail("board%d" % b)))

    def start_root(self, out_path, console_port=None, hold=False):
        """Boot the root board: it runs /vox/run.sh and sends /out back as a tar into
        out_path (a pci-serial whose chardev is that file).  console_port: one more
        pci-serial, /dev/vox/con, listening on 127.0.0.1:console_port (a terminal for
        voxroot --tty).  hold: the board waits for a line on its console (go()) before
        run.sh, so that it can boot while the node boards do."""
        devs, append = self._hop_devs(0, "up", -1)
        devs += ["-chardev", "file,id=out,path=%s" % out_path,
                 "-device", "pci-serial,chardev=out,addr=0x%x" % SLOT_OUT]
        append.append("vox.tty=%x,out" % SLOT_OUT)
        if console_port:
            devs += ["-chardev", "socket,id=con,host=127.0.0.1,port=%d,server=on,wait=off"
                     % console_port, "-device", "pci-serial,chardev=con,addr=0x%x" % SLOT_CON]
            append.append("vox.tty=%x,con" % SLOT_CON)
        if hold:
            append.append("vox.hold=1")
        if self.display:
            m = "52:54:00:00:%02x:01" % DISPLAY_NET
            devs += ["-netdev", "socket,id=disp,connect=127.0.0.1:%d" % self.display_port,
                     "-device", "virtio-net-pci,netdev=disp,mac=%s,addr=0xa,romfile=" % m]
            append.append("vox.net=%s,169.254.%d.1/24" % (m, DISPLAY_NET))
        if self.bauds:
            append.append("vox.bauds=" + ",".join(str(r) for r in self.bauds))
        return self._qemu("root", self.root_img, self.root_mem, append, devs,
                          self.interactive, hold)

    def go(self):
        """Let a held root board run its run.sh."""
        vm = self.vms["root"]
        vm.proc.stdin.write(b"go\n")
        vm.proc.stdin.flush()

    def _monitor(self, name, command):
        """One command on a VM's monitor socket (the answer is not read back)."""
        s = socket.socket(socket.AF_UNIX)
        s.settimeout(5)
        s.connect(self.vms[name].monitor)
        s.sendall(command.encode() + b"\n")
        try:
            end = time.monotonic() + 3
            while time.monotonic() < end and s.recv(4096):
                pass
        except OSError:
            pass
        s.close()

    def power_off(self, name):
        """Pull the plug on one board: QEMU's monitor `quit` on its socket."""
        self._monitor(name, "quit")
        self.vms[name].proc.wait(10)

    def logtail(self, name, n=8):
        vm = self.vms.get(name)
        if not vm:
            return "not started"
        with vm.cond:
            return " | ".join(t for _, t in vm.lines[-n:]) or "no console output"

    def stop(self):
        for vm in self.vms.values():
            vm.stop()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
        return False


def read_tar(path, dest):
    """Unpack what the root board sent; returns the names of the regular files."""
    os.makedirs(dest, exist_ok=True)
    with tarfile.open(path) as t:
        members = [m for m in t.getmembers() if m.isfile() and "/" not in m.name.lstrip("./")]
        t.extractall(dest, members)
    return sorted(m.name.lstrip("./") for m in members)


def on_signal(signum, frame):
    raise SystemExit(128 + signum)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--link", choices=("uart", "tcp"), default="tcp")
    ap.add_argument("--boards", type=int, default=3)
    ap.add_argument("--cores", type=int, default=2)
    args = ap.parse_args()
    signal.signal(signal.SIGTERM, on_signal)
    rundir = os.path.join(TOP, "build", "qemu", "cluster-" + args.link)
    shutil.rmtree(rundir, ignore_errors=True)
    os.makedirs(rundir)
    run = os.path.join(rundir, "run.sh")
    with open(run, "w") as f:
        f.write("stty rows 24 cols 80 2>/dev/null\n"
                "TERM=vt100 voxroot --cluster-file /etc/voxproc/cluster.conf --tty /dev/ttyAMA0\n")
    with Cluster(args.link, rundir, args.boards, args.cores, root_files=[(run, "/vox/run.sh")],
                 interactive=True) as c:
        c.build()
        print("qemu-cluster: booting %d node boards of %d cores (%s links); logs in %s"
              % (args.boards, args.cores, args.link, rundir), flush=True)
        c.start_nodes()
        c.wait_ready()
        print("qemu-cluster: boards ready; the root board's console follows ('@' quits)",
              flush=True)
        root = c.start_root(os.path.join(rundir, "out.tar"))
        root.proc.wait()
    print("qemu-cluster: every board stopped")


if __name__ == "__main__":
    main()
