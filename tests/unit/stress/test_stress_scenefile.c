/*
 * test_stress_scenefile.c - float scene input spanning 1e-6 to 1e6 through the scene-file path
 * (api/scene_json.h quantises it). Random flat scenes are written as JSON in units u = 2^-20 ..
 * 2^0 (so coordinates run from about 1e-6 to 1e6), every coordinate jittered by up to 0.4 u so
 * that only the quantisation llround(v / u) recovers the grid scene; the file's render must be
 * exactly (canonical rings, bitwise) the render of the grid scene, which itself passes the GEOS
 * oracle and invariants. The default unit is the smallest power of two that fits; details below
 * it collapse and must be rejected with a message that names the place, and a given unit that
 * puts a coordinate off the grid is an error.
 */
#include <math.h>
#include <string.h>

#include "hp_test.h"
#include "rt_case.h"
#include "scene_json.h"
#include "st_util.h"

static void put(FILE *f, double v) {
    fprintf(f, "%.17g", v);
}

/* The flat scene in units u (z in zunit 1), jittered, with rt_flat's auxiliary curves. */
static char *scene_json(const rt_flat *s, double u, uint64_t *rng, int give_unit, size_t *len) {
    char *buf = NULL;
    FILE *f = open_memstream(&buf, len);
    fputs("{", f);
    if (give_unit) fprintf(f, "\"grid\": {\"unit\": %.17g, \"zunit\": 1}, ", u);
    fputs("\"surfaces\": [", f);
    for (size_t i = 0; i < s->npolys; i++) fprintf(f, "%s{\"id\": \"S%zu\"}", i ? ", " : "", i);
    fputs("], \"components\": [", f);
    for (size_t i = 0; i < s->npolys; i++) {
        const rt_poly *p = &s->polys[i];
        fprintf(f, "%s{\"name\": \"P%03zu\", \"boundaries\": [", i ? ", " : "", i);
        for (size_t j = 0; j < p->nrings; j++) {
            const rt_ring *r = &p->rings[j];
            int ccw = rt_ring_area2(r->xy, r->n) >= 0, on_left = r->hole ? !ccw : ccw;
            fprintf(f, "%s{\"closed\": true, \"%s\": \"S%d\", \"points\": [", j ? ", " : "",
                    on_left ? "left" : "right", (int)p->surface);
            for (size_t k = 0; k < r->n; k++) {
                fputs(k ? ", [" : "[", f);
                for (int c = 0; c < 2; c++) {
                    double jit = ((double)(st_rnd(rng) >> 11) * 0x1p-53 - 0.5) * 0.8;
                    put(f, (r->xy[2 * k + c] + jit) * u);
                    fputs(", ", f);
                }
                fprintf(f, "%d]", (int)p->z);
            }
            fputs("]}", f);
        }
        fputs("], \"aux\": [", f);
        for (size_t j = 0; j < p->nrings; j++) {
            hp_vertex a[3];
            rt_flat_ring_aux(s, p, &p->rings[j], a);
            fputs(j ? ", {\"points\": [" : "{\"points\": [", f);
            for (int k = 0; k < 3; k++) {
                fputs(k ? ", [" : "[", f);
                put(f, a[k].x * u);
                fputs(", ", f);
                put(f, a[k].y * u);
                fprintf(f, ", %d]", (int)a[k].z);
            }
            fputs("]}", f);
        }
        fputs("]}", f);
    }
    fputs("]}", f);
    fclose(f);
    return buf;
}

static void round_trip(void) {
    rt_geos *g = rt_geos_new();
    hp_renderer *r = hp_renderer_new(), *r2 = hp_renderer_new();
    int cases = 0;
    for (int k = 0; k < 240; k++) {
        uint64_t rng = 777000 + (uint64_t)k;
        rt_flat s;
        st_gen_flat(&rng, g, k % ST_FAMILIES, &s);
        double u = ldexp(1.0, -(int)(k % 21)); /* 2^0 .. 2^-20 */
        size_t len;
        char *json = scene_json(&s, u, &rng, 1, &len);
        hp_scenefile *sf = NULL;
        char err[512] = "";
        int rc = hp_scenefile_parse(json, len, &sf, err, sizeof err);
        CHECKF(rc == 0, "scene %d (unit 2^-%d): parse: %s", k, k % 21, err);
        rt_built b;
        REQUIRE(rt_flat_build(&s, 0, &b, err, sizeof err) == 0);
        hp_result want, got;
        if (rc == 0) {
            CHECK(hp_scenefile_unit(sf) == u);
            int r1 = hp_render(r, &b.scene, 0, &want, err, sizeof err);
            int r2c = hp_render(r2, hp_scenefile_scene(sf), 0, &got, err, sizeof err);
            CHECKF(r1 == 0 && r2c == 0, "scene %d: render: %s", k, err);
            if (r1 == 0 && r2c == 0) {
                st_canon a, c;
                char msg[300];
                st_canon_make(&a, &want, NULL);
                st_canon_make(&c, &got, NULL);
                CHECKF(st_canon_equal(&a, &c, 0, msg, sizeof msg), "scene %d (unit 2^-%d): %s", k,
                       k % 21, msg);
                st_canon_free(&a);
                st_canon_free(&c);
                rt_oracle o = {.tol = 1e-9};
                rt_case_result cr;
                int st = rt_case_run(g, r, &s, 0, &o, &cr);
                CHECKF(st == RT_OK, "scene %d: grid scene: %s: %s", k, rt_stage_name(st), cr.msg);
            }
        }
        hp_scenefile_free(sf);
        rt_built_free(&b);
        free(json);
        rt_flat_free(&s);
        cases++;
    }
    printf("float round trips: %d scenes in units 2^0 .. 2^-20\n", cases);
    hp_renderer_free(r);
    hp_renderer_free(r2);
    rt_geos_free(g);
}

static void default_unit_and_errors(void) {
    /* 1e6 and 1e-6 in one file: the unit is 2 (1.2e6 / 1 would leave the grid), the 1e-6
     * triangle collapses to a point and is rejected, naming its place. */
    const char *span = "{\"components\": ["
                       "{\"name\": \"big\", \"boundaries\": [{\"closed\": true, \"left\": \"S\", "
                       "\"points\": [[-1e6, -1e6], [1.2e6, -1e6], [1e6, 1e6]]}]},"
                       "{\"name\": \"tiny\", \"boundaries\": [{\"closed\": true, \"left\": \"T\", "
                       "\"points\": [[1e-6, 1e-6, 1], [3e-6, 1e-6, 1], [2e-6, 4e-6, 1]]}]}]}";
    hp_scenefile *sf = NULL;
    char err[512] = "";
    int rc = hp_scenefile_parse(span, strlen(span), &sf, err, sizeof err);
    CHECKF(rc == HP_EINVAL && strstr(err, "components[1]") && strstr(err, "tiny"),
           "collapsed detail: rc %d: %s", rc, err);
    CHECK(hp_scenefile_default_unit(1.2e6) == 2 && hp_scenefile_default_unit(1e-6) == 0x1p-39);
    for (int e = -40; e <= 40; e++) { /* smallest power of two that fits, at every scale */
        double m = ldexp(1.0, e) * 1.37, un = hp_scenefile_default_unit(m);
        CHECKF(m / un <= HP_GRID_MAX && m / (un / 2) > HP_GRID_MAX, "default unit of %g: %g", m,
               un);
    }
    /* The same file without the tiny part: unit 2, and the output in input units is the grid
     * result times 2. */
    const char *big = "{\"components\": [{\"name\": \"big\", \"boundaries\": [{\"closed\": true, "
                      "\"left\": \"S\", \"points\": [[-1e6, -1e6], [1.2e6, -1e6], [1e6, 1e6]]}]}]}";
    rc = hp_scenefile_parse(big, strlen(big), &sf, err, sizeof err);
    CHECKF(rc == 0, "big: %s", err);
    if (rc == 0) {
        CHECK(hp_scenefile_unit(sf) == 2);
        hp_renderer *r = hp_renderer_new();
        hp_result res;
        REQUIRE(hp_render(r, hp_scenefile_scene(sf), 0, &res, err, sizeof err) == 0);
        CHECK(res.npolygons == 1 && res.npoints == 3);
        if (res.npoints == 3)
            CHECK(res.xy[0] == -500000 && res.xy[1] == -500000 && res.xy[2] == 600000);
        hp_renderer_free(r);
        hp_scenefile_free(sf);
    }
    /* A given unit of 1e-6 puts 1e6 at 1e12 grid units: an error naming the point. */
    const char *off = "{\"grid\": {\"unit\": 1e-6}, \"components\": [{\"name\": \"big\", "
                      "\"boundaries\": [{\"closed\": true, \"left\": \"S\", \"points\": "
                      "[[0, 0], [1e6, 0], [0, 1]]}]}]}";
    rc = hp_scenefile_parse(off, strlen(off), &sf, err, sizeof err);
    CHECKF(rc == HP_EINVAL && strstr(err, "components[0].boundaries[0].points[1]"),
           "off-grid unit: rc %d: %s", rc, err);
}

int main(void) {
    round_trip();
    default_unit_and_errors();
    return hp_test_report("test_stress_scenefile");
}
