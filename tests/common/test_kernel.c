/* Tests for firmware/common/kernel.c: the kernel and grey-table text files. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/kernel.h"

static int parse_k(const char *text, struct vox_kernel *k, struct vox_err *err)
{
	return vox_kernel_parse(text, strlen(text), "k.txt", k, err);
}

static void test_kernel_text_gives_weights_in_file_order(void **state)
{
	struct vox_kernel k;
	struct vox_err err = { 0 };
	char text[512];
	size_t n = 0;
	(void)state;

	n += (size_t)snprintf(text + n, sizeof(text) - n, "# plane z-1\n");
	for (int i = 0; i < 27; i++)
		n += (size_t)snprintf(text + n, sizeof(text) - n, "%d%s", i - 13,
				      i % 3 == 2 ? "  # row\n" : "\t");
	snprintf(text + n, sizeof(text) - n, "\r\n-9 # divisor");
	assert_int_equal(parse_k(text, &k, &err), 0);
	for (int i = 0; i < 27; i++)
		assert_int_equal(k.w[i], i - 13);
	assert_int_equal(k.divisor, -9);
}

static void test_kernel_text_errors_name_the_file_and_entry(void **state)
{
	struct vox_kernel k;
	struct vox_err err = { 0 };
	char text[512];
	(void)state;

	strcpy(text, "1 1 1 1 1 1 1 1 1\n1 1 1 1 1 1 1 1 1\n1 1 1 1 1 1 1 1 1\n");
	assert_int_equal(parse_k(text, &k, &err), -EPROTO);
	assert_non_null(strstr(err.msg, "k.txt: truncated: found 27 of 28"));
	strcat(text, "0");
	assert_int_equal(parse_k(text, &k, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "divisor"));
	strcpy(text + strlen(text) - 1, "27 5");
	assert_int_equal(parse_k(text, &k, &err), -EPROTO);
	assert_non_null(strstr(err.msg, "k.txt:4: trailing data"));
	strcpy(text, "1 1 x 1");
	assert_int_equal(parse_k(text, &k, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "k.txt:1: weight 2: 'x' is not an integer"));
	strcpy(text, "\n\n1 1 1 99999999999");
	assert_int_equal(parse_k(text, &k, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "k.txt:3: weight 3"));
	assert_int_equal(parse_k("", &k, &err), -EPROTO);
	assert_non_null(strstr(err.msg, "found 0 of 28"));
	strcpy(text, "1#comment touching\n 2 3.5");
	assert_int_equal(parse_k(text, &k, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "'3.5'"));
}

static void test_table_text_needs_256_entries_in_range(void **state)
{
	char text[2048];
	uint8_t t[256];
	struct vox_err err = { 0 };
	size_t n = 0;
	(void)state;

	for (int i = 0; i < 255; i++)
		n += (size_t)snprintf(text + n, sizeof(text) - n, "%d\n", 255 - i);
	assert_int_equal(vox_table_parse(text, n, "t.txt", t, &err), -EPROTO);
	assert_non_null(strstr(err.msg, "t.txt: truncated: found 255 of 256"));
	n += (size_t)snprintf(text + n, sizeof(text) - n, "256\n");
	assert_int_equal(vox_table_parse(text, n, "t.txt", t, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "t.txt:256: entry 255: 256 outside 0..255"));
	n -= 4;
	n += (size_t)snprintf(text + n, sizeof(text) - n, "0\n");
	assert_int_equal(vox_table_parse(text, n, "t.txt", t, &err), 0);
	for (int i = 0; i < 256; i++)
		assert_int_equal(t[i], 255 - i);
	n += (size_t)snprintf(text + n, sizeof(text) - n, "7\n");
	assert_int_equal(vox_table_parse(text, n, "t.txt", t, &err), -EPROTO);
	assert_non_null(strstr(err.msg, "trailing data after 256"));
}

static void test_kernel_and_table_files_load_or_fail_by_name(void **state)
{
	char path[] = "/tmp/voxkernel.XXXXXX";
	struct vox_kernel k;
	struct vox_err err = { 0 };
	uint8_t t[256];
	int fd = mkstemp(path);
	FILE *f;
	(void)state;

	assert_true(fd >= 0);
	f = fdopen(fd, "w");
	assert_non_null(f);
	for (int i = 0; i < 27; i++)
		fprintf(f, "%d ", i == 13);
	fprintf(f, "1\n");
	fclose(f);
	assert_int_equal(vox_kernel_load(path, &k, &err), 0);
	assert_int_equal(k.w[13], 1);
	assert_int_equal(k.divisor, 1);
	assert_int_equal(vox_table_load(path, t, &err), -EPROTO);
	assert_non_null(strstr(err.msg, path));
	for (unsigned long n = 1; n <= 1; n++) {
		vox_alloc_fail_after(n);
		assert_int_equal(vox_kernel_load(path, &k, &err), -ENOMEM);
		vox_alloc_fail_after(0);
	}
	/* larger than 64 KiB */
	f = fopen(path, "w");
	assert_non_null(f);
	for (int i = 0; i < 70000; i++)
		fputc(' ', f);
	fclose(f);
	assert_int_equal(vox_kernel_load(path, &k, &err), -EFBIG);
	unlink(path);
	assert_int_equal(vox_kernel_load(path, &k, &err), -ENOENT);
	assert_non_null(strstr(err.msg, path));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_kernel_text_gives_weights_in_file_order),
		cmocka_unit_test(test_kernel_text_errors_name_the_file_and_entry),
		cmocka_unit_test(test_table_text_needs_256_entries_in_range),
		cmocka_unit_test(test_kernel_and_table_files_load_or_fail_by_name),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
