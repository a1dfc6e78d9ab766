/* test_scenefile.c - the scene-file parser (strictness, messages, units) and the writers. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hp_test.h"
#include "scene_json.h"
#include "svg.h"

static hp_scenefile *parse_ok(const char *json) {
    hp_scenefile *sf = NULL;
    char err[256] = "";
    int rc = hp_scenefile_parse(json, strlen(json), &sf, err, sizeof err);
    CHECKF(rc == 0 && sf, "rc %d: %s\n  in %s", rc, err, json);
    return rc == 0 ? sf : NULL;
}

/* Parsing must fail with a message containing `want`. */
static void parse_bad(const char *json, const char *want) {
    hp_scenefile *sf = NULL;
    char err[256] = "";
    int rc = hp_scenefile_parse(json, strlen(json), &sf, err, sizeof err);
    CHECKF(rc < 0 && !sf, "accepted: %s", json);
    CHECKF(strstr(err, want) != NULL, "message \"%s\" lacks \"%s\"", err, want);
    hp_scenefile_free(sf);
}

#define SQ(z) "[[0,0," #z "],[1,0," #z "],[1,1," #z "],[0,1," #z "]]"

static void test_valid(void) {
    const char *json =
        "{\"surfaces\": [{\"id\": \"B\", \"color\": \"#ABC\"}],"
        " \"components\": [{\"name\": \"one\", \"boundaries\": [{\"points\": " SQ(
            2) ", \"closed\": true, \"left\": \"A\", \"right\": null}],"
               " \"aux\": [{\"points\": [[0,0,2],[-3,-1,0]]}]},"
               " {\"name\": \"two\", \"boundaries\": [{\"points\": [[0.5,0.5],[3,0.5],"
               "[3,3],[0.5,3]], \"closed\": true, \"right\": \"B\", \"left\": null}],"
               " \"aux\": [{\"points\": [[0.5,0.5],[-3,-1,0]]}]}]}";
    hp_scenefile *sf = parse_ok(json);
    if (!sf) return;
    CHECK(hp_scenefile_nsurfaces(sf) == 2);
    CHECK(strcmp(hp_scenefile_surface_name(sf, 0), "B") == 0);
    CHECK(strcmp(hp_scenefile_surface_color(sf, 0), "#aabbcc") == 0);
    CHECK(hp_scenefile_surface_index(sf, "A") == 1);
    CHECK(hp_scenefile_surface_index(sf, "C") == HP_NONE);
    CHECK(hp_svg_color_valid(hp_scenefile_surface_color(sf, 1)));
    /* max |x|,|y| = 3: 3 / 2^-18 = 786432 fits, 3 / 2^-19 does not. */
    CHECKF(hp_scenefile_unit(sf) == ldexp(1, -18), "unit %g", hp_scenefile_unit(sf));
    /* max |z| = 2: 2 / 2^-19 = 1048576 > HP_GRID_MAX, so 2^-18. */
    CHECKF(hp_scenefile_zunit(sf) == ldexp(1, -18), "zunit %g", hp_scenefile_zunit(sf));
    const hp_scene *sc = hp_scenefile_scene(sf);
    CHECK(sc->ncomponents == 2 && sc->nsurfaces == 2);
    hp_scenefile_free(sf);

    sf = parse_ok("{\"components\": [], \"grid\": {\"unit\": 0.5, \"zunit\": 2}}");
    if (sf) {
        CHECK(hp_scenefile_unit(sf) == 0.5 && hp_scenefile_zunit(sf) == 2);
        CHECK(hp_scenefile_scene(sf)->ncomponents == 0);
    }
    hp_scenefile_free(sf);
    CHECK(hp_scenefile_default_unit(0) == 1);
    CHECK(hp_scenefile_default_unit(HP_GRID_MAX) == 1);
    CHECK(hp_scenefile_default_unit(HP_GRID_MAX + 1.0) == 2);
    CHECK(hp_scenefile_default_unit(1e-300) * HP_GRID_MAX >= 1e-300);
    hp_scenefile_free(NULL);
}

/* \u0000 would end cJSON's copy of a string: "S\u0000x" was silently the surface "S". */
static void test_invalid_names(void) {
    parse_bad("{\"components\": [{\"name\": \"b\", \"boundaries\": [{\"points\": "
              "[[0,0],[1,0]], \"left\": \"S\\u0000x\"}]}]}",
              "(root): \\u0000 in a string at byte 81");
    parse_bad("{\"components\": [{\"points\\u0000x\": 1, \"name\": \"b\"}]}",
              "\\u0000 in a string at byte 24");
    /* an escaped backslash before "u0000" is the name's own text */
    hp_scenefile *sf = parse_ok("{\"components\": [{\"name\": \"a\\\\u0000\"}]}");
    CHECK(sf && strcmp(hp_scenefile_scene(sf)->components[0]->name, "a\\u0000") == 0);
    hp_scenefile_free(sf);
    /* names are short enough for messages, and without control characters */
    char json[1024], name[300];
    memset(name, 'n', sizeof name);
    name[HP_SCENE_NAME_MAX] = 0;
    snprintf(json, sizeof json, "{\"components\": [{\"name\": \"%s\"}]}", name);
    hp_scenefile_free(parse_ok(json));
    name[HP_SCENE_NAME_MAX] = 'n';
    name[HP_SCENE_NAME_MAX + 1] = 0;
    snprintf(json, sizeof json, "{\"components\": [{\"name\": \"%s\"}]}", name);
    parse_bad(json, "components[0].name: a name of 256 bytes (at most 255)");
    snprintf(json, sizeof json, "{\"surfaces\": [{\"id\": \"%s\"}], \"components\": []}", name);
    parse_bad(json, "surfaces[0].id: a name of 256 bytes");
    parse_bad("{\"components\": [{\"name\": \"a\\u001b[2J\"}]}",
              "components[0].name: control character U+001B in a name");
    /* C1 controls and the Unicode line separators too (CSI, NEL: 0xc2 0x9b, 0xc2 0x85) */
    parse_bad("{\"components\": [{\"name\": \"T\\u009b2J\"}]}",
              "components[0].name: control character U+009B");
    parse_bad("{\"components\": [{\"name\": \"T\xc2\x85line\"}]}", "control character U+0085");
    parse_bad("{\"surfaces\": [{\"id\": \"a\\u2029b\"}], \"components\": []}",
              "surfaces[0].id: control character U+2029");
    hp_scenefile_free(parse_ok("{\"components\": [{\"name\": \"\\u00a0\\u2027\\u202a\"}]}"));
    parse_bad("{\"components\": [{\"name\": \"b\", \"boundaries\": [{\"points\": "
              "[[0,0],[1,0]], \"right\": \"line\\nbreak\"}]}]}",
              "components[0].boundaries[0].right: control character U+000A");
    parse_bad("{\"components\": [{\"name\": \"b\", \"boundaries\": [{\"points\": "
              "[[0,0],[1,0]], \"left\": \"A\", \"right\": \"A\"}]}]}",
              "components[0].boundaries[0]: surface \"A\" on both sides (component \"b\")");
    /* a file too large to parse within bounded memory is refused before the parse */
    size_t nv = HP_SCENE_VALUES_MAX, len = 2 * nv + 64;
    char *big = malloc(len);
    REQUIRE(big);
    size_t at = (size_t)snprintf(big, len, "{\"components\": [{\"name\": \"a\", \"aux\": [[");
    for (size_t i = 0; i < nv; i++) at += (size_t)snprintf(big + at, len - at, i ? ",0" : "0");
    snprintf(big + at, len - at, "]]}]}");
    parse_bad(big, "(root): more than 4194304 values");
    free(big);
    /* three points of the file, one point of the grid */
    parse_bad("{\"grid\": {\"unit\": 1}, \"components\": [{\"name\": \"b\", \"boundaries\": "
              "[{\"points\": [[0,0],[0.2,0],[0.2,0.3]], \"closed\": true, \"left\": \"A\"}]}]}",
              "needs at least 3 distinct points (points of the file that round to one grid point, "
              "unit 1, count once)");
    parse_bad("{\"grid\": {\"unit\": 0.1}, \"components\": [{\"name\": \"b\", \"aux\": "
              "[{\"points\": [[0,0],[0.02,0.01]]}]}]}",
              "components[0].aux[0] (component \"b\"): an auxiliary curve needs 2 distinct points "
              "(points of the file that round to one grid point, unit 0.1, count once)");
}

static void test_invalid(void) {
    parse_bad("", "invalid JSON");
    parse_bad("{\"components\": []} x", "invalid JSON");
    parse_bad("[]", "(root): expected an object");
    parse_bad("{}", "missing \"components\"");
    parse_bad("{\"components\": [], \"components\": []}", "duplicate key \"components\"");
    parse_bad("{\"components\": [], \"Grid\": {}}", "unknown key \"Grid\"");
    parse_bad("{\"components\": [{\"boundaries\": []}]}", "components[0].name");
    parse_bad("{\"components\": [{\"name\": \"\"}]}", "components[0].name");
    parse_bad("{\"components\": [{\"name\": 3}]}", "components[0].name");
    parse_bad("{\"components\": [{\"name\": \"a\"}, {\"name\": \"a\"}]}",
              "components[1].name: duplicate component \"a\"");
    parse_bad("{\"components\": [{\"name\": \"a\", \"name\": \"b\"}]}", "duplicate key \"name\"");
    parse_bad("{\"components\": [{\"name\": \"a\", \"boundaries\": [{\"points\": "
              "[[0,0],[1,0],[1,1e999]], \"left\": \"A\"}]}]}",
              "components[0].boundaries[0].points[2][1]: expected a number of magnitude <= 1e+300");
    parse_bad("{\"components\": [{\"name\": \"a\"}, {\"name\": \"b\", \"boundaries\": [{}, "
              "{\"points\": [[0,0],[1,0,0,0]], \"left\": \"A\"}]}]}",
              "components[1].boundaries[0]: missing \"points\"");
    parse_bad("{\"components\": [{\"name\": \"b\", \"boundaries\": [{\"points\": "
              "[[0,0],[1,0,0,0]], \"left\": \"A\"}]}]}",
              "components[0].boundaries[0].points[1]: more than 3 coordinates (component \"b\")");
    parse_bad("{\"components\": [{\"name\": \"b\", \"boundaries\": [{\"points\": "
              "[[0,0],[1]], \"left\": \"A\"}]}]}",
              "components[0].boundaries[0].points[1]: fewer than 2");
    parse_bad("{\"components\": [{\"name\": \"b\", \"boundaries\": [{\"points\": "
              "[[0,0],[1,\"2\"]], \"left\": \"A\"}]}]}",
              "points[1][1]: expected a number of magnitude");
    parse_bad("{\"components\": [{\"name\": \"b\", \"boundaries\": [{\"points\": "
              "[[0,0],[1,0]], \"left\": 1}]}]}",
              "components[0].boundaries[0].left: expected a surface id");
    parse_bad("{\"components\": [{\"name\": \"b\", \"boundaries\": [{\"points\": "
              "[[0,0],[1,0]], \"closed\": 1, \"left\": \"A\"}]}]}",
              "components[0].boundaries[0].closed");
    parse_bad("{\"components\": [{\"name\": \"b\", \"boundaries\": [{\"points\": "
              "[[0,0],[1,0]], \"left\": \"A\", \"qi_step\": [0]}]}]}",
              "components[0].boundaries[0].qi_step: expected an array of 2 integers");
    parse_bad("{\"components\": [{\"name\": \"b\", \"boundaries\": [{\"points\": "
              "[[0,0],[1,0]], \"left\": \"A\", \"qi_step\": [0, 0.5]}]}]}",
              "qi_step[1]");
    parse_bad("{\"components\": [{\"name\": \"b\", \"boundaries\": [{\"points\": "
              "[[0,0],[1,0]], \"left\": \"A\", \"up\": 1}]}]}",
              "components[0].boundaries[0]: unknown key \"up\"");
    parse_bad("{\"components\": [{\"name\": \"b\", \"aux\": [{\"points\": [[0,0],[1,0]], "
              "\"points\": []}]}]}",
              "components[0].aux[0]: duplicate key \"points\"");
    parse_bad("{\"surfaces\": [{\"id\": \"A\", \"color\": \"red\"}], \"components\": []}",
              "surfaces[0].color");
    parse_bad("{\"surfaces\": [{\"id\": \"A\"}, {\"id\": \"A\"}], \"components\": []}",
              "surfaces[1].id: duplicate surface");
    parse_bad("{\"components\": [], \"grid\": {\"unit\": 0}}", "grid.unit");
    parse_bad("{\"components\": [], \"grid\": {\"unit\": -1}}", "grid.unit");
    parse_bad("{\"grid\": {\"unit\": 1}, \"components\": [{\"name\": \"b\", \"boundaries\": "
              "[{\"points\": [[0,0],[2000000,0]], \"left\": \"A\"}]}]}",
              "components[0].boundaries[0].points[1]: coordinate 2000000 is beyond the grid");
    /* finite but so large that the output's extent overflowed (an SVG viewBox of inf) */
    parse_bad("{\"components\": [{\"name\": \"b\", \"boundaries\": [{\"points\": "
              "[[-1.7e308,0],[1.7e308,0]], \"left\": \"A\"}]}]}",
              "components[0].boundaries[0].points[0][0]: expected a number of magnitude <= 1e+300");
    /* names go on into JSON and SVG: bytes that are not UTF-8 are refused, where they are */
    parse_bad("{\"components\": [{\"name\": \"b\", \"boundaries\": [{\"points\": "
              "[[0,0],[1,0]], \"left\": \"A\xff\"}]}]}",
              "(root): invalid UTF-8 at byte 81");
    parse_bad("{\"components\": [{\"name\": \"\xed\xa0\x80\"}]}", /* a surrogate */
              "(root): invalid UTF-8 at byte 26");
    hp_scenefile_free(
        parse_ok("{\"components\": [{\"name\": \"r\xc3\xa9sum\xc3\xa9 \xf0\x9f\x96\x90\"}]}"));
    test_invalid_names();
}

/* The JSON and SVG writers on a hand-made result. */
static void test_writers(void) {
    hp_scenefile *sf = parse_ok("{\"surfaces\": [{\"id\": \"q\\\"<&\", \"color\": \"#102030\"}],"
                                " \"components\": [], \"grid\": {\"unit\": 0.1}}");
    if (!sf) return;
    hp_polygon poly = {0, 0, 2};
    hp_ring rings[2] = {{0, 4}, {4, 3}};
    const double xy[] = {0, 0, 30, 0, 30, 30, 0, 30, 3, 10, 3, 20, 20, 10};
    hp_result res = {.polygons = &poly, .rings = rings, .xy = xy, 1, 2, 7, {0}};
    res.stats.components = 1;
    res.stats.time_ns = 12345;
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    CHECK(hp_scenefile_write_json(f, sf, &res) == 0);
    fclose(f);
    cJSON *root = cJSON_ParseWithLength(buf, len);
    CHECKF(root != NULL, "not JSON: %s", buf);
    if (root) {
        const cJSON *pg = cJSON_GetArrayItem(cJSON_GetObjectItem(root, "polygons"), 0);
        CHECK(strcmp(cJSON_GetObjectItem(pg, "surface")->valuestring, "q\"<&") == 0);
        const cJSON *r1 = cJSON_GetArrayItem(cJSON_GetObjectItem(pg, "rings"), 1);
        const cJSON *p2 = cJSON_GetArrayItem(r1, 2);
        CHECK(cJSON_GetArrayItem(p2, 0)->valuedouble == 20 * 0.1);
        const cJSON *st = cJSON_GetObjectItem(root, "stats");
        CHECK(cJSON_GetObjectItem(st, "components")->valueint == 1);
        CHECK(cJSON_GetObjectItem(st, "time_us")->valueint == 12);
        CHECK(cJSON_GetObjectItem(st, "crossings") && cJSON_GetObjectItem(st, "events"));
    }
    cJSON_Delete(root);
    /* A unit of 0.1 divides by 10: grid 3 is 0.3 as the file would say it, not 3 * 0.1 =
     * 0.30000000000000004 (before 2026-12-22), in the fewest digits that read back exactly. */
    CHECKF(strstr(buf, "[0.3, 1]") != NULL, "%s", buf);
    free(buf);

    f = open_memstream(&buf, &len);
    CHECK(hp_scenefile_write_svg(f, sf, &res) == 0);
    fclose(f);
    CHECK(strstr(buf, "fill=\"#102030\"") != NULL);
    CHECK(strstr(buf, "fill-rule=\"evenodd\"") != NULL);
    CHECK(strstr(buf, "<title>q&quot;&lt;&amp;</title>") != NULL);
    CHECKF(strstr(buf, "viewBox=\"-0.06 -3.06 3.12 3.12\"") != NULL, "%s", buf);
    CHECK(strstr(buf, "M0 0 L3 0 L3 -3 L0 -3 Z M0.3 -1 L0.3 -2 L2 -1 Z") != NULL);
    free(buf);

    /* Names JSON allows but XML 1.0 does not (U+FFFE, U+FFFF) become '?'; U+FFFD, the
     * character before them, stays. (A control character is refused by the parser.) */
    hp_scenefile_free(sf);
    sf =
        parse_ok("{\"surfaces\": [{\"id\": \"a\\ufffeb\\uffffcd\\ufffd\", \"color\": \"#102030\"}],"
                 " \"components\": [], \"grid\": {\"unit\": 0.1}}");
    if (!sf) return;
    f = open_memstream(&buf, &len);
    CHECK(hp_scenefile_write_svg(f, sf, &res) == 0);
    fclose(f);
    CHECKF(strstr(buf, "<title>a?b?cd\xef\xbf\xbd</title>") != NULL, "%s", buf);
    free(buf);

    /* An empty result still makes a valid document. */
    hp_result empty = {0};
    f = open_memstream(&buf, &len);
    CHECK(hp_scenefile_write_json(f, sf, &empty) == 0);
    fclose(f);
    root = cJSON_ParseWithLength(buf, len);
    CHECK(root && cJSON_GetArraySize(cJSON_GetObjectItem(root, "polygons")) == 0);
    cJSON_Delete(root);
    free(buf);
    hp_scenefile_free(sf);
}

/* A square of side 100 grid units at `unit`: its first edge's far x as the SVG writes it. */
static double svg_far_x(double unit, char *path, size_t pathlen) {
    hp_polygon poly = {0, 0, 1};
    hp_ring ring = {0, 4};
    const double xy[] = {0, 0, 100, 0, 100, 100, 0, 100};
    hp_result res = {.polygons = &poly, .rings = &ring, .xy = xy, 1, 1, 4, {0}};
    hp_svg_style st = {.unit = unit};
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    CHECK(hp_svg_write(f, &res, &st) == 0);
    fclose(f);
    const char *d = strstr(buf, " d=\"");
    double x = NAN;
    if (d) {
        snprintf(path, pathlen, "%.*s", (int)strcspn(d + 4, "\""), d + 4);
        CHECK(sscanf(d + 4, "M0 0 L%lf", &x) == 1);
    }
    free(buf);
    return x;
}

/* Path coordinates keep the drawing's own scale: a millionth of a unit is no resolution for a
 * square 1e-7 wide (it was written "M0 0 L0 0 L0 0 L0 0"), nor is any fixed one for 1e-298. */
static void test_svg_scales(void) {
    static const double units[] = {1e-300, 1e-20, 1e-9, 1e-5, 1, 1e11};
    for (size_t i = 0; i < sizeof units / sizeof *units; i++) {
        char path[256] = "";
        double want = 100 * units[i], x = svg_far_x(units[i], path, sizeof path);
        CHECKF(fabs(x - want) <= 1e-9 * want, "unit %g: %s", units[i], path);
    }
    char path[256] = "";
    svg_far_x(1e-9, path, sizeof path);
    CHECKF(strcmp(path, "M0 0 L0.0000001 0 L0.0000001 -0.0000001 L0 -0.0000001 Z") == 0, "%s",
           path);
    svg_far_x(0.01, path, sizeof path); /* the usual scale keeps its six decimals */
    CHECKF(strcmp(path, "M0 0 L1 0 L1 -1 L0 -1 Z") == 0, "%s", path);
}

/* Parse and render a small file end to end: the contract the CLI relies on. */
static void test_render(void) {
    const char *json = "{\"components\": [{\"name\": \"back\", \"boundaries\": [{\"points\": "
                       "[[0,0,0],[4,0,0],[4,4,0],[0,4,0]], \"closed\": true, \"left\": \"A\"}],"
                       " \"aux\": [{\"points\": [[0,0,0],[-8,0,-2],[-16,-8,0]]}]},"
                       " {\"name\": \"front\", \"boundaries\": [{\"points\": "
                       "[[2,2,4],[6,2,4],[6,6,4],[2,6,4]], \"closed\": true, \"left\": \"B\"}],"
                       " \"aux\": [{\"points\": [[2,2,4],[-8,2,2],[-16,-8,0]]}]}],"
                       " \"grid\": {\"unit\": 1, \"zunit\": 1}}";
    hp_scenefile *sf = parse_ok(json);
    if (!sf) return;
    hp_renderer *r = hp_renderer_new();
    hp_result res;
    char err[256] = "";
    int rc = hp_render(r, hp_scenefile_scene(sf), 0, &res, err, sizeof err);
    CHECKF(rc == 0, "render: %s", err);
    if (rc == 0) {
        CHECKF(res.npolygons == 2, "%u polygons", res.npolygons);
        double area[2] = {0, 0};
        for (uint32_t p = 0; p < res.npolygons; p++) {
            const hp_polygon *pg = &res.polygons[p];
            for (uint32_t k = 0; k < pg->ring_count; k++) {
                const hp_ring *ring = &res.rings[pg->ring_first + k];
                for (uint32_t i = 0; i < ring->count; i++) {
                    const double *a = &res.xy[2 * (ring->first + i)];
                    const double *b = &res.xy[2 * (ring->first + (i + 1) % ring->count)];
                    if (pg->surface >= 0 && pg->surface < 2)
                        area[pg->surface] += (a[0] * b[1] - b[0] * a[1]) / 2;
                }
            }
        }
        CHECKF(area[0] == 12 && area[1] == 16, "areas %g %g", area[0], area[1]);
    }
    hp_renderer_free(r);
    hp_scenefile_free(sf);
}

/* The renderer's messages about a scene file speak of the file: its units, its surface names,
 * and a curve by its ends (before 2026-12-22: "curve 0: the boundary of surface 1 does not
 * close at (-163840, -163840, 0)" for the file's (-5, -5) of surface "T"). */
static void render_fails(const char *json, const char *want1, const char *want2) {
    hp_scenefile *sf = parse_ok(json);
    if (!sf) return;
    hp_renderer *r = hp_renderer_new();
    hp_result res;
    char err[512] = "";
    int rc = hp_render(r, hp_scenefile_scene(sf), 0, &res, err, sizeof err);
    CHECKF(rc < 0 && strstr(err, want1) && strstr(err, want2), "rc %d: %s", rc, err);
    hp_renderer_free(r);
    hp_scenefile_free(sf);
}

static void test_messages_in_file_terms(void) {
    render_fails("{\"grid\": {\"unit\": 0.5}, \"components\": [{\"name\": \"A\", \"boundaries\": "
                 "[{\"points\": [[0,0],[4,0],[4,4],[0,4]], \"closed\": true, \"left\": \"S\"},"
                 " {\"points\": [[-5,-5],[4,-2]], \"left\": \"T\"}]}]}",
                 "curve 0 (from (-5, -5) to (4, -2)): the boundary of surface 'T' does not close",
                 "at (-5, -5, 0)");
    /* a bow tie: its crossing at the file's (1, 1), found by QI */
    render_fails("{\"grid\": {\"unit\": 0.25}, \"components\": [{\"name\": \"A\", "
                 "\"boundaries\": [{\"points\": [[0,0],[2,2],[2,0],[0,2]], \"closed\": true, "
                 "\"left\": \"S\"}]}]}",
                 "component 'A' curve", "overlaps itself at (1, 1)");
    /* a long name is cut in the message, so that the reason after it still fits */
    char json[1024], name[256];
    memset(name, 'n', sizeof name);
    name[255] = 0;
    snprintf(json, sizeof json,
             "{\"components\": [{\"name\": \"%s\", \"boundaries\": [{\"points\": "
             "[[0,0],[4,0]], \"left\": \"T\"}]}]}",
             name);
    render_fails(json, "nnnn...' curve 0", "does not close at (0, 0, 0)");
}

int main(void) {
    test_valid();
    test_messages_in_file_terms();
    test_invalid();
    test_writers();
    test_svg_scales();
    test_render();
    return hp_test_report("test_scenefile");
}
