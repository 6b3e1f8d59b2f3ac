/*
 * menu.c - the menu state machine (menu.h).
 *
 * The answer of a parameter window becomes one argument of the command
 * line: quoted when it holds a blank, a ';', a '#' or a quote, so a file
 * name is never split or cut by the command language (docs/root.md).
 */
#include "menu.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#define BOX_ROW 2
#define BOX_COL 2

int vox_menu_init(struct vox_menu *m, const struct vox_menu_def *top, unsigned ntop)
{
	if (ntop < 1 || ntop > VOX_MENU_TOP_MAX)
		return -EINVAL;
	for (unsigned i = 0; i < ntop; i++) {
		if (top[i].n < 1 || top[i].n > VOX_MENU_ENTRIES_MAX)
			return -EINVAL;
		for (unsigned e = 0; e < top[i].n; e++)
			if (strlen(top[i].entries[e].label) > VOX_MENU_LABEL_MAX)
				return -EINVAL;
	}
	memset(m, 0, sizeof(*m));
	m->top = top;
	m->ntop = ntop;
	return 0;
}

void vox_menu_show(struct vox_menu *m, unsigned i)
{
	if (i < m->ntop) {
		m->cur = i;
		m->asking = false;
	}
}

/* @out = @tmpl with its "%s" replaced by @arg, quoted where needed. */
static void complete(const char *tmpl, const char *arg, char *out, size_t len)
{
	const char *hole = strstr(tmpl, "%s");
	bool quote = strpbrk(arg, " \t;#\"\\") != NULL || !arg[0];
	size_t n = 0;

	if (!hole) {
		snprintf(out, len, "%s", tmpl);
		return;
	}
	for (const char *p = tmpl; p < hole && n + 1 < len; p++)
		out[n++] = *p;
	if (quote && n + 1 < len)
		out[n++] = '"';
	for (const char *p = arg; *p && n + 2 < len; p++) {
		if (quote && (*p == '"' || *p == '\\'))
			out[n++] = '\\';
		out[n++] = *p;
	}
	if (quote && n + 1 < len)
		out[n++] = '"';
	for (const char *p = hole + 2; *p && n + 1 < len; p++)
		out[n++] = *p;
	out[n] = '\0';
}

static struct vox_menu_event activate(struct vox_menu *m, const struct vox_menu_entry *e)
{
	struct vox_menu_event ev = { .kind = VOX_MENU_NOTHING };

	if (e->unavailable) {
		ev.kind = VOX_MENU_REFUSED;
		snprintf(ev.command, sizeof(ev.command), "%s: %s", e->label, e->unavailable);
		return ev;
	}
	switch (e->act) {
	case VOX_MENU_RUN:
		ev.kind = VOX_MENU_COMMAND;
		snprintf(ev.command, sizeof(ev.command), "%s", e->command);
		break;
	case VOX_MENU_STATE:
		ev.kind = VOX_MENU_ENTER;
		ev.state = e->state;
		break;
	case VOX_MENU_ASK:
		if (e->ask == VOX_PROMPT_INT)
			vox_prompt_open_int(&m->prompt, e->question, e->min, e->max, e->min);
		else
			vox_prompt_open(&m->prompt, e->ask, e->question, NULL);
		m->asking = true;
		m->asked = e;
		break;
	}
	return ev;
}

static struct vox_menu_event prompt_key(struct vox_menu *m, const struct vox_key *key)
{
	struct vox_menu_event ev = { .kind = VOX_MENU_NOTHING };

	if (!vox_prompt_key(&m->prompt, key)) {
		ev.kind = VOX_MENU_BEEP;
		return ev;
	}
	if (m->prompt.state == VOX_PROMPT_CANCELLED) {
		m->asking = false;
	} else if (m->prompt.state == VOX_PROMPT_DONE) {
		m->asking = false;
		ev.kind = VOX_MENU_COMMAND;
		complete(m->asked->command,
			 m->asked->ask == VOX_PROMPT_BOOL ? (m->prompt.value ? "yes" : "no")
							  : m->prompt.text,
			 ev.command, sizeof(ev.command));
	}
	return ev;
}

/* The next entry after the highlighted one whose label starts with @c (any case). */
static bool select_letter(struct vox_menu *m, unsigned char c)
{
	const struct vox_menu_def *d = &m->top[m->cur];
	unsigned lc = c | 0x20;

	for (unsigned k = 1; k <= d->n; k++) {
		unsigned e = (m->sel[m->cur] + k) % d->n;
		if (((unsigned char)d->entries[e].label[0] | 0x20) == lc) {
			m->sel[m->cur] = e;
			return true;
		}
	}
	return false;
}

struct vox_menu_event vox_menu_key(struct vox_menu *m, const struct vox_key *key)
{
	struct vox_menu_event ev = { .kind = VOX_MENU_NOTHING };
	const struct vox_menu_def *d = &m->top[m->cur];
	unsigned *sel = &m->sel[m->cur];

	if (key->code >= VOX_KEY_F1 + 1 && (unsigned)key->code < VOX_KEY_F1 + 1 + m->ntop) {
		vox_menu_show(m, (unsigned)(key->code - (VOX_KEY_F1 + 1)));
		return ev;
	}
	if (m->asking)
		return prompt_key(m, key);
	switch (key->code) {
	case VOX_KEY_UP:
		*sel = (*sel + d->n - 1) % d->n;
		break;
	case VOX_KEY_DOWN:
		*sel = (*sel + 1) % d->n;
		break;
	case VOX_KEY_LEFT:
		m->cur = (m->cur + m->ntop - 1) % m->ntop;
		break;
	case VOX_KEY_RIGHT:
		m->cur = (m->cur + 1) % m->ntop;
		break;
	case VOX_KEY_HOME:
		*sel = 0;
		break;
	case VOX_KEY_END:
		*sel = d->n - 1;
		break;
	case VOX_KEY_RETURN:
		return activate(m, &d->entries[*sel]);
	case VOX_KEY_CHAR:
		if (key->ch > 0x20 && key->ch < 0x7f && select_letter(m, key->ch))
			break;
		/* fall through */
	default:
		ev.kind = VOX_MENU_BEEP;
	}
	return ev;
}

void vox_menu_draw(const struct vox_menu *m, struct vox_screen *s)
{
	const struct vox_menu_def *d = &m->top[m->cur];
	unsigned col = 0;

	vox_screen_fill(s, 0, 0, 1, vox_screen_cols(s), 0);
	for (unsigned i = 0; i < m->ntop; i++) {
		char item[40];
		snprintf(item, sizeof(item), " F%u %s ", i + 2, m->top[i].title);
		col += vox_screen_put(s, 0, col, item, i == m->cur ? VOX_ATTR_REVERSE : 0) + 1;
	}
	vox_screen_fill(s, BOX_ROW, BOX_COL, VOX_MENU_ENTRIES_MAX + 2, VOX_MENU_LABEL_MAX + 4, 0);
	vox_screen_box(s, BOX_ROW, BOX_COL, d->n + 2, VOX_MENU_LABEL_MAX + 4, 0);
	vox_screen_put(s, BOX_ROW, BOX_COL + 2, d->title, VOX_ATTR_BOLD);
	for (unsigned e = 0; e < d->n; e++) {
		const struct vox_menu_entry *en = &d->entries[e];
		uint8_t attr = e == m->sel[m->cur] ? VOX_ATTR_REVERSE : 0;
		char label[VOX_MENU_LABEL_MAX + 3];

		/* a greyed-out entry: in parentheses, for terminals without a faint attribute */
		snprintf(label, sizeof(label), en->unavailable ? "(%s)" : "%s", en->label);
		vox_screen_put_padded(s, BOX_ROW + 1 + e, BOX_COL + 1, label, VOX_MENU_LABEL_MAX + 2,
				      attr);
	}
	vox_screen_cursor(s, BOX_ROW + 1 + m->sel[m->cur], BOX_COL + 1, false);
	if (m->asking)
		vox_prompt_draw(&m->prompt, s);
}
