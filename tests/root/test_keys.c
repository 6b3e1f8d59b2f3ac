/*
 * test_keys.c - the console key decoder: every documented sequence, fed
 * whole and byte by byte, the ESC timeout, and garbage that must not eat
 * the key after it.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "root/keys.h"

/* Decode @s (length @n) into @out; returns the number of keys (pending bytes are expired). */
static unsigned decode(const char *s, size_t n, struct vox_key *out, unsigned max)
{
	struct vox_keys k;
	unsigned got = 0;

	vox_keys_init(&k);
	for (size_t i = 0; i < n; i++) {
		struct vox_key two[2];
		unsigned c = vox_keys_feed(&k, (uint8_t)s[i], two);
		for (unsigned j = 0; j < c && got < max; j++)
			out[got++] = two[j];
	}
	if (got < max && vox_keys_expire(&k, &out[got]))
		got++;
	return got;
}

#define DECODE(lit, out) decode(lit, sizeof(lit) - 1, out, sizeof(out) / sizeof(out[0]))

static void expect_one(const char *seq, enum vox_key_code code)
{
	struct vox_key out[4];
	char name[16];
	unsigned n = decode(seq, strlen(seq), out, 4);

	if (n != 1 || out[0].code != code)
		fail_msg("sequence ESC%s: %u keys, first %s, expected code %d", seq + 1, n,
			 n ? vox_key_name(&out[0], name, sizeof(name)) : "-", code);
}

static void test_keys_decodes_every_f_key_dialect(void **state)
{
	(void)state;
	/* VT220 / xterm ESC [ n ~ */
	static const char *const tilde[12] = { "11", "12", "13", "14", "15", "17",
					       "18", "19", "20", "21", "23", "24" };
	for (int f = 0; f < 12; f++) {
		char seq[16];
		snprintf(seq, sizeof(seq), "\x1b[%s~", tilde[f]);
		expect_one(seq, (enum vox_key_code)(VOX_KEY_F1 + f));
		/* with an xterm modifier parameter */
		snprintf(seq, sizeof(seq), "\x1b[%s;2~", tilde[f]);
		expect_one(seq, (enum vox_key_code)(VOX_KEY_F1 + f));
	}
	/* xterm / VT100 PF keys ESC O P..S */
	expect_one("\x1bOP", VOX_KEY_F1);
	expect_one("\x1bOQ", VOX_KEY_F1 + 1);
	expect_one("\x1bOR", VOX_KEY_F1 + 2);
	expect_one("\x1bOS", VOX_KEY_F1 + 3);
	expect_one("\x1b[1;5Q", VOX_KEY_F1 + 1);
	/* Linux console ESC [ [ A..E */
	for (int f = 0; f < 5; f++) {
		char seq[8] = { 0x1b, '[', '[', (char)('A' + f), 0 };
		expect_one(seq, (enum vox_key_code)(VOX_KEY_F1 + f));
	}
	/* the fallback for terminals without F-keys: ESC digit */
	for (int f = 1; f <= 9; f++) {
		char seq[3] = { 0x1b, (char)('0' + f), 0 };
		expect_one(seq, (enum vox_key_code)(VOX_KEY_F1 + f - 1));
	}
	expect_one("\x1b" "0", VOX_KEY_F1 + 9);
}

static void test_keys_decodes_arrows_and_editing_keys(void **state)
{
	(void)state;
	expect_one("\x1b[A", VOX_KEY_UP);
	expect_one("\x1b[B", VOX_KEY_DOWN);
	expect_one("\x1b[C", VOX_KEY_RIGHT);
	expect_one("\x1b[D", VOX_KEY_LEFT);
	expect_one("\x1bOA", VOX_KEY_UP);
	expect_one("\x1bOD", VOX_KEY_LEFT);
	expect_one("\x1b[1;5C", VOX_KEY_RIGHT);
	expect_one("\x1b[H", VOX_KEY_HOME);
	expect_one("\x1b[F", VOX_KEY_END);
	expect_one("\x1b[1~", VOX_KEY_HOME);
	expect_one("\x1b[3~", VOX_KEY_DELETE);
	expect_one("\x1b[5~", VOX_KEY_PGUP);
	expect_one("\x1b[6~", VOX_KEY_PGDN);
	expect_one("\r", VOX_KEY_RETURN);
	expect_one("\n", VOX_KEY_RETURN);
	expect_one("\r\n", VOX_KEY_RETURN);
	expect_one("\x7f", VOX_KEY_BACKSPACE);
	expect_one("\b", VOX_KEY_BACKSPACE);
	expect_one("\t", VOX_KEY_TAB);
}

static void test_keys_lone_esc_waits_for_the_timeout(void **state)
{
	struct vox_keys k;
	struct vox_key out[2];

	(void)state;
	vox_keys_init(&k);
	assert_int_equal(vox_keys_feed(&k, 0x1b, out), 0);
	assert_true(vox_keys_pending(&k));
	assert_true(vox_keys_expire(&k, &out[0]));
	assert_int_equal(out[0].code, VOX_KEY_ESC);
	assert_false(vox_keys_pending(&k));
	assert_false(vox_keys_expire(&k, &out[0]));
	/* an unfinished CSI becomes unknown at the timeout, and the decoder is clean again */
	assert_int_equal(vox_keys_feed(&k, 0x1b, out), 0);
	assert_int_equal(vox_keys_feed(&k, '[', out), 0);
	assert_int_equal(vox_keys_feed(&k, '1', out), 0);
	assert_true(vox_keys_expire(&k, &out[0]));
	assert_int_equal(out[0].code, VOX_KEY_UNKNOWN);
	assert_int_equal(vox_keys_feed(&k, 'x', out), 1);
	assert_int_equal(out[0].code, VOX_KEY_CHAR);
	assert_int_equal(out[0].ch, 'x');
}

static void test_keys_garbage_never_eats_the_next_key(void **state)
{
	struct vox_key out[8];
	unsigned n;

	(void)state;
	/* an unknown final byte: one unknown key, then the letters */
	n = DECODE("\x1b[99~ab", out);
	assert_int_equal(n, 3);
	assert_int_equal(out[0].code, VOX_KEY_UNKNOWN);
	assert_int_equal(out[1].ch, 'a');
	assert_int_equal(out[2].ch, 'b');
	/* a sequence cut by Return: unknown, then the Return */
	n = DECODE("\x1b[1\r", out);
	assert_int_equal(n, 2);
	assert_int_equal(out[0].code, VOX_KEY_UNKNOWN);
	assert_int_equal(out[1].code, VOX_KEY_RETURN);
	/* a sequence cut by another ESC sequence: unknown, then the arrow */
	n = DECODE("\x1b[12\x1b[A", out);
	assert_int_equal(n, 2);
	assert_int_equal(out[0].code, VOX_KEY_UNKNOWN);
	assert_int_equal(out[1].code, VOX_KEY_UP);
	/* ESC then a letter (Alt-letter): Escape, then the letter */
	n = DECODE("\x1bq", out);
	assert_int_equal(n, 2);
	assert_int_equal(out[0].code, VOX_KEY_ESC);
	assert_int_equal(out[1].ch, 'q');
	/* ESC ESC [ B: Escape, then Down */
	n = DECODE("\x1b\x1b[B", out);
	assert_int_equal(n, 2);
	assert_int_equal(out[0].code, VOX_KEY_ESC);
	assert_int_equal(out[1].code, VOX_KEY_DOWN);
	/* a CSI far longer than any key: one unknown, nothing overflows */
	n = DECODE("\x1b[1;2;3;4;5;6;7;8;9;10;11;12;13~z", out);
	assert_int_equal(n, 2);
	assert_int_equal(out[0].code, VOX_KEY_UNKNOWN);
	assert_int_equal(out[1].ch, 'z');
}

static void test_keys_session_decodes_the_same_in_any_chunks(void **state)
{
	static const char session[] = "\x1b[12~\x1bOB\r\x1b[[Cab\x1b[21~\x1b" "5\r\n\x7f";
	struct vox_key whole[32];
	unsigned n;

	(void)state;
	n = decode(session, sizeof(session) - 1, whole, 32);
	assert_int_equal(n, 10);
	assert_int_equal(whole[0].code, VOX_KEY_F1 + 1);
	assert_int_equal(whole[1].code, VOX_KEY_DOWN);
	assert_int_equal(whole[2].code, VOX_KEY_RETURN);
	assert_int_equal(whole[3].code, VOX_KEY_F1 + 2);
	assert_int_equal(whole[4].ch, 'a');
	assert_int_equal(whole[5].ch, 'b');
	assert_int_equal(whole[6].code, VOX_KEY_F1 + 9);
	assert_int_equal(whole[7].code, VOX_KEY_F1 + 4);
	assert_int_equal(whole[8].code, VOX_KEY_RETURN);
	assert_int_equal(whole[9].code, VOX_KEY_BACKSPACE);
	/* fed in two halves at every split point: the same keys */
	{
		for (size_t cut = 0; cut < sizeof(session) - 1; cut++) {
			struct vox_keys k;
			struct vox_key two[2], got[32];
			unsigned m = 0;

			vox_keys_init(&k);
			for (size_t i = 0; i < sizeof(session) - 1; i++) {
				unsigned c = vox_keys_feed(&k, (uint8_t)session[i], two);
				for (unsigned j = 0; j < c; j++)
					got[m++] = two[j];
				/* a pause shorter than the ESC timeout at the cut changes nothing */
				if (i == cut)
					assert_true(vox_keys_pending(&k) || c > 0 || session[i] == '\n');
			}
			assert_int_equal(m, n);
			for (unsigned i = 0; i < n; i++)
				assert_int_equal(got[i].code, whole[i].code);
		}
	}
}

static void test_keys_names_read_as_keys(void **state)
{
	char buf[16];
	struct vox_key f2 = { VOX_KEY_F1 + 1, 0 }, a = { VOX_KEY_CHAR, 'a' }, up = { VOX_KEY_UP, 0 };

	(void)state;
	assert_string_equal(vox_key_name(&f2, buf, sizeof(buf)), "F2");
	assert_string_equal(vox_key_name(&a, buf, sizeof(buf)), "'a'");
	assert_string_equal(vox_key_name(&up, buf, sizeof(buf)), "Up");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_keys_decodes_every_f_key_dialect),
		cmocka_unit_test(test_keys_decodes_arrows_and_editing_keys),
		cmocka_unit_test(test_keys_lone_esc_waits_for_the_timeout),
		cmocka_unit_test(test_keys_garbage_never_eats_the_next_key),
		cmocka_unit_test(test_keys_session_decodes_the_same_in_any_chunks),
		cmocka_unit_test(test_keys_names_read_as_keys),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
