/* ongrid.c - on-grid query images and fine grids of database poses (hp_ongrid.h). */
#include <math.h>
#include <string.h>

#include "hp_ongrid.h"
#include "hp_polyfill.h"
#include "hp_preprocess.h"

/* Renders pose id and its canonical frame. */
static int render_framed(const hp_complib *lib, hp_renderer *r, uint32_t id, hp_result *res,
                         hp_feature_frame *fr) {
    hp_pose pose;
    hp_feature f;
    char err[256];
    hp_pose_of_id(id, &pose);
    if (hp_complib_render(lib, r, &pose, (1u << HP_NPARTS) - 1, res, err, sizeof err) ||
        hp_feature_from_result(res, 1 / HP_MODEL_SCALE, &f, fr))
        return -1;
    return 0;
}

int hp_ongrid_query(const hp_complib *lib, hp_renderer *r, uint32_t id, double roll_deg, int side,
                    uint8_t *labels) {
    hp_result res;
    hp_feature_frame fr;
    if (side < 1 || !labels || render_framed(lib, r, id, &res, &fr)) return -1;
    hp_polyfill_map m = {fr.cx, fr.cy, -roll_deg * M_PI / 180, side / (5 * fr.rg)};
    memset(labels, 0, (size_t)side * (size_t)side);
    return hp_polyfill_result(&res, 1 / HP_MODEL_SCALE, &m, labels, side, side);
}

int hp_ongrid_fine(const hp_complib *lib, hp_renderer *r, uint32_t id, uint8_t *grid) {
    hp_result res;
    hp_feature_frame fr;
    if (!grid || render_framed(lib, r, id, &res, &fr)) return -1;
    return hp_feature_sample_result(&res, 1 / HP_MODEL_SCALE, &fr, HP_FEATURE_FINE_SIDE, grid);
}
