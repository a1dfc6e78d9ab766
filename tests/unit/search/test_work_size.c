/*
 * test_work_size.c - the work image an upload is shrunk to, and the per-axis scales that
 * overlay.matrix applies to map it back: for every size in a sweep of ordinary and extreme
 * shapes, the longer side is the work side (or the image is kept), each side is its own
 * rounding and at least one pixel, and the work image's far corner maps onto the original's.
 * One scale for both axes had put a 32768 x 1 image's single work row 51 pixels tall.
 */
#include <math.h>

#include "hp_estimate_image.h"
#include "hp_test.h"

static void check_size(int w, int h) {
    int ww = 0, wh = 0;
    double sx = 0, sy = 0;
    hp_estimate_work_size(w, h, &ww, &wh, &sx, &sy);
    int side = w > h ? w : h;
    if (side <= HP_ESTIMATE_WORK_SIDE) {
        CHECKF(ww == w && wh == h && sx == 1 && sy == 1, "%dx%d kept: %dx%d, %g %g", w, h, ww, wh,
               sx, sy);
        return;
    }
    double s = (double)side / HP_ESTIMATE_WORK_SIDE;
    CHECKF((w > h ? ww : wh) == HP_ESTIMATE_WORK_SIDE, "%dx%d -> %dx%d", w, h, ww, wh);
    CHECKF(ww >= 1 && wh >= 1 && fabs(ww - fmax(w / s, 1)) <= 0.5 &&
               fabs(wh - fmax(h / s, 1)) <= 0.5,
           "%dx%d -> %dx%d (exact %g x %g)", w, h, ww, wh, w / s, h / s);
    /* the far corner (ww, wh) of the work image is the original's (w, h) on each axis */
    CHECKF(fabs(sx * ww - w) <= 1e-9 * w && fabs(sy * wh - h) <= 1e-9 * h, "%dx%d: %g %g", w, h, sx,
           sy);
}

int main(void) {
    static const int sides[] = {1,    2,    3,    100,  479,  639,  640,  641,   1000,
                                1001, 1279, 1280, 1281, 4000, 4096, 6399, 32767, 32768};
    int n = (int)(sizeof sides / sizeof *sides);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) check_size(sides[i], sides[j]);

    /* the extremes by hand: a single row stays one row, one original pixel per work pixel */
    int ww, wh;
    double sx, sy;
    hp_estimate_work_size(32768, 1, &ww, &wh, &sx, &sy);
    CHECKF(ww == 640 && wh == 1 && sx == 51.2 && sy == 1, "%dx%d %g %g", ww, wh, sx, sy);
    hp_estimate_work_size(1, 32768, &ww, &wh, &sx, &sy);
    CHECKF(ww == 1 && wh == 640 && sx == 1 && sy == 51.2, "%dx%d %g %g", ww, wh, sx, sy);
    /* an ordinary photograph: 1001 x 751 -> 640 x 480, so y is 751/480, not 1001/640 */
    hp_estimate_work_size(1001, 751, &ww, &wh, &sx, &sy);
    CHECKF(ww == 640 && wh == 480 && sx == 1001.0 / 640 && sy == 751.0 / 480, "%dx%d %.9g %.9g", ww,
           wh, sx, sy);
    return hp_test_report("search_test_work_size");
}
