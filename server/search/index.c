/* index.c - building the vantage-point tree inside `handpose build` (hp_index.h). */
#include <stdio.h>

#include "hp_index.h"

static int build(void *vctx, const char *db_path, uint8_t **data, size_t *len, char *err,
                 size_t errlen) {
    hp_index_ctx *ctx = vctx;
    hp_poseset ps = {0};
    hp_complib *lib = NULL;
    store *st = store_open(db_path, err, errlen);
    if (!st) return STORE_EIO;
    int rc = hp_poseset_load(st, &ps, err, errlen);
    int nviews = ctx->opts.nviews > 0 ? ctx->opts.nviews : store_nviews(st);
    if (!rc && nviews > store_nviews(st)) {
        if (err)
            snprintf(err, errlen, "index: %d views asked, the database has %d", nviews,
                     store_nviews(st));
        rc = STORE_EINVAL;
    }
    if (!rc) rc = hp_complib_load(st, nviews, &lib, err, errlen);
    store_close(st);
    if (!rc) rc = hp_vptree_build(lib, &ps, &ctx->opts, data, len, &ctx->stats, err, errlen);
    hp_complib_free(lib);
    hp_poseset_free(&ps);
    return rc;
}

store_index_hook hp_index_hook(hp_index_ctx *ctx) {
    store_index_hook h = {HP_VPTREE_NAME, build, ctx};
    return h;
}
