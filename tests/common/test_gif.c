/*
 * test_gif.c - animated GIF turntables (gif.c), decoded again by giflib's
 * reader: every frame's pixels are the palette indices given, the palette
 * is the LUT exactly, each frame carries the delay, and the animation loops.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <gif_lib.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/gif.h"
#include "common/lut.h"
#include "support/fixture.h"

static void frame(uint8_t *pix, unsigned k)
{
	for (unsigned i = 0; i < 7 * 5; i++)
		pix[i] = (uint8_t)(i * 7 + k * 40);
}

static void test_gif_frames_decode_to_the_indices_palette_and_delay_given(void **state)
{
	const struct vox_lut *lut = vox_lut_builtin(2);
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	struct vox_gif *g = vox_gif_new(lut, 25);
	GifFileType *gf;
	uint8_t pix[7 * 5];
	bool loops = false;
	int e = 0;

	assert_non_null(g);
	for (unsigned k = 0; k < 3; k++) {
		frame(pix, k);
		assert_int_equal(vox_gif_add(g, pix, 7, 5, &err), 0);
	}
	assert_int_equal(vox_gif_add(g, pix, 5, 7, &err), -EINVAL);
	fx_path(state, "t.gif", path);
	assert_int_equal(vox_gif_save(g, path, &err), 0);

	gf = DGifOpenFileName(path, &e);
	assert_non_null(gf);
	assert_int_equal(DGifSlurp(gf), GIF_OK);
	assert_int_equal(gf->ImageCount, 3);
	assert_int_equal(gf->SWidth, 7);
	assert_int_equal(gf->SHeight, 5);
	assert_int_equal(gf->SColorMap->ColorCount, 256);
	for (int i = 0; i < 256; i++) {
		assert_int_equal(gf->SColorMap->Colors[i].Red, lut->r[i]);
		assert_int_equal(gf->SColorMap->Colors[i].Green, lut->g[i]);
		assert_int_equal(gf->SColorMap->Colors[i].Blue, lut->b[i]);
	}
	for (int k = 0; k < 3; k++) {
		GraphicsControlBlock gcb;

		frame(pix, (unsigned)k);
		assert_memory_equal(gf->SavedImages[k].RasterBits, pix, sizeof(pix));
		assert_int_equal(DGifSavedExtensionToGCB(gf, k, &gcb), GIF_OK);
		assert_int_equal(gcb.DelayTime, 25);
	}
	for (int i = 0; i < gf->SavedImages[0].ExtensionBlockCount; i++) {
		ExtensionBlock *b = &gf->SavedImages[0].ExtensionBlocks[i];

		if (b->Function == APPLICATION_EXT_FUNC_CODE && b->ByteCount == 11 &&
		    memcmp(b->Bytes, "NETSCAPE2.0", 11) == 0)
			loops = true;
	}
	assert_true(loops);
	DGifCloseFile(gf, &e);
}

static void test_gif_survives_allocation_failures_and_refuses_no_frames(void **state)
{
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	uint8_t pix[7 * 5];
	unsigned long n;
	struct vox_gif *g;

	fx_path(state, "t.gif", path);
	g = vox_gif_new(NULL, 10);
	assert_non_null(g);
	assert_int_equal(vox_gif_save(g, path, &err), -EINVAL);
	assert_int_equal(access(path, F_OK), -1);
	frame(pix, 1);
	for (n = 1; n < 100; n++) {
		int rc = -ENOMEM;

		vox_alloc_fail_after(n);
		g = vox_gif_new(NULL, 10);
		if (g) {
			rc = vox_gif_add(g, pix, 7, 5, &err);
			rc = rc ? rc : vox_gif_add(g, pix, 7, 5, &err);
			if (rc == 0)
				rc = vox_gif_save(g, path, &err);
			else
				vox_gif_free(g);
		}
		vox_alloc_fail_after(0);
		if (rc == 0)
			break;
		assert_int_equal(rc, -ENOMEM);
		assert_int_equal(access(path, F_OK), -1);
	}
	assert_true(n > 1 && n < 100);
}

#define T(name) cmocka_unit_test_setup_teardown(name, fx_setup, fx_teardown)

int main(void)
{
	const struct CMUnitTest tests[] = {
		T(test_gif_frames_decode_to_the_indices_palette_and_delay_given),
		T(test_gif_survives_allocation_failures_and_refuses_no_frames),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
