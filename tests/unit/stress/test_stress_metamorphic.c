/*
 * test_stress_metamorphic.c - metamorphic relations of the renderer on random flat scenes of
 * four families (general, coarse grid, slivers, fans): rotating the whole 3-D scene by 90, 180
 * and 270 degrees about the view axis, mirroring it, translating it by whole grid units, and
 * permuting the component array, the order of rings and their starting points gives exactly the
 * correspondingly transformed output (canonical rings compared bitwise; under translation the
 * non-integer coordinates, crossings rounded to double, may differ by that rounding). Identity
 * with permutations must give a bitwise identical result.
 */
#include <string.h>

#include "hp_test.h"
#include "st_util.h"

/* The largest translation that keeps the scene and its aux hub on the grid. */
static void room(const rt_flat *s, int32_t lo[2], int32_t hi[2]) {
    int32_t bb[4];
    rt_flat_bbox(s, bb);
    lo[0] = -HP_GRID_MAX - (bb[0] - 16), hi[0] = HP_GRID_MAX - bb[2];
    lo[1] = -HP_GRID_MAX - (bb[1] - 8), hi[1] = HP_GRID_MAX - bb[3];
}

int main(void) {
    rt_geos *g = rt_geos_new();
    hp_renderer *r = hp_renderer_new();
    REQUIRE(g && r);
#ifdef __SANITIZE_ADDRESS__
    const int per_family = 60;
#else
    const int per_family = 250;
#endif
    size_t checks = 0, failures = 0;
    for (int fam = 0; fam < ST_FAMILIES; fam++)
        for (int k = 0; k < per_family; k++) {
            uint64_t rng = 1000003ull * (uint64_t)(fam + 1) + (uint64_t)k;
            rt_flat s;
            st_gen_flat(&rng, g, fam, &s);
            int32_t lo[2], hi[2];
            room(&s, lo, hi);
            st_map maps[8];
            int nm = 0;
            for (int rot = 0; rot < 4; rot++)
                for (int mir = 0; mir < 2; mir++)
                    if (rot || mir) maps[nm++] = st_map_make(rot, mir, 0, 0);
            /* a shift by whole units (the rotations move the scene about the origin, so the
             * shift goes alone) */
            maps[nm++] = st_map_make(0, 0, (int32_t)st_rndi(&rng, lo[0], hi[0]),
                                     (int32_t)st_rndi(&rng, lo[1], hi[1]));
            for (int m = 0; m < nm; m++) {
                char msg[400];
                int rc = st_metamorphic(r, &s, &maps[m], &rng, msg, sizeof msg);
                checks++;
                CHECKF(rc == 1, "%s scene %d, map rot/mirror [%d %d %d %d] + (%d, %d): %s",
                       st_family_name(fam), k, maps[m].m[0], maps[m].m[1], maps[m].m[2],
                       maps[m].m[3], (int)maps[m].t[0], (int)maps[m].t[1], msg);
                failures += rc != 1;
            }
            /* Permutations alone: the raw result, bitwise. */
            st_map id = st_map_make(0, 0, 0, 0);
            size_t perm[16];
            for (size_t i = 0; i < s.npolys; i++) perm[i] = s.npolys - 1 - i;
            rt_built a, b;
            char err[256];
            REQUIRE(st_build_mapped(&s, &id, NULL, 0, &a, err, sizeof err) == 0);
            REQUIRE(st_build_mapped(&s, &id, perm, 1, &b, err, sizeof err) == 0);
            hp_result ra, rb;
            hp_renderer *r2 = hp_renderer_new();
            int ok = hp_render(r, &a.scene, HP_RENDER_SELF_CHECK, &ra, err, sizeof err) == 0 &&
                     hp_render(r2, &b.scene, HP_RENDER_SELF_CHECK, &rb, err, sizeof err) == 0;
            CHECKF(ok, "%s scene %d: render: %s", st_family_name(fam), k, err);
            if (ok) {
                int same = ra.npolygons == rb.npolygons && ra.nrings == rb.nrings &&
                           ra.npoints == rb.npoints &&
                           !memcmp(ra.polygons, rb.polygons, ra.npolygons * sizeof *ra.polygons) &&
                           !memcmp(ra.rings, rb.rings, ra.nrings * sizeof *ra.rings) &&
                           !memcmp(ra.xy, rb.xy, 2 * ra.npoints * sizeof *ra.xy);
                CHECKF(same, "%s scene %d: permuted input changes the result", st_family_name(fam),
                       k);
                checks++;
            }
            hp_renderer_free(r2);
            rt_built_free(&a);
            rt_built_free(&b);
            rt_flat_free(&s);
        }
    printf("metamorphic: %zu checks over %d scenes, %zu failed\n", checks, 4 * per_family,
           failures);
    hp_renderer_free(r);
    rt_geos_free(g);
    return hp_test_report("test_stress_metamorphic");
}
