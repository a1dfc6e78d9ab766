/*
 * fuzz_scene.c - libFuzzer target for the scene-file path of `handpose render --scene`: parse
 * (api/scene_json.h), render every scene that parses (validator on), check the result's
 * structure and write it as JSON and SVG. Parse and render either succeed or fail with a
 * negative code and a message; anything else aborts so the fuzzer reports it. Built with
 * -DHP_FUZZ_REPLAY it replays files instead (ctest runs it over corpus/).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_render.h"
#include "rt_boundary.h"
#include "scene_json.h"

#define EXPECT(cond)                                                                               \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "fuzz_scene: %s:%d: %s\n", __FILE__, __LINE__, #cond);                 \
            abort();                                                                               \
        }                                                                                          \
    } while (0)

static hp_renderer *renderer;

static void check_result(const hp_result *res, uint32_t nsurfaces) {
    for (uint32_t p = 0; p < res->npolygons; p++) {
        const hp_polygon *pg = &res->polygons[p];
        EXPECT(pg->surface >= 0 && (uint32_t)pg->surface < nsurfaces);
        EXPECT(pg->ring_count >= 1 && pg->ring_first + pg->ring_count <= res->nrings);
        for (uint32_t r = 0; r < pg->ring_count; r++) {
            const hp_ring *g = &res->rings[pg->ring_first + r];
            EXPECT(g->count >= 3 && (uint64_t)g->first + g->count <= res->npoints);
            for (uint32_t k = 0; k < g->count; k++) {
                const double *u = &res->xy[2 * (size_t)(g->first + k)];
                EXPECT(u[0] >= -HP_GRID_MAX && u[0] <= HP_GRID_MAX && u[1] >= -HP_GRID_MAX &&
                       u[1] <= HP_GRID_MAX);
            }
            /* outer rings counter-clockwise, holes clockwise, decided exactly: a sum in doubles
             * gave 0 for a sliver of exact area 1.85e-6 at x = -524289 (corpus file
             * sliver-far-from-the-origin-whose-double-area-is-zero.json) */
            int sign = hp_ring_area_sign(&res->xy[2 * (size_t)g->first], g->count);
            EXPECT(r == 0 ? sign > 0 : sign < 0);
        }
        if (p > 0) EXPECT(res->polygons[p - 1].surface <= pg->surface);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    if (!renderer) renderer = hp_renderer_new();
    EXPECT(renderer);
    if (size > 1 << 16) return 0; /* the renderer is superlinear; keep each input fast */
    hp_scenefile *sf = NULL;
    char err[512] = "";
    int rc = hp_scenefile_parse((const char *)data, size, &sf, err, sizeof err);
    if (rc) {
        EXPECT(rc < 0 && sf == NULL && err[0] != 0 && hp_strerror(rc) != NULL);
        return 0;
    }
    EXPECT(sf != NULL);
    const hp_scene *sc = hp_scenefile_scene(sf);
    EXPECT(sc && sc->nsurfaces == hp_scenefile_nsurfaces(sf));
    EXPECT(hp_scenefile_unit(sf) > 0 && hp_scenefile_zunit(sf) > 0);
    for (uint32_t i = 0; i < sc->nsurfaces; i++) {
        const char *c = hp_scenefile_surface_color(sf, i);
        EXPECT(hp_scenefile_surface_name(sf, i) && c && strlen(c) == 7 && c[0] == '#');
        EXPECT(hp_scenefile_surface_index(sf, hp_scenefile_surface_name(sf, i)) == (int32_t)i);
    }
    hp_result res;
    err[0] = 0;
    rc = hp_render(renderer, sc, HP_RENDER_SELF_CHECK | HP_RENDER_BOUNDARY, &res, err, sizeof err);
    if (rc) {
        /* HP_EINTERNAL is a broken invariant of the renderer: a finding */
        EXPECT(rc < 0 && rc != HP_EINTERNAL && err[0] != 0);
    } else {
        check_result(&res, sc->nsurfaces);
        /* the labelled boundary gives every surface its polygons' area */
        EXPECT(rt_check_boundary(&res, sc->nsurfaces, err, sizeof err) == 1);
        FILE *f = fopen("/dev/null", "w");
        EXPECT(f);
        EXPECT(hp_scenefile_write_json(f, sf, &res) == 0);
        EXPECT(hp_scenefile_write_svg(f, sf, &res) == 0);
        fclose(f);
    }
    hp_scenefile_free(sf);
    return 0;
}

#ifdef HP_FUZZ_REPLAY
#include "fuzz_replay.h"
int main(int argc, char **argv) {
    int rc = fuzz_replay_main("fuzz_scene", argc, argv);
    hp_renderer_free(renderer);
    return rc;
}
#endif
