/*
 * prompt.c - the parameter windows (prompt.h).
 *
 * A file is checked before any work starts, so a menu entry never begins a
 * load it cannot finish or a render it cannot save; the words of a refusal
 * name the file and the reason, as the batch tools' errors do.
 */
#include "prompt.h"

#include <errno.h>
#include <fcntl.h>
#include <libgen.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/args.h"

#define WIN_W 60              /* the window's width, frame included */

void vox_prompt_open(struct vox_prompt *p, enum vox_prompt_kind kind, const char *question,
		     const char *initial)
{
	memset(p, 0, sizeof(*p));
	p->kind = kind;
	snprintf(p->question, sizeof(p->question), "%s", question);
	if (kind == VOX_PROMPT_BOOL)
		initial = initial && (initial[0] == 'y' || initial[0] == 'Y') ? "y" : "n";
	if (initial) {
		snprintf(p->text, sizeof(p->text), "%s", initial);
		p->len = p->caret = (unsigned)strlen(p->text);
	}
	p->state = VOX_PROMPT_OPEN;
}

void vox_prompt_open_int(struct vox_prompt *p, const char *question, uint32_t min, uint32_t max,
			 uint32_t initial)
{
	char text[16];

	snprintf(text, sizeof(text), "%u", initial);
	vox_prompt_open(p, VOX_PROMPT_INT, question, text);
	p->min = min;
	p->max = max;
}

static bool check_read(struct vox_prompt *p)
{
	struct stat st;
	int fd;

	if (stat(p->text, &st)) {
		snprintf(p->error, sizeof(p->error), "%.50s: %s", p->text, strerror(errno));
		return false;
	}
	if (S_ISDIR(st.st_mode)) {
		snprintf(p->error, sizeof(p->error), "%.50s: is a directory", p->text);
		return false;
	}
	fd = open(p->text, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
	if (fd < 0) {
		snprintf(p->error, sizeof(p->error), "%.50s: %s", p->text, strerror(errno));
		return false;
	}
	close(fd);
	return true;
}

static bool check_write(struct vox_prompt *p)
{
	char dir[VOX_PROMPT_MAX];
	const char *folder;
	struct stat st;

	if (stat(p->text, &st) == 0) {
		if (S_ISDIR(st.st_mode)) {
			snprintf(p->error, sizeof(p->error), "%.50s: is a directory", p->text);
			return false;
		}
		if (access(p->text, W_OK)) {
			snprintf(p->error, sizeof(p->error), "%.50s: %s", p->text, strerror(errno));
			return false;
		}
		return true;
	}
	snprintf(dir, sizeof(dir), "%s", p->text);
	/* dirname() may return "." without touching @dir (a name with no slash) */
	folder = dirname(dir);
	if (stat(folder, &st) || !S_ISDIR(st.st_mode) || access(folder, W_OK | X_OK)) {
		snprintf(p->error, sizeof(p->error), "%.50s: folder %s", p->text,
			 errno ? strerror(errno) : "missing");
		return false;
	}
	return true;
}

/* Return: accept the answer, or say why not. */
static void accept(struct vox_prompt *p)
{
	struct vox_err err = { 0 };
	bool ok = true;

	p->error[0] = '\0';
	errno = 0;
	switch (p->kind) {
	case VOX_PROMPT_FILE_READ:
	case VOX_PROMPT_FILE_WRITE:
		if (p->len == 0) {
			snprintf(p->error, sizeof(p->error), "no file name");
			ok = false;
		} else {
			ok = p->kind == VOX_PROMPT_FILE_READ ? check_read(p) : check_write(p);
		}
		break;
	case VOX_PROMPT_INT:
		if (vox_arg_uint("value", p->text, p->min, p->max, &p->value, &err)) {
			snprintf(p->error, sizeof(p->error), "%.79s", err.msg);
			ok = false;
		}
		break;
	case VOX_PROMPT_BOOL:
		p->value = p->text[0] == 'y';
		break;
	case VOX_PROMPT_STRING:
		break;
	}
	if (ok)
		p->state = VOX_PROMPT_DONE;
}

static bool edit(struct vox_prompt *p, const struct vox_key *key)
{
	switch (key->code) {
	case VOX_KEY_CHAR:
		if (key->ch < 0x20 || key->ch >= 0x7f || p->len + 1 >= sizeof(p->text))
			return false;
		memmove(p->text + p->caret + 1, p->text + p->caret, p->len - p->caret + 1);
		p->text[p->caret++] = (char)key->ch;
		p->len++;
		return true;
	case VOX_KEY_BACKSPACE:
		if (p->caret == 0)
			return false;
		memmove(p->text + p->caret - 1, p->text + p->caret, p->len - p->caret + 1);
		p->caret--;
		p->len--;
		return true;
	case VOX_KEY_DELETE:
		if (p->caret == p->len)
			return false;
		memmove(p->text + p->caret, p->text + p->caret + 1, p->len - p->caret);
		p->len--;
		return true;
	case VOX_KEY_LEFT:
		return p->caret > 0 ? (p->caret--, true) : false;
	case VOX_KEY_RIGHT:
		return p->caret < p->len ? (p->caret++, true) : false;
	case VOX_KEY_HOME:
		p->caret = 0;
		return true;
	case VOX_KEY_END:
		p->caret = p->len;
		return true;
	default:
		return false;
	}
}

bool vox_prompt_key(struct vox_prompt *p, const struct vox_key *key)
{
	if (p->state != VOX_PROMPT_OPEN)
		return false;
	if (key->code == VOX_KEY_ESC) {
		p->state = VOX_PROMPT_CANCELLED;
		return true;
	}
	if (key->code == VOX_KEY_RETURN) {
		accept(p);
		return true;
	}
	if (p->kind == VOX_PROMPT_BOOL) {
		if (key->code != VOX_KEY_CHAR || !strchr("yYnN", key->ch) || !key->ch)
			return false;
		snprintf(p->text, sizeof(p->text), "%c", key->ch == 'y' || key->ch == 'Y' ? 'y' : 'n');
		p->len = p->caret = 1;
		accept(p);
		return true;
	}
	if (p->kind == VOX_PROMPT_INT && key->code == VOX_KEY_CHAR &&
	    (key->ch < '0' || key->ch > '9'))
		return false;
	return edit(p, key);
}

void vox_prompt_draw(const struct vox_prompt *p, struct vox_screen *s)
{
	unsigned rows = vox_screen_rows(s), cols = vox_screen_cols(s);
	unsigned w = cols < WIN_W ? cols : WIN_W, field = w - 4;
	unsigned row = rows > 6 ? (rows - 6) / 2 : 0, col = (cols - w) / 2;
	unsigned first = p->caret >= field ? p->caret - field + 1 : 0;
	char line[VOX_PROMPT_MAX + 48];

	vox_screen_box(s, row, col, 6, w, 0);
	if (p->kind == VOX_PROMPT_INT)
		snprintf(line, sizeof(line), "%s (%u..%u)", p->question, p->min, p->max);
	else if (p->kind == VOX_PROMPT_BOOL)
		snprintf(line, sizeof(line), "%s (y/n)", p->question);
	else
		snprintf(line, sizeof(line), "%s", p->question);
	vox_screen_put(s, row + 1, col + 2, line, VOX_ATTR_BOLD);
	/* the field scrolls so the caret stays inside it */
	snprintf(line, sizeof(line), "%s", p->text + first);
	line[field] = '\0';
	vox_screen_put_padded(s, row + 2, col + 2, line, field, VOX_ATTR_UNDERLINE);
	vox_screen_put(s, row + 3, col + 2, p->error, VOX_ATTR_REVERSE);
	vox_screen_put(s, row + 4, col + 2, "Return: accept   Esc: cancel", 0);
	vox_screen_cursor(s, row + 2, col + 2 + (p->caret - first), true);
}
