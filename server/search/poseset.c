/*
 * poseset.c - valid finger combinations from the store's impossible pairs, pose ids, and the
 * decoded component library poses render from.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_poseset.h"
#include "hp_preprocess.h"

static const int radix[HP_NPARTS] = {1, 7, 9, 8, 9, 9};

uint32_t hp_pose_code(const int setting[HP_NPARTS]) {
    uint32_t c = 0;
    for (int p = 1; p < HP_NPARTS; p++) c = c * (uint32_t)radix[p] + (uint32_t)setting[p];
    return c;
}

void hp_pose_of_code(uint32_t code, int setting[HP_NPARTS]) {
    for (int p = HP_NPARTS - 1; p >= 1; p--) {
        setting[p] = (int)(code % (uint32_t)radix[p]);
        code /= (uint32_t)radix[p];
    }
    setting[0] = 0;
}

void hp_pose_of_id(uint32_t id, hp_pose *pose) {
    memset(pose, 0, sizeof *pose);
    pose->view = (int)(id / HP_POSE_NCODES);
    hp_pose_of_code(id % HP_POSE_NCODES, pose->setting);
}

typedef struct pairs {
    uint8_t bad[HP_NPARTS][HP_HAND_MAX_SETTINGS][HP_NPARTS][HP_HAND_MAX_SETTINGS];
} pairs;

static void mark_pair(void *ctx, int a, int ia, int b, int ib) {
    pairs *pr = ctx;
    if (a < 0 || b < 0 || a >= HP_NPARTS || b >= HP_NPARTS || ia < 0 || ib < 0 ||
        ia >= HP_HAND_MAX_SETTINGS || ib >= HP_HAND_MAX_SETTINGS)
        return;
    pr->bad[a][ia][b][ib] = pr->bad[b][ib][a][ia] = 1;
}

int hp_poseset_load(store *st, hp_poseset *ps, char *err, size_t errlen) {
    pairs *pr = calloc(1, sizeof *pr);
    memset(ps, 0, sizeof *ps);
    ps->valid = calloc(HP_POSE_NCODES, 1);
    ps->codes = malloc(HP_POSE_NCODES * sizeof *ps->codes);
    int rc = 0;
    if (!pr || !ps->valid || !ps->codes) {
        rc = STORE_ENOMEM;
        if (err) snprintf(err, errlen, "poses: out of memory");
        goto done;
    }
    if ((rc = store_impossible_pairs(st, mark_pair, pr, err, errlen))) goto done;
    ps->nviews = store_nviews(st);
    for (uint32_t c = 0; c < HP_POSE_NCODES; c++) {
        int s[HP_NPARTS], ok = 1;
        hp_pose_of_code(c, s);
        for (int a = 1; ok && a < HP_NPARTS; a++)
            for (int b = a + 1; ok && b < HP_NPARTS; b++)
                if (pr->bad[a][s[a]][b][s[b]]) ok = 0;
        ps->valid[c] = (uint8_t)ok;
        if (ok) ps->codes[ps->ncodes++] = c;
    }
done:
    free(pr);
    if (rc) hp_poseset_free(ps);
    return rc;
}

void hp_poseset_free(hp_poseset *ps) {
    if (!ps) return;
    free(ps->codes);
    free(ps->valid);
    memset(ps, 0, sizeof *ps);
}

/* ---- the component library ---- */

#define NSLOTS (HP_NPARTS * HP_HAND_MAX_SETTINGS)

struct hp_complib {
    int nviews;
    hp_component **comp; /* nviews * NSLOTS, NULL where a part has fewer settings or the entry
                            could not be decoded */
    uint8_t *missing;    /* per slot: 1 when the build recorded the entry as not preprocessed */
    uint32_t nbroken;
    char broken[256]; /* the first decoding failure */
};

int hp_complib_load(store *st, int nviews, hp_complib **out, char *err, size_t errlen) {
    *out = NULL;
    if (nviews < 1 || nviews > store_nviews(st)) {
        if (err)
            snprintf(err, errlen, "components: %d views asked, the database has %d", nviews,
                     store_nviews(st));
        return STORE_EINVAL;
    }
    hp_complib *lib = calloc(1, sizeof *lib);
    if (lib) lib->comp = calloc((size_t)nviews * NSLOTS, sizeof *lib->comp);
    if (lib) lib->missing = calloc((size_t)nviews * NSLOTS, 1);
    if (!lib || !lib->comp || !lib->missing) {
        hp_complib_free(lib);
        if (err) snprintf(err, errlen, "components: out of memory");
        return STORE_ENOMEM;
    }
    lib->nviews = nviews;
    for (int v = 0; v < nviews; v++)
        for (int p = 0; p < HP_NPARTS; p++)
            for (int s = 0; s < hp_hand_nsettings(p); s++) {
                char msg[256];
                size_t slot = (size_t)v * NSLOTS + (size_t)(p * HP_HAND_MAX_SETTINGS + s);
                int rc = store_component(st, v, p, s, &lib->comp[slot], msg, sizeof msg);
                /* damaged, or recorded by the build as not preprocessed: the poses using it
                 * fail alone (see header); an entry recorded nowhere is a damaged database */
                int recorded =
                    rc == STORE_ENOTFOUND ? store_entry_missing(st, v, p, s, msg, sizeof msg) : 0;
                if (recorded < 0) rc = recorded; /* the table could not be read: say so */
                if (rc == STORE_ECORRUPT || recorded == 1) {
                    lib->missing[slot] = recorded == 1;
                    if (!lib->nbroken++) snprintf(lib->broken, sizeof lib->broken, "%s", msg);
                    continue;
                }
                if (rc) {
                    if (err) snprintf(err, errlen, "%s", msg);
                    hp_complib_free(lib);
                    return rc;
                }
            }
    *out = lib;
    return 0;
}

uint32_t hp_complib_broken(const hp_complib *lib, const char **first) {
    if (first) *first = lib && lib->nbroken ? lib->broken : NULL;
    return lib ? lib->nbroken : 0;
}

void hp_complib_free(hp_complib *lib) {
    if (!lib) return;
    if (lib->comp)
        for (size_t i = 0; i < (size_t)lib->nviews * NSLOTS; i++) hp_component_free(lib->comp[i]);
    free(lib->comp);
    free(lib->missing);
    free(lib);
}

int hp_complib_nviews(const hp_complib *lib) {
    return lib ? lib->nviews : 0;
}

const hp_component *hp_complib_get(const hp_complib *lib, int view, int part, int setting) {
    if (!lib || view < 0 || view >= lib->nviews || part < 0 || part >= HP_NPARTS || setting < 0 ||
        setting >= hp_hand_nsettings(part))
        return NULL;
    return lib->comp[(size_t)view * NSLOTS + (size_t)(part * HP_HAND_MAX_SETTINGS + setting)];
}

static int render_pose(const hp_complib *lib, hp_renderer *r, const hp_pose *pose, unsigned mask,
                       unsigned options, hp_result *res, char *err, size_t errlen) {
    const hp_component *c[HP_NPARTS];
    uint32_t n = 0;
    for (int p = 0; p < HP_NPARTS; p++) {
        if (!(mask >> p & 1)) continue;
        if (!(c[n] = hp_complib_get(lib, pose->view, p, pose->setting[p]))) {
            int in = pose->view >= 0 && pose->view < lib->nviews && pose->setting[p] >= 0 &&
                     pose->setting[p] < hp_hand_nsettings(p);
            int gone = in && lib->missing[(size_t)pose->view * NSLOTS +
                                          (size_t)(p * HP_HAND_MAX_SETTINGS + pose->setting[p])];
            if (err)
                snprintf(err, errlen, "pose: view %d %s setting %d is %s", pose->view,
                         hp_hand_part_name(p), pose->setting[p],
                         gone ? "missing from the database (not preprocessed)"
                         : in ? "damaged in the database"
                              : "not loaded");
            return in ? STORE_ECORRUPT : STORE_ENOTFOUND;
        }
        n++;
    }
    hp_scene sc = {c, n, HP_NPARTS, NULL, NULL};
    return hp_render(r, &sc, HP_RENDER_NO_VALIDATE | options, res, err, errlen);
}

/* Every render of a database pose carries its labelled boundary: the feature is taken from it
 * alone, so that a pose's feature is the same whether the build, a search or an estimate's
 * scoring computed it. */
int hp_complib_render(const hp_complib *lib, hp_renderer *r, const hp_pose *pose, unsigned mask,
                      hp_result *res, char *err, size_t errlen) {
    return render_pose(lib, r, pose, mask, HP_RENDER_BOUNDARY, res, err, errlen);
}

int hp_complib_feature(const hp_complib *lib, hp_renderer *r, uint32_t id, hp_feature *f,
                       hp_feature_frame *frame, char *err, size_t errlen) {
    hp_pose pose;
    hp_result res;
    hp_pose_of_id(id, &pose);
    int rc = render_pose(lib, r, &pose, (1u << HP_NPARTS) - 1,
                         HP_RENDER_BOUNDARY | HP_RENDER_NO_POLYGONS, &res, err, errlen);
    if (rc) return rc;
    if (hp_feature_from_result(&res, 1 / HP_MODEL_SCALE, f, frame)) {
        if (err) snprintf(err, errlen, "pose %u: nothing visible", id);
        return STORE_EINVAL;
    }
    return 0;
}
