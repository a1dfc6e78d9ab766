/*
 * campaign.c - the randomised differential campaign: random flat scenes of four families
 * (general, coarse grid, slivers, fans), each rendered and checked against the output
 * invariants and the GEOS oracle (rt_case_run; every 8th scene also against the painter's
 * raster), and under one random metamorphic map (rotation, mirror or whole-unit shift, with
 * permuted inputs). Scene k uses seed S + k, so any failure replays alone with --seed S+k
 * --scenes 1.
 *
 * Usage: campaign --scenes N --seed S [--seconds T] [--save DIR]
 * Stops after N scenes or T seconds, whichever comes first; prints scenes tried, failures per
 * family and stage, and the rate; exits 1 on any failure. --save writes each failing scene as
 * a scene file DIR/campaign-SEED.json.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "rt_case.h"
#include "st_util.h"

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int usage(void) {
    fprintf(stderr, "usage: campaign --scenes N --seed S [--seconds T] [--save DIR]\n");
    return 2;
}

int main(int argc, char **argv) {
    unsigned long long scenes = 0, seed = 0;
    double seconds = 0;
    const char *save = NULL;
    int have_n = 0, have_s = 0;
    for (int i = 1; i < argc; i++) {
        char *end = NULL;
        if (i + 1 >= argc) return usage();
        if (!strcmp(argv[i], "--scenes"))
            scenes = strtoull(argv[++i], &end, 10), have_n = 1;
        else if (!strcmp(argv[i], "--seed"))
            seed = strtoull(argv[++i], &end, 10), have_s = 1;
        else if (!strcmp(argv[i], "--seconds"))
            seconds = strtod(argv[++i], &end);
        else if (!strcmp(argv[i], "--save"))
            save = argv[++i];
        else
            return usage();
        if (end && *end) return usage();
    }
    if (!have_n || !have_s || seconds < 0) return usage();
    rt_geos *g = rt_geos_new();
    hp_renderer *r = hp_renderer_new();
    if (!g || !r) return 1;
    unsigned long long tried = 0, failed = 0, fam_n[ST_FAMILIES] = {0}, fam_f[ST_FAMILIES] = {0};
    unsigned long long stage_f[RT_CRASH + 2] = {0}; /* last slot: the metamorphic check */
    unsigned long long rounding = 0; /* metamorphic failures that vanish within the rounding */
    double t0 = now_s(), worst = 0;
    for (unsigned long long k = 0; k < scenes; k++) {
        if (seconds > 0 && (k & 15) == 0 && now_s() - t0 > seconds) break;
        uint64_t rng = seed + k;
        int fam = (int)((seed + k) % ST_FAMILIES);
        rt_flat s;
        st_gen_flat(&rng, g, fam, &s);
        rt_oracle o = {.tol = 1e-9, .raster = (k % 8 == 0) ? 64 : 0};
        rt_case_result cr;
        int st = rt_case_run(g, r, &s, 0, &o, &cr);
        if (o.max_rel > worst) worst = o.max_rel;
        char msg[400] = "";
        int meta = 1;
        if (st == RT_OK) {
            int rot = (int)st_rndi(&rng, 0, 3), mir = (int)st_rndi(&rng, 0, 1);
            st_map m = st_map_make(rot, mir, 0, 0);
            if (!rot && !mir) { /* a shift that keeps the scene and its hub on the grid */
                int32_t bb[4];
                rt_flat_bbox(&s, bb);
                m.t[0] = (int32_t)st_rndi(&rng, -HP_GRID_MAX - bb[0] + 16, HP_GRID_MAX - bb[2]);
                m.t[1] = (int32_t)st_rndi(&rng, -HP_GRID_MAX - bb[1] + 8, HP_GRID_MAX - bb[3]);
            }
            meta = st_metamorphic(r, &s, &m, &rng, msg, sizeof msg);
        }
        tried++;
        fam_n[fam]++;
        if (meta == 2) rounding++;
        if (st != RT_OK || meta != 1) {
            failed++;
            fam_f[fam]++;
            stage_f[st != RT_OK ? st : RT_CRASH + 1]++;
            fprintf(stderr, "campaign: seed %llu (%s): %s: %s\n", seed + k, st_family_name(fam),
                    st != RT_OK ? rt_stage_name(st) : "metamorphic", st != RT_OK ? cr.msg : msg);
            if (save) {
                char path[1024];
                mkdir(save, 0777);
                snprintf(path, sizeof path, "%s/campaign-%llu.json", save, seed + k);
                rt_flat_save(path, &s, 0);
            }
        }
        rt_flat_free(&s);
    }
    double dt = now_s() - t0;
    printf("campaign: %llu scenes tried (seeds %llu..%llu), %llu failed, %.1f s, %.0f scenes/s\n",
           tried, seed, seed + (tried ? tried - 1 : 0), failed, dt, dt > 0 ? tried / dt : 0.0);
    for (int f = 0; f < ST_FAMILIES; f++)
        printf("  %-8s %llu scenes, %llu failed\n", st_family_name(f), fam_n[f], fam_f[f]);
    for (int st = 1; st <= RT_CRASH + 1; st++)
        if (stage_f[st])
            printf("  failures at %s: %llu\n", st <= RT_CRASH ? rt_stage_name(st) : "metamorphic",
                   stage_f[st]);
    printf("  of the metamorphic failures, %llu are equal within the output's rounding of "
           "crossings (tests/unit/stress/pending/README.md)\n",
           rounding);
    printf("  largest GEOS difference %.3g of the bbox area\n", worst);
    hp_renderer_free(r);
    rt_geos_free(g);
    return failed ? 1 : 0;
}
