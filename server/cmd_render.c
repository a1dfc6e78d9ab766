/* cmd_render.c - `handpose render --scene FILE.json [--format json|svg] [-o OUT]`. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <math.h>

#include "cli.h"
#include "hp_hand.h"
#include "hp_pose.h"
#include "hp_preprocess.h"
#include "hp_render.h"
#include "scene_json.h"
#include "store.h"
#include "svg.h"

#define MAX_SCENE ((size_t)256 << 20)

/* Writes a result to `out` as JSON or SVG through a memory stream (one write, renamed into
 * place). */
static int write_result(const char *out, const char *format, const hp_result *res, double unit,
                        uint32_t n, const char *const *names, const char *const *colors) {
    char *buf = NULL;
    size_t blen = 0;
    FILE *mem = open_memstream(&buf, &blen);
    if (!mem) {
        fprintf(stderr, "handpose render: out of memory\n");
        return 1;
    }
    hp_svg_style st = {unit, n, colors, names};
    int wr = !strcmp(format, "svg") ? hp_svg_write(mem, res, &st)
                                    : hp_result_write_json(mem, res, unit, n, names);
    int code = 1;
    if (fclose(mem) || wr)
        fprintf(stderr, "handpose render: cannot format the result\n");
    else
        code = hp_cli_write_file(out, buf, blen) ? 1 : 0;
    free(buf);
    return code;
}

/* `render --db DB --pose POSE [--parts ...]`: the pose's visible polygons in view-space mm. */
static int render_pose(const char *db, const char *pose_text, const char *parts, const char *format,
                       const char *out) {
    char err[1024];
    int code = 2;
    hp_component *comps[HP_NPARTS] = {0}, *palm = NULL;
    hp_renderer *r = NULL;
    double *xy = NULL;
    store *st = store_open(db, err, sizeof err);
    if (!st) {
        fprintf(stderr, "handpose render: %s\n", err);
        return 1;
    }
    hp_pose pose;
    unsigned mask = (1u << HP_NPARTS) - 1;
    if (hp_pose_parse(pose_text, store_nviews(st), &pose, err, sizeof err) ||
        (parts && hp_parts_parse(parts, &mask, err, sizeof err))) {
        fprintf(stderr, "handpose render: %s\n", err);
        goto done;
    }
    int ok = store_pose_possible(st, pose.setting, err, sizeof err);
    if (ok <= 0) {
        fprintf(stderr, "handpose render: %s%s\n",
                ok == 0 ? "impossible finger combination, these fingers collide: " : "", err);
        code = ok == 0 ? 2 : 1;
        goto done;
    }
    uint32_t n = 0;
    code = 1;
    for (int p = 0; p < HP_NPARTS; p++) {
        if (!(mask >> p & 1)) continue;
        if (store_component(st, pose.view, p, pose.setting[p], &comps[n++], err, sizeof err)) {
            fprintf(stderr, "handpose render: %s\n", err);
            goto done;
        }
    }
    /* fingers without the palm may need it, hidden, to be joined (hp_pose_render) */
    if (!(mask & 1) && n >= 2 &&
        store_component(st, pose.view, HP_PART_PALM, 0, &palm, err, sizeof err)) {
        fprintf(stderr, "handpose render: %s\n", err);
        goto done;
    }
    r = hp_renderer_new();
    hp_result res;
    if (!r ||
        hp_pose_render(r, (const hp_component *const *)comps, n, palm, &res, err, sizeof err)) {
        fprintf(stderr, "handpose render: %s\n", r ? err : "out of memory");
        goto done;
    }
    /* roll: the image turns counter-clockwise about the view axis */
    double c, s;
    hp_pose_roll_cos_sin(pose.roll_deg, &c, &s);
    xy = malloc((2 * (size_t)res.npoints + 1) * sizeof *xy);
    if (!xy) {
        fprintf(stderr, "handpose render: out of memory\n");
        goto done;
    }
    for (uint32_t i = 0; i < res.npoints; i++) {
        double x = res.xy[2 * i], y = res.xy[2 * i + 1];
        xy[2 * i] = c * x - s * y;
        xy[2 * i + 1] = s * x + c * y;
    }
    res.xy = xy;
    const char *names[HP_NPARTS], *colors[HP_NPARTS];
    for (int p = 0; p < HP_NPARTS; p++) {
        names[p] = hp_hand_part_name(p);
        colors[p] = hp_hand_part_color(p);
    }
    code = write_result(out, format, &res, 1 / HP_MODEL_SCALE, HP_NPARTS, names, colors);
done:
    free(xy);
    hp_renderer_free(r);
    for (int p = 0; p < HP_NPARTS; p++) hp_component_free(comps[p]);
    hp_component_free(palm);
    store_close(st);
    return code;
}

#define RENDER_USAGE                                                                               \
    "usage: handpose render --scene FILE.json [--format json|svg] [-o OUT]\n"                      \
    "       handpose render [--db hand.db] --pose POSE [--parts palm,...] [--format json|svg] "    \
    "[-o OUT]\n"

int hp_cmd_render(int argc, char **argv) {
    const char *scene = NULL, *format = NULL, *out = NULL, *db = NULL, *pose = NULL, *parts = NULL;
    const hp_cli_opt opts[] = {{"--scene", NULL, &scene, NULL}, {"--format", NULL, &format, NULL},
                               {"-o", NULL, &out, NULL},        {"--db", NULL, &db, NULL},
                               {"--pose", NULL, &pose, NULL},   {"--parts", NULL, &parts, NULL}};
    int rc =
        hp_cli_parse("render", argc, argv, opts, sizeof opts / sizeof *opts, RENDER_USAGE, NULL);
    if (rc) return rc == 1 ? 0 : 2;
    if (!format) format = "json";
    if (!out) out = "-";
    if (strcmp(format, "json") && strcmp(format, "svg")) {
        fprintf(stderr, "handpose render: --format must be json or svg, not '%s'\n", format);
        return 2;
    }
    if (!scene == !pose) {
        fprintf(stderr, "handpose render: give either --scene FILE.json or --pose POSE\n");
        return 2;
    }
    if (scene && (db || parts)) {
        fprintf(stderr, "handpose render: --%s goes with --pose, not --scene\n",
                db ? "db" : "parts");
        return 2;
    }
    const char *in = scene ? scene : db ? db : "hand.db";
    if (hp_cli_same_file(out, in)) {
        fprintf(stderr, "handpose render: -o '%s' would overwrite the input '%s'\n", out, in);
        return 2;
    }
    if (pose) return render_pose(in, pose, parts, format, out);
    int code = 1;
    size_t len = 0;
    char err[1024], *buf = NULL;
    char *text = hp_cli_read_file(scene, MAX_SCENE, "a scene", &len, err, sizeof err);
    hp_scenefile *sf = NULL;
    hp_renderer *r = NULL;
    if (!text) {
        fprintf(stderr, "handpose render: cannot read '%s': %s\n", scene, err);
        goto done;
    }
    rc = hp_scenefile_parse(text, len, &sf, err, sizeof err);
    if (rc) {
        fprintf(stderr, "handpose render: %s: %s\n", scene, err);
        code = rc == HP_ENOMEM ? 1 : 2;
        goto done;
    }
    r = hp_renderer_new();
    hp_result res;
    if (!r) {
        fprintf(stderr, "handpose render: out of memory\n");
        goto done;
    }
    rc = hp_render(r, hp_scenefile_scene(sf), 0, &res, err, sizeof err);
    if (rc) {
        fprintf(stderr, "handpose render: %s: %s: %s\n", scene, hp_strerror(rc), err);
        code = rc == HP_ENOMEM || rc == HP_EINTERNAL ? 1 : 2;
        goto done;
    }
    size_t blen = 0;
    FILE *mem = open_memstream(&buf, &blen);
    if (!mem) {
        fprintf(stderr, "handpose render: out of memory\n");
        goto done;
    }
    int wr = !strcmp(format, "svg") ? hp_scenefile_write_svg(mem, sf, &res)
                                    : hp_scenefile_write_json(mem, sf, &res);
    if (fclose(mem) || wr) {
        fprintf(stderr, "handpose render: cannot format the result\n");
        goto done;
    }
    code = hp_cli_write_file(out, buf, blen) ? 1 : 0;
done:
    free(buf);
    hp_renderer_free(r);
    hp_scenefile_free(sf);
    free(text);
    return code;
}
