/*
 * cmd_mesh.c - `handpose mesh [--db hand.db] --pose POSE [-o pose.obj]`: the pose's full triangle
 * meshes as Wavefront OBJ in the same view space as `render --pose` (x, y in millimetres match
 * its polygons; roll applied), faces counter-clockwise seen from outside, one `g PART` per part.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cmd_mesh.h"
#include "hp_hand.h"
#include "hp_pose.h"
#include "store.h"

/* The view's rotation: hand frame -> view space, dir -> +z, up -> +y (the views' convention). */
static void view_rotation(const double dir[3], const double up[3], double roll_deg, double r[9]) {
    double x[3] = {up[1] * dir[2] - up[2] * dir[1], up[2] * dir[0] - up[0] * dir[2],
                   up[0] * dir[1] - up[1] * dir[0]};
    double c, s;
    hp_pose_roll_cos_sin(roll_deg, &c, &s);
    for (int k = 0; k < 3; k++) {
        r[k] = c * x[k] - s * up[k]; /* the image turns counter-clockwise by the roll */
        r[3 + k] = s * x[k] + c * up[k];
        r[6 + k] = dir[k];
    }
}

static int write_obj(FILE *f, const hp_pose *pose, const double rot[9], char *err, size_t errlen) {
    uint32_t base = 1;
    fprintf(f, "# handpose mesh: view %d roll %g, view-space millimetres\n", pose->view,
            pose->roll_deg);
    for (int p = 0; p < HP_NPARTS; p++) {
        hp_part_mesh pm;
        if (hp_hand_part_mesh(p, pose->setting[p], NULL, &pm, err, errlen)) return -1;
        fprintf(f, "g %s\n", hp_hand_part_name(p));
        for (uint32_t i = 0; i < pm.mesh.nv; i++) {
            const double *v = &pm.mesh.v[3 * i];
            fprintf(f, "v %.6f %.6f %.6f\n", rot[0] * v[0] + rot[1] * v[1] + rot[2] * v[2],
                    rot[3] * v[0] + rot[4] * v[1] + rot[5] * v[2],
                    rot[6] * v[0] + rot[7] * v[1] + rot[8] * v[2]);
        }
        for (uint32_t t = 0; t < pm.mesh.nt; t++)
            fprintf(f, "f %u %u %u\n", base + pm.mesh.tri[3 * t], base + pm.mesh.tri[3 * t + 1],
                    base + pm.mesh.tri[3 * t + 2]);
        base += pm.mesh.nv;
        hp_part_mesh_free(&pm);
    }
    return ferror(f) ? -1 : 0;
}

int hp_mesh_obj(const hp_pose *pose, const double dir[3], const double up[3], char **buf,
                size_t *len, char *err, size_t errlen) {
    double rot[9];
    view_rotation(dir, up, pose->roll_deg, rot);
    *buf = NULL;
    *len = 0;
    FILE *mem = open_memstream(buf, len);
    if (!mem) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    int wr = write_obj(mem, pose, rot, err, errlen);
    if (fclose(mem) || wr) {
        if (!wr) snprintf(err, errlen, "cannot format the mesh");
        free(*buf);
        *buf = NULL;
        *len = 0;
        return -1;
    }
    return 0;
}

#define MESH_USAGE "usage: handpose mesh [--db hand.db] --pose POSE [-o pose.obj]\n"

int hp_cmd_mesh(int argc, char **argv) {
    const char *db = NULL, *pose_text = NULL, *out = NULL;
    const hp_cli_opt opts[] = {
        {"--db", NULL, &db, NULL}, {"--pose", NULL, &pose_text, NULL}, {"-o", NULL, &out, NULL}};
    int rc = hp_cli_parse("mesh", argc, argv, opts, sizeof opts / sizeof *opts, MESH_USAGE, NULL);
    if (rc) return rc == 1 ? 0 : 2;
    if (!db) db = "hand.db";
    if (!out) out = "-";
    if (hp_cli_same_file(out, db)) {
        fprintf(stderr, "handpose mesh: -o '%s' would overwrite the database '%s'\n", out, db);
        return 2;
    }
    if (!pose_text) {
        fprintf(stderr, "handpose mesh: --pose POSE is required\n");
        return 2;
    }
    char err[1024];
    store *st = store_open(db, err, sizeof err);
    if (!st) {
        fprintf(stderr, "handpose mesh: %s\n", err);
        return 1;
    }
    int code = 2;
    char *buf = NULL;
    size_t blen = 0;
    hp_pose pose;
    double dir[3], up[3];
    if (hp_pose_parse(pose_text, store_nviews(st), &pose, err, sizeof err)) {
        fprintf(stderr, "handpose mesh: %s\n", err);
        goto done;
    }
    int ok = store_pose_possible(st, pose.setting, err, sizeof err);
    if (ok <= 0) {
        fprintf(stderr, "handpose mesh: %s%s\n",
                ok == 0 ? "impossible finger combination, these fingers collide: " : "", err);
        code = ok == 0 ? 2 : 1;
        goto done;
    }
    code = 1;
    if (store_view(st, pose.view, dir, up, err, sizeof err)) {
        fprintf(stderr, "handpose mesh: %s\n", err);
        goto done;
    }
    if (hp_mesh_obj(&pose, dir, up, &buf, &blen, err, sizeof err)) {
        fprintf(stderr, "handpose mesh: %s\n", err);
        goto done;
    }
    code = hp_cli_write_file(out, buf, blen) ? 1 : 0;
done:
    free(buf);
    store_close(st);
    return code;
}
