/*
 * test_render_fixtures.c - the polygon-boolean suites in HP_FIXTURES as hidden-surface scenes.
 * The inputs of a case are flat polygons at depths in input order (the first at the back, each
 * later one nearer), quantised with the scene-file rule (the smallest power-of-two unit that
 * puts the case's largest |coordinate - centre of its bbox| within HP_GRID_MAX). Then:
 *  - the result must satisfy the output invariants and equal the GEOS oracle (computed on the
 *    quantised inputs) within 1e-9 of the bbox area;
 *  - the visible part of the first input must match the library's `difference`, the hidden part
 *    of the first its `intersection` (two inputs only), the union of all visible regions its
 *    `union`. The libraries worked on the unquantised inputs, so the tolerance is the area that
 *    quantisation can move: 1e-6 of the bbox area + the inputs' perimeter times one grid unit
 *    (each vertex moves by at most 0.71 units) + the perimeter times the library's snapping
 *    precision when it states one.
 * Inputs that are not valid surfaces must be rejected: exactly the cases in `expected_invalid`.
 * Usage: test_render_fixtures [-v] [CASE ...] (-v prints every case). With RT_FIXTURE_ORIGIN0=1
 * the cases are quantised around (0, 0) as the scene parser would (coarser for data far from the
 * origin): an exploration mode that only asserts crashes and wrong output of accepted cases.
 */
#include <dirent.h>
#include <math.h>
#include <string.h>
#include <sys/stat.h>

#include "hp_test.h"
#include "rt_case.h"
#include "rt_geojson.h"
#include "scene_json.h"

#define TOL 1e-9

typedef struct expected_invalid {
    const char *name;
    const char *reason;
} expected_invalid;

/*
 * Cases that are not valid surfaces for the renderer (as quantised), each with why. They must be
 * refused. A case not listed here that GEOS also calls invalid may be refused (with a message):
 * so a fixture folder that grows by such a case stays green. Not so the cases of must_draw.
 */
static const expected_invalid expected_invalid_cases[] = {
    {"polyclip-ts/clean-degenerate-polygon", "a ring of fewer than 3 distinct points (no area)"},
    {"polyclip-ts/clean-multipoly-with-polys-overlapping", "two parts of one MultiPolygon overlap"},
    {"polyclip-ts/clean-poly-with-interior-ring-overlapping-exterior",
     "a hole overlaps its outer ring"},
    {"polyclip-ts/clean-poly-with-interior-ring-splitting-exterior",
     "a hole shares edges with its outer ring, splitting it"},
    {"polyclip-ts/clean-poly-with-interior-ring-touching-exterior",
     "a hole runs along its outer ring (not inside it)"},
    {"polyclip-ts/clean-poly-with-interior-rings-overlapping", "two holes overlap"},
    {"polyclip-ts/clean-poly-with-non-self-closing-rings", "a ring is not closed"},
    {"polyclip-ts/coincident-with-invalid-segments", "rings of one polygon overlap"},
    {"polyclip-ts/infinitely-thin-polygon", "a ring doubles back on itself (zero-width spike)"},
    {"polyclip-ts/issue-101-1", "a hole ring is not simple"},
    {"polyclip-ts/issue-101-2", "a ring is not closed"},
    {"polyclip-ts/issue-141", "a ring is not closed"},
    {"polyclip-ts/issue-36", "a ring is not simple (crosses itself)"},
    {"polyclip-ts/issue-60-6", "two holes share a segment"},
    {"polyclip-ts/issue-61", "rings of one polygon overlap"},
    {"polyclip-ts/issue-61-2", "rings of one polygon overlap"},
    {"polyclip-ts/issue-62", "rings of one polygon overlap"},
    {"polyclip-ts/issue-62-2", "rings of one polygon share a segment"},
    {"polyclip-ts/issue-68", "rings of one polygon share a segment"},
    {"polyclip-ts/issue-68-1", "a ring is not simple (crosses itself)"},
    {"polyclip-ts/issue-75", "a ring is not closed"},
    {"polyclip-ts/issue-78", "a ring is not simple (crosses itself)"},
    {"polyclip-ts/issue-85", "a ring is not simple (crosses itself)"},
    {"polyclip-ts/issue-90", "a ring of fewer than 3 distinct points"},
    {"polyclip-ts/issue-93", "a ring of fewer than 3 distinct points"},
    {"polyclip-ts/issue-96-1", "a ring is not simple (crosses itself)"},
    {"polyclip-ts/multipoly-with-self-crossing-rings", "self-crossing rings"},
    {"polyclip-ts/nearly-vertical-segment", "a ring is not simple (crosses itself)"},
    {"polyclip-ts/non-zero-rule-not-even-odd", "a self-crossing star ring (non-zero vs even-odd)"},
    {"polyclip-ts/parallel-lines-with-crossing", "rings of one polygon overlap"},
    {"polyclip-ts/right-sweep-events-change-ordering", "a ring is not simple (crosses itself)"},
    {"polyclip-ts/rings-with-no-area", "rings of fewer than 3 distinct points (no area)"},
    {"polyclip-ts/split-almost-vertical-segment", "rings of one polygon overlap"},
    {"polyclip-ts/subtract-same-shape-multiple-times", "the same ring twice in one MultiPolygon"},
    {"polyclip-ts/thin-vertical-triangle", "a ring is not simple (crosses itself)"},
    {"polyclip-ts/thin-vertical-triangle-2", "a ring of fewer than 3 distinct points"},
    {"polyclip-ts/three-triangles", "a ring is not closed"},
    {"polyclip-ts/union-same-shape-multiple-times", "a ring is not closed"},
    {"martinez/collapsed_edges_removed.geojson", "a ring is not closed"},
    {"martinez/daef_polygonwithholes_holed.geojson", "a hole is not inside one outer ring"},
    {"martinez/disjoint_union_nesting.geojson", "rings of one polygon overlap"},
    {"martinez/hourglasses.geojson", "self-crossing (hourglass) rings"},
    {"martinez/issue71.geojson", "rings of one polygon overlap"},
    {"martinez/issue76.geojson", "a ring is not closed"},
    {NULL, NULL},
};
/* GEOS calls these invalid, but their rings touch themselves at a vertex without crossing: their
 * even-odd region is well defined and the renderer must draw it. */
static const char *const must_draw[] = {
    "polyclip-ts/self-intersects-but-doesnt-cross-1",
    "polyclip-ts/self-intersects-but-doesnt-cross-2",
    "polyclip-ts/issue-111",
    NULL,
};

static int is_must_draw(const char *name) {
    for (size_t i = 0; must_draw[i]; i++)
        if (strcmp(must_draw[i], name) == 0) return 1;
    return 0;
}

#define NINVALID (sizeof expected_invalid_cases / sizeof expected_invalid_cases[0] - 1)

static const char *invalid_reason(const char *name) {
    for (size_t i = 0; expected_invalid_cases[i].name; i++)
        if (strcmp(expected_invalid_cases[i].name, name) == 0)
            return expected_invalid_cases[i].reason;
    return NULL;
}

static rt_geos *geos;
static hp_renderer *renderer;
static rt_oracle oracle = {.tol = TOL};
static int verbose;
static int origin0; /* RT_FIXTURE_ORIGIN0=1: quantise around (0, 0), as the scene parser does */
static double lib_max_rel;
static size_t ncases, nrejected, naccepted, nlib_odd;

/*
 * Compares a region of the result with a library result. `ref` is the same operation done by
 * GEOS on the unquantised inputs: where the library disagrees with it as much as with us, the
 * fixture, not the renderer, is the odd one out (reported, not failed).
 */
static void compare_lib(const char *name, const char *what, GEOSGeometry *got,
                        const GEOSGeometry *ref, const rt_ggeom *want_geom, double ox, double oy,
                        double unit, double bbox, double slack) {
    if (want_geom->known_wrong) {
        if (verbose) printf("    %s: skipped, the fixture says its result is wrong\n", what);
        return;
    }
    GEOSGeometry *want = rt_geos_ggeom(geos, want_geom, ox, oy, 1.0 / unit);
    double d = rt_geos_symdiff_area(geos, got, want);
    double dref = ref ? rt_geos_symdiff_area(geos, ref, want) : -1;
    CHECKF(d >= 0, "%s: %s: GEOS failed: %s", name, what, rt_geos_error(geos));
    double tol = 1e-6 * bbox + slack;
    if (d >= 0) {
        double rel = d / bbox;
        if (d > tol && dref > tol) {
            nlib_odd++;
            printf("note: %s: %s: the library result differs from GEOS on the unquantised inputs "
                   "by %.3g of the bbox (and from the renderer by %.3g): fixture not used\n",
                   name, what, dref / bbox, rel);
        } else {
            if (rel > lib_max_rel) lib_max_rel = rel;
            CHECKF(d <= tol,
                   "%s: %s differs from the library result by area %.6g (%.3g of the "
                   "bbox, tolerance %.6g)",
                   name, what, d, rel, tol);
        }
        if (verbose)
            printf("    %s: symmetric difference %.3g (tolerance %.3g, GEOS unquantised %.3g)\n",
                   what, d, tol, dref);
    }
    rt_geos_destroy(geos, want);
}

/* GEOS's own boolean on the unquantised inputs, in grid units: 'd', 'i' or 'u'. */
static GEOSGeometry *reference(const rt_gfile *in, size_t n, double ox, double oy, double unit,
                               char op) {
    GEOSContextHandle_t ctx = rt_geos_ctx(geos);
    GEOSGeometry *acc = n ? rt_geos_ggeom(geos, &in->geoms[0], ox, oy, 1.0 / unit) : NULL;
    for (size_t i = 1; i < n && acc; i++) {
        GEOSGeometry *g = rt_geos_ggeom(geos, &in->geoms[i], ox, oy, 1.0 / unit);
        GEOSGeometry *x = !g          ? NULL
                          : op == 'd' ? GEOSDifference_r(ctx, acc, g)
                          : op == 'i' ? GEOSIntersection_r(ctx, acc, g)
                                      : GEOSUnion_r(ctx, acc, g);
        rt_geos_destroy(geos, g);
        rt_geos_destroy(geos, acc);
        acc = x;
    }
    return acc;
}

/* Shrinks a failing case and writes it to RT_FAIL_DIR for the fixtures folder. */
static void save_failure(const char *name, const rt_flat *s, int stage) {
    rt_flat t;
    rt_flat_copy(&t, s);
    rt_case_shrink(geos, renderer, &t, 0, TOL, stage, 1);
    mkdir(RT_FAIL_DIR, 0777);
    char path[1024], flat[256];
    snprintf(flat, sizeof flat, "%s", name);
    for (char *c = flat; *c; c++)
        if (*c == '/') *c = '-';
    snprintf(path, sizeof path, "%s/fixture-%s-%s.json", RT_FAIL_DIR, flat, rt_stage_name(stage));
    rt_flat_save(path, &t, 0);
    fprintf(stderr, "  %s: shrunk to %zu polygons, saved %s\n", name, t.npolys, path);
    rt_flat_free(&t);
}

/*
 * One case: inputs [0, ninputs) of `in`; expected results by operation name (NULL if absent).
 */
static void run_case(const char *name, const rt_gfile *in, size_t ninputs, const rt_ggeom *diff,
                     const rt_ggeom *inter, const rt_ggeom *uni) {
    ncases++;
    double ox, oy, maxabs;
    rt_gfile_frame(in, 0, ninputs, &ox, &oy, &maxabs);
    if (origin0) { /* the scene-file rule literally: no recentring (exploration only) */
        ox = oy = 0;
        maxabs = rt_gfile_maxabs(in, 0, ninputs);
    }
    double unit = hp_scenefile_default_unit(maxabs);
    rt_flat s;
    rt_gfile_to_flat(in, 0, ninputs, ox, oy, unit, &s);
    /* Quantising without recentring collapses small features: validity is not checked then. */
    const char *reason = origin0 ? NULL : invalid_reason(name);
    char why[256] = "";
    int gv = rt_geos_flat_valid(geos, &s, why, sizeof why);

    /* In a child first: a crash of the renderer must not end the run. */
    rt_case_result cr;
    int st = rt_case_run_isolated(geos, renderer, &s, 0, TOL, &cr);
    if (verbose)
        printf("%s: %zu inputs, unit 2^%d, valid %d%s%s, %s %s\n", name, ninputs, (int)log2(unit),
               gv, gv != 1 ? ": " : "", gv != 1 ? why : "", rt_stage_name(st), cr.msg);
    if (st == RT_CRASH) {
        CHECKF(0, "%s: the renderer crashed (%s)", name, cr.msg);
        save_failure(name, &s, st);
        rt_flat_free(&s);
        return;
    }
    int rejected = st == RT_BUILD || st == RT_RENDER;
    CHECKF(!reason || gv != 1, "%s: listed as invalid (%s) but it is a valid surface", name,
           reason);
    if (reason) {
        CHECKF(rejected, "%s: expected invalid (%s) but accepted (%s)", name, reason,
               rt_stage_name(st));
        if (rejected) CHECKF(cr.msg[0] != 0, "%s: rejected without a message", name);
    } else {
        int may_refuse = origin0 || (gv != 1 && !is_must_draw(name));
        CHECKF(!rejected || may_refuse, "%s: a valid case was rejected: %s%s%s", name, cr.msg,
               gv != 1 ? " [the quantised input is not a valid surface: " : "", gv != 1 ? why : "");
        if (rejected && may_refuse && !origin0)
            CHECKF(cr.msg[0] != 0, "%s: rejected without a message", name);
        if (rejected && gv == 1) save_failure(name, &s, st);
    }
    if (rejected) {
        nrejected++;
        rt_flat_free(&s);
        return;
    }
    naccepted++;
    CHECKF(st == RT_OK || reason, "%s: %s: %s", name, rt_stage_name(st), cr.msg);
    if (st == RT_CHECK || st == RT_ORACLE) save_failure(name, &s, st);

    rt_built b;
    char err[512] = "";
    int rc = rt_flat_build(&s, 0, &b, err, sizeof err);
    hp_result res;
    if (rc == 0) rc = hp_render(renderer, &b.scene, HP_RENDER_SELF_CHECK, &res, err, sizeof err);
    if (rc == 0) { /* the oracle again, in this process, for the largest difference */
        char msg[512];
        rt_geos_oracle(geos, &s, &res, &oracle, msg, sizeof msg);
    }
    double bbox = rt_flat_bbox_area(&s);
    double prec = 0;
    const rt_ggeom *all[3] = {diff, inter, uni};
    for (int k = 0; k < 3; k++)
        if (all[k] && all[k]->precision > prec) prec = all[k]->precision;
    double per = rt_gfile_perimeter(in, 0, ninputs, 1.0 / unit);
    double slack = per * (1.0 + prec / unit);
    if (rc == 0 && diff) {
        GEOSGeometry *vis0 = rt_geos_result(geos, &res, s.polys[0].surface);
        GEOSGeometry *ref = reference(in, ninputs, ox, oy, unit, 'd');
        compare_lib(name, "visible part of the first vs difference", vis0, ref, diff, ox, oy, unit,
                    bbox, slack);
        rt_geos_destroy(geos, vis0);
        rt_geos_destroy(geos, ref);
    }
    if (rc == 0 && inter && ninputs == 2) {
        GEOSGeometry *vis0 = rt_geos_result(geos, &res, s.polys[0].surface);
        GEOSGeometry *p0 = rt_geos_poly(geos, &s.polys[0]);
        GEOSGeometry *hidden = vis0 && p0 ? GEOSDifference_r(rt_geos_ctx(geos), p0, vis0) : NULL;
        GEOSGeometry *ref = reference(in, ninputs, ox, oy, unit, 'i');
        compare_lib(name, "hidden part of the first vs intersection", hidden, ref, inter, ox, oy,
                    unit, bbox, slack);
        rt_geos_destroy(geos, ref);
        rt_geos_destroy(geos, vis0);
        rt_geos_destroy(geos, p0);
        rt_geos_destroy(geos, hidden);
    }
    if (rc == 0 && uni) {
        GEOSGeometry *u = rt_geos_result(geos, &res, HP_NONE);
        GEOSGeometry *ref = reference(in, ninputs, ox, oy, unit, 'u');
        compare_lib(name, "union of the visible regions vs union", u, ref, uni, ox, oy, unit, bbox,
                    slack);
        rt_geos_destroy(geos, u);
        rt_geos_destroy(geos, ref);
    }
    rt_built_free(&b);
    rt_flat_free(&s);
}

static int wanted(int argc, char **argv, const char *name) {
    int any = 0;
    for (int i = 1; i < argc; i++) {
        if (argv[i][0] == '-') continue;
        any = 1;
        if (strcmp(argv[i], name) == 0) return 1;
    }
    return !any;
}

static int load_optional(const char *dir, const char *file, rt_gfile *out) {
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, file);
    struct stat st;
    if (stat(path, &st) != 0) return 0;
    char err[256];
    int rc = rt_geojson_load(path, out, err, sizeof err);
    CHECKF(rc == 0, "%s", err);
    return rc == 0 && out->ngeoms > 0;
}

static int cmp_str(const void *a, const void *b) {
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Sorted entries of a folder (names only), so that failures come in a stable order. */
static char **list_dir(const char *path, size_t *n) {
    *n = 0;
    DIR *d = opendir(path);
    if (!d) return NULL;
    char **names = NULL;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.') continue;
        names = realloc(names, (*n + 1) * sizeof *names);
        names[(*n)++] = strdup(e->d_name);
    }
    closedir(d);
    qsort(names, *n, sizeof *names, cmp_str);
    return names;
}

static void polyclip(int argc, char **argv) {
    char root[1024];
    snprintf(root, sizeof root, "%s/polyclip-ts/end-to-end", HP_FIXTURES);
    size_t n;
    char **names = list_dir(root, &n);
    CHECKF(names != NULL, "cannot list %s", root);
    for (size_t i = 0; i < n; i++) {
        char dir[1200], full[1300];
        snprintf(dir, sizeof dir, "%s/%s", root, names[i]);
        snprintf(full, sizeof full, "polyclip-ts/%s", names[i]);
        rt_gfile args = {0}, diff = {0}, inter = {0}, uni = {0}, all = {0};
        if (wanted(argc, argv, full) && load_optional(dir, "args.geojson", &args)) {
            int a = load_optional(dir, "all.geojson", &all);
            int d = load_optional(dir, "difference.geojson", &diff);
            int x = load_optional(dir, "intersection.geojson", &inter);
            int u = load_optional(dir, "union.geojson", &uni);
            /* all.geojson: every operation gives the same result */
            const rt_ggeom *gd = d ? &diff.geoms[0] : a ? &all.geoms[0] : NULL;
            const rt_ggeom *gx = x ? &inter.geoms[0] : a ? &all.geoms[0] : NULL;
            const rt_ggeom *gu = u ? &uni.geoms[0] : a ? &all.geoms[0] : NULL;
            run_case(full, &args, args.ngeoms, gd, gx, gu);
        }
        rt_gfile_free(&args);
        rt_gfile_free(&diff);
        rt_gfile_free(&inter);
        rt_gfile_free(&uni);
        rt_gfile_free(&all);
        free(names[i]);
    }
    free(names);
}

static void martinez(int argc, char **argv) {
    char root[1024];
    snprintf(root, sizeof root, "%s/martinez/genericTestCases", HP_FIXTURES);
    size_t n;
    char **names = list_dir(root, &n);
    CHECKF(names != NULL, "cannot list %s", root);
    for (size_t i = 0; i < n; i++) {
        size_t l = strlen(names[i]);
        char full[1300], path[1300], err[256];
        snprintf(full, sizeof full, "martinez/%s", names[i]);
        snprintf(path, sizeof path, "%s/%s", root, names[i]);
        if (l < 8 || strcmp(names[i] + l - 8, ".geojson") != 0 || !wanted(argc, argv, full)) {
            free(names[i]);
            continue;
        }
        rt_gfile g = {0};
        int rc = rt_geojson_load(path, &g, err, sizeof err);
        CHECKF(rc == 0, "%s", err);
        if (rc == 0 && g.ngeoms >= 2) {
            const rt_ggeom *gd = NULL, *gx = NULL, *gu = NULL;
            for (size_t k = 2; k < g.ngeoms; k++) {
                if (strcmp(g.geoms[k].op, "diff") == 0) gd = &g.geoms[k];
                if (strcmp(g.geoms[k].op, "intersection") == 0) gx = &g.geoms[k];
                if (strcmp(g.geoms[k].op, "union") == 0) gu = &g.geoms[k];
            }
            run_case(full, &g, 2, gd, gx, gu);
        }
        rt_gfile_free(&g);
        free(names[i]);
    }
    free(names);
}

int main(int argc, char **argv) {
    for (int i = 1; i < argc; i++)
        if (strcmp(argv[i], "-v") == 0) verbose = 1;
    origin0 = getenv("RT_FIXTURE_ORIGIN0") && atoi(getenv("RT_FIXTURE_ORIGIN0"));
    geos = rt_geos_new();
    renderer = hp_renderer_new();
    REQUIRE(geos && renderer);
    polyclip(argc, argv);
    martinez(argc, argv);
    printf("%zu cases: %zu accepted, %zu rejected (%zu listed as invalid)\n", ncases, naccepted,
           nrejected, NINVALID);
    printf("largest difference: oracle %.3g, libraries %.3g of the bbox area; %zu library "
           "results that GEOS disagrees with were not used\n",
           oracle.max_rel, lib_max_rel, nlib_odd);
    hp_renderer_free(renderer);
    rt_geos_free(geos);
    return hp_test_report("test_render_fixtures");
}
