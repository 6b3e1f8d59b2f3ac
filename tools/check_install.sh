#!/bin/bash
# make install / make uninstall into a temporary DESTDIR, checked file by file:
# exactly the expected files, their modes, stripped programs (readelf: no
# .symtab, no .debug_*), units written with the installed paths, man pages
# that groff formats without a warning, an edited cluster.conf kept by a second
# install and by uninstall, and nothing left after uninstall.
#   tools/check_install.sh [CROSS=PREFIX-]...   one run per configuration (host
#                                               when none is given)
# Prints "N passed, N failed"; appends "passed failed" to $VOX_RESULTS if set.
set -u
cd "$(dirname "$0")/.."

passed=0
failed=0
check() { # check WHAT COMMAND...: one counted check
	local what=$1
	shift
	if "$@"; then
		passed=$((passed + 1))
	else
		failed=$((failed + 1))
		echo "FAIL $what" >&2
	fi
}

PREFIX=/usr/local
# every program the Makefile builds is installed (its PROGRAMS line is the one list)
PROGRAMS=$(sed -n 's/^PROGRAMS *:= *//p' Makefile)
[ -n "$PROGRAMS" ] || { echo "check_install: no PROGRAMS line in the Makefile" >&2; exit 1; }
MAN="man1/voxrender.1 man1/voxfilter.1 man1/voxroot.1 man5/voxproc-cluster.5 man8/voxnode.8"
UNITS="voxnode.service voxroot@.service"
if grep -q '^voxtfg_MAIN' Makefile; then
	MAN="$MAN man8/voxtfg.8"
	UNITS="$UNITS voxtfg.service"
fi

expected() { # the files install must put under DESTDIR, sorted
	{
		for p in $PROGRAMS voxproc-uarts; do echo "$PREFIX/bin/$p"; done
		for m in $MAN; do echo "$PREFIX/share/man/$m"; done
		for u in $UNITS; do echo "$PREFIX/lib/systemd/system/$u"; done
		echo /etc/udev/rules.d/60-voxproc-uart.rules
		echo "$PREFIX/lib/sysusers.d/voxproc.conf"
		echo /etc/voxproc/cluster.conf
		echo /etc/voxproc/cluster.conf.example
	} | sort
}

listing() { # the files and links under $1, relative, sorted
	(cd "$1" && find . \( -type f -o -type l \) | sed 's|^\.||' | sort)
}

mode_is() { # mode_is FILE MODE
	[ "$(stat -c %a "$1")" = "$2" ] || { echo "$1: mode $(stat -c %a "$1"), not $2" >&2; return 1; }
}

stripped() { # an ELF program without symbol table and debug sections
	local s
	s=$(readelf -S -W "$1" 2>/dev/null) || { echo "$1: not ELF" >&2; return 1; }
	if grep -qE '\.symtab|\.debug_' <<<"$s"; then
		echo "$1: not stripped" >&2
		return 1
	fi
}

unit_ok() { # no placeholder left; ExecStart names an installed program
	local f=$1 d=$2 exe
	if grep -q '@[A-Z]*@' "$f"; then echo "$f: placeholder left" >&2; return 1; fi
	exe=$(sed -n 's/^ExecStart=\([^ ]*\).*/\1/p' "$f")
	case $exe in "$PREFIX"/bin/*) ;; *) echo "$f: ExecStart $exe" >&2; return 1 ;; esac
	[ -x "$d$exe" ] || { echo "$f: $exe not installed" >&2; return 1; }
}

man_ok() { # groff formats it with every warning on, and says nothing
	local out
	out=$(groff -man -Tutf8 -ww -z "$1" 2>&1) && [ -z "$out" ] || { echo "$1: $out" >&2; return 1; }
}

run_one() { # run_one [CROSS=...]
	local d cross=${1:-} log f
	d=$(mktemp -d)
	log=$(mktemp)
	echo "== install ${cross:-host} into $d"
	check "make install ${cross}" make --no-print-directory -s install DESTDIR="$d" $cross >"$log" 2>&1 ||
		cat "$log"
	check "installed files are exactly the expected ones" diff <(expected) <(listing "$d")
	for p in $PROGRAMS; do
		check "$p mode 755" mode_is "$d$PREFIX/bin/$p" 755
		check "$p stripped" stripped "$d$PREFIX/bin/$p"
		[ -z "$cross" ] && check "$p --help runs stripped" "$d$PREFIX/bin/$p" --help >/dev/null
	done
	check "voxproc-uarts mode 755" mode_is "$d$PREFIX/bin/voxproc-uarts" 755
	for m in $MAN; do
		check "$m mode 644" mode_is "$d$PREFIX/share/man/$m" 644
		check "$m formats cleanly" man_ok "$d$PREFIX/share/man/$m"
	done
	for u in $UNITS; do
		f="$d$PREFIX/lib/systemd/system/$u"
		check "$u mode 644" mode_is "$f" 644
		check "$u names installed paths" unit_ok "$f" "$d"
	done
	for f in /etc/udev/rules.d/60-voxproc-uart.rules /etc/voxproc/cluster.conf \
		/etc/voxproc/cluster.conf.example; do
		check "$f mode 644" mode_is "$d$f" 644
	done
	check "cluster.conf is the example" cmp -s board/rpi/cluster.conf "$d/etc/voxproc/cluster.conf"

	# An edited cluster file survives a second install and the uninstall.
	echo "# edited" >>"$d/etc/voxproc/cluster.conf"
	check "second install" make --no-print-directory -s install DESTDIR="$d" $cross >"$log" 2>&1
	check "second install keeps the edited cluster.conf" grep -q '^# edited' "$d/etc/voxproc/cluster.conf"
	check "uninstall" make --no-print-directory -s uninstall DESTDIR="$d" $cross >"$log" 2>&1
	check "uninstall says it kept the edited cluster.conf" grep -q 'kept .*cluster.conf (edited)' "$log"
	check "uninstall leaves only the edited cluster.conf" \
		diff <(echo /etc/voxproc/cluster.conf) <(listing "$d")

	# Untouched, uninstall removes everything install put, /etc/voxproc included.
	rm -rf "$d"
	mkdir -p "$d"
	make --no-print-directory -s install DESTDIR="$d" $cross >"$log" 2>&1
	check "uninstall after install" make --no-print-directory -s uninstall DESTDIR="$d" $cross >"$log" 2>&1
	check "uninstall leaves no file" diff /dev/null <(listing "$d")
	check "uninstall removes /etc/voxproc" test ! -e "$d/etc/voxproc"
	rm -rf "$d" "$log"
}

if [ $# -eq 0 ]; then
	run_one
else
	for c in "$@"; do
		case $c in
		host) run_one ;;
		CROSS=*) run_one "$c" ;;
		*) echo "check_install: unknown configuration '$c' (host or CROSS=PREFIX-)" >&2; exit 2 ;;
		esac
	done
fi
[ -n "${VOX_RESULTS:-}" ] && echo "$passed $failed" >>"$VOX_RESULTS"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
