#!/usr/bin/python3
"""pty_screen.py - what a VT100 terminal shows after the bytes in a file.

An independent terminal emulator (Debian's python3-pyte) for the console
tests, so they assert what a user would see rather than the program's
own screen model.  Usage: pty_screen.py FILE ROWS COLS.  Prints ROWS lines
of text, then ROWS lines marking each cell drawn in reverse video with 'R'
(else '.'), then "cursor ROW COL VISIBLE".
"""
import sys

import pyte


def main():
    path, rows, cols = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    screen = pyte.Screen(cols, rows)
    stream = pyte.ByteStream(screen)
    with open(path, "rb") as f:
        stream.feed(f.read())
    for line in screen.display:
        print(line)
    for r in range(rows):
        row = screen.buffer[r]
        print("".join("R" if row[c].reverse else "." for c in range(cols)))
    print("cursor %d %d %d" % (screen.cursor.y, screen.cursor.x,
                               0 if screen.cursor.hidden else 1))


if __name__ == "__main__":
    main()
