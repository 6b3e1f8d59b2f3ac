/*
 * console.h - test helper: voxroot's menu console driven through a pty
 * with the key sequences a real terminal sends, its screen read back
 * through an independent terminal emulator (Debian's python3-pyte, in
 * tests/support/pty_screen.py), not the console's own screen model.
 *
 * The console is the voxroot program (`voxroot --tty PATH`), in a forked
 * child on the pty's slave side; the test is the terminal on the master
 * side and keeps every byte the console wrote in a file for the emulator.
 * Every helper fails the running cmocka test on error.  One console at a
 * time per test program (con_teardown kills the running one).
 */
#ifndef VOX_TEST_CONSOLE_H
#define VOX_TEST_CONSOLE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include <sys/types.h>
#include <termios.h>

#include "fixture.h"

#define CON_ROWS 24
#define CON_COLS 80
#define CON_QUIET_MS 150          /* a key is done when the console has sent nothing for this long */
#define CON_PYTHON "/usr/bin/python3"   /* Debian's, where python3-pyte lives */

/* Keys as a terminal sends them. */
#define K_UP     "\033[A"
#define K_DOWN   "\033[B"
#define K_RIGHT  "\033[C"
#define K_LEFT   "\033[D"
#define K_F3     "\033[13~"   /* VT220/xterm */
#define K_F4     "\033OS"     /* xterm PF4 */
#define K_F2_LNX "\033[[B"    /* Linux console */
#define K_F6     "\033[17~"
#define K_F7     "\033[18~"
#define K_F9     "\033[20~"
#define K_F10    "\033[21~"
#define K_PGUP   "\033[5~"
#define K_ESC    "\033"
#define K_RET    "\r"

struct con {
	int master;
	int slave;            /* the test's own view of the line: its settings */
	pid_t pid;
	char capture[PATH_LEN];
	FILE *out;
	size_t total;         /* bytes the console has written */
	size_t last;          /* of which after the last key */
	struct termios before;
};

struct con_screen {
	char text[CON_ROWS][CON_COLS + 2];
	char rev[CON_ROWS][CON_COLS + 2];
	int crow, ccol, cvisible;
};

/* Milliseconds of CLOCK_MONOTONIC. */
long con_now_ms(void);

/* A cmocka teardown: kill the console of a test that failed, then fx_teardown. */
int con_teardown(void **state);

/*
 * Start voxroot's console on a new pty in the test directory, with @extra
 * arguments (NULL-ended; NULL: none), and read its first screen.
 */
void con_start_with(void **state, struct con *s, const char *const *extra);
void con_start(void **state, struct con *s);

/* Read what the console sends until it is quiet (bounded); returns the bytes read. */
size_t con_drain(struct con *s);

/* Send @keys (one key or several), then wait until the console is done; returns its bytes. */
size_t con_press(struct con *s, const char *keys);

/* Type @text as single keys. */
void con_type(struct con *s, const char *text);

/* The console's exit status, waiting a bounded time (then it is killed: a failure). */
int con_wait(struct con *s);

/* Kill the console if it still runs and close the pty. */
void con_end(struct con *s);

/* What the terminal shows now, through pyte; print it (for a failure's message). */
void con_screen_read(const struct con *s, struct con_screen *sc);
void con_screen_print(const struct con_screen *sc);

/* The row showing @text, or -1. */
int con_screen_find(const struct con_screen *sc, const char *text);

/* @text is on the screen with every one of its cells in reverse video (the highlight). */
bool con_highlighted(const struct con_screen *sc, const char *text);

/* The image's ASCII preview fills the menu's box: some cell of the ramp is not blank. */
bool con_image_drawn(const struct con_screen *sc);

/*
 * The screen comes to show @text / stops showing it / highlights it / draws
 * an image, within a bounded time (a loaded machine is slow), else the
 * test fails showing the screen.
 */
void con_assert_shows(struct con *s, const char *text);
void con_assert_not_shown(struct con *s, const char *text);
void con_assert_highlighted(struct con *s, const char *text);
void con_assert_image_drawn(struct con *s);

/* The console has written @bytes at some point of the session. */
bool con_captured_has(const struct con *s, const char *bytes);

/* Press @keys (a quit), expect exit status 0 and the line's settings as before the start. */
void con_quit_and_expect_restored(struct con *s, const char *keys);

/* Load the built-in head through the menus (Load Phantom). */
void con_load_phantom(struct con *s);

/*
 * MAIN's Save Result writes the last render: the same bytes as voxroot -c
 * with the same settings (@settings: the commands that set them).
 */
void con_save_result_equals_voxroot(void **state, struct con *s, const char *settings);

#endif
