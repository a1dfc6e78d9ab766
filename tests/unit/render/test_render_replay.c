/*
 * test_render_replay.c - replays every scene file in tests/fixtures/render (the reproducers of
 * renderer failures found by the other tests). A file whose name starts with "invalid-" must be
 * rejected with a message; every other file must render, satisfy the output invariants and,
 * when it is a flat scene (each component one surface on one plane), equal the GEOS oracle.
 * Usage: test_render_replay [-v] [FILE.json ...] (default: the whole folder; -v prints results).
 */
#include <cjson/cJSON.h>
#include <dirent.h>
#include <math.h>
#include <string.h>

#include "hp_test.h"
#include "rt_case.h"
#include "scene_json.h"

#define TOL 1e-9

static char *slurp(const char *path, size_t *len) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    *len = fread(buf, 1, (size_t)n, f);
    fclose(f);
    return buf;
}

/* The flat scene of a scene file, for the oracle; 0 if it is not one. */
static int flat_from_json(const char *text, size_t len, const hp_scenefile *sf, rt_flat *out) {
    memset(out, 0, sizeof *out);
    cJSON *root = cJSON_ParseWithLength(text, len);
    if (!root) return 0;
    double u = hp_scenefile_unit(sf), uz = hp_scenefile_zunit(sf);
    int ok = 1;
    const cJSON *comps = cJSON_GetObjectItemCaseSensitive(root, "components");
    for (const cJSON *c = comps ? comps->child : NULL; c && ok; c = c->next) {
        rt_poly *p = rt_flat_add_poly(out);
        p->surface = HP_NONE;
        int have_z = 0;
        const cJSON *bs = cJSON_GetObjectItemCaseSensitive(c, "boundaries");
        for (const cJSON *b = bs ? bs->child : NULL; b && ok; b = b->next) {
            const cJSON *l = cJSON_GetObjectItemCaseSensitive(b, "left");
            const cJSON *r = cJSON_GetObjectItemCaseSensitive(b, "right");
            const cJSON *side = cJSON_IsString(l) ? l : r;
            if (!cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(b, "closed")) ||
                !cJSON_IsString(side) || (cJSON_IsString(l) && cJSON_IsString(r))) {
                ok = 0;
                break;
            }
            int32_t s = hp_scenefile_surface_index(sf, side->valuestring);
            if (p->surface != HP_NONE && p->surface != s) ok = 0;
            p->surface = s;
            const cJSON *pts = cJSON_GetObjectItemCaseSensitive(b, "points");
            size_t n = (size_t)cJSON_GetArraySize(pts), k = 0;
            int32_t *xy = malloc((2 * n + 1) * sizeof *xy);
            for (const cJSON *q = pts->child; q; q = q->next, k++) {
                xy[2 * k] = (int32_t)llround(cJSON_GetArrayItem(q, 0)->valuedouble / u);
                xy[2 * k + 1] = (int32_t)llround(cJSON_GetArrayItem(q, 1)->valuedouble / u);
                const cJSON *z = cJSON_GetArrayItem(q, 2);
                int32_t zi = z ? (int32_t)llround(z->valuedouble / uz) : 0;
                if (have_z && zi != p->z) ok = 0;
                p->z = zi, have_z = 1;
            }
            rt_poly_add_ring(p, xy, n, 0);
            free(xy);
        }
        if (p->surface == HP_NONE) ok = 0;
    }
    cJSON_Delete(root);
    return ok;
}

static void dump(const hp_result *res) {
    for (uint32_t p = 0; p < res->npolygons; p++) {
        const hp_polygon *pg = &res->polygons[p];
        printf("  polygon %u surface %d:", p, (int)pg->surface);
        for (uint32_t r = 0; r < pg->ring_count; r++) {
            const hp_ring *ring = &res->rings[pg->ring_first + r];
            printf(" [");
            for (uint32_t k = 0; k < ring->count; k++)
                printf("%s(%.17g, %.17g)", k ? " " : "", res->xy[2 * (ring->first + k)],
                       res->xy[2 * (ring->first + k) + 1]);
            printf("]");
        }
        printf("\n");
    }
}

static void replay(const char *path, const char *name, rt_geos *g, hp_renderer *r, int verbose,
                   rt_oracle *o) {
    size_t len = 0;
    char *text = slurp(path, &len);
    CHECKF(text != NULL, "%s: cannot read", path);
    if (!text) return;
    int invalid = strncmp(name, "invalid-", 8) == 0;
    hp_scenefile *sf = NULL;
    char err[512] = "";
    int rc = hp_scenefile_parse(text, len, &sf, err, sizeof err);
    hp_result res;
    if (rc == 0)
        rc = hp_render(r, hp_scenefile_scene(sf), HP_RENDER_SELF_CHECK, &res, err, sizeof err);
    if (verbose) printf("%s: rc %d %s\n", name, rc, err);
    if (invalid) {
        CHECKF(rc < 0 && err[0], "%s: an invalid scene was accepted", name);
    } else {
        CHECKF(rc == 0, "%s: rejected: %s (%s)", name, err, hp_strerror(rc));
    }
    if (rc == 0) {
        if (verbose) dump(&res);
        rt_flat s;
        int flat = flat_from_json(text, len, sf, &s);
        char msg[512] = "";
        int ck = flat ? rt_check_flat(g, &s, &res, TOL, msg, sizeof msg)
                      : rt_check_result(g, &res, NULL, 1, TOL, msg, sizeof msg);
        CHECKF(invalid || ck == 1, "%s: %s", name, msg);
        if (flat && ck == 1 && !invalid) {
            int orc = rt_geos_oracle(g, &s, &res, o, msg, sizeof msg);
            CHECKF(orc == 1, "%s: %s", name, msg);
        }
        rt_flat_free(&s);
    }
    hp_scenefile_free(sf);
    free(text);
}

static int cmp_str(const void *a, const void *b) {
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int main(int argc, char **argv) {
    rt_geos *g = rt_geos_new();
    hp_renderer *r = hp_renderer_new();
    REQUIRE(g && r);
    rt_oracle o = {.tol = TOL};
    int verbose = 0, files = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "-v") == 0) {
            verbose = 1;
            continue;
        }
        const char *base = strrchr(argv[i], '/');
        replay(argv[i], base ? base + 1 : argv[i], g, r, verbose, &o);
        files++;
    }
    if (!files) {
        DIR *d = opendir(RT_SCENES);
        REQUIRE(d != NULL);
        char **names = NULL;
        size_t n = 0;
        struct dirent *e;
        while ((e = readdir(d))) {
            size_t l = strlen(e->d_name);
            if (l < 5 || strcmp(e->d_name + l - 5, ".json") != 0) continue;
            names = realloc(names, (n + 1) * sizeof *names);
            names[n++] = strdup(e->d_name);
        }
        closedir(d);
        qsort(names, n, sizeof *names, cmp_str);
        for (size_t i = 0; i < n; i++) {
            char path[1024];
            snprintf(path, sizeof path, "%s/%s", RT_SCENES, names[i]);
            replay(path, names[i], g, r, verbose, &o);
            free(names[i]);
        }
        free(names);
        printf("%zu scene files replayed\n", n);
        CHECKF(n > 0, "no scene files in %s", RT_SCENES);
    }
    hp_renderer_free(r);
    rt_geos_free(g);
    return hp_test_report("test_render_replay");
}
