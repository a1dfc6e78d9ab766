/*
 * The hand: part names and colours, the joint-setting tables, the finger layout on the palm
 * and posing (see hp_hand.h for the frame, the tables and the non-intersection argument).
 */
#include "hp_vec3.h"
#include "hp_hand.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_handgeom.h"

static const char *const part_names[HP_NPARTS] = {"palm",   "thumb", "index",
                                                  "middle", "ring",  "pinky"};
static const char *const part_colors[HP_NPARTS] = {"#e61ae6", "#e61a1a", "#e6e61a",
                                                   "#1ae61a", "#1ae6e6", "#1a1ae6"};

#define FINGER(n, m, p, d, a)                                                                      \
    {                                                                                              \
        n, 4, {                                                                                    \
            {"mcp_flex", m}, {"pip_flex", p}, {"dip_flex", d}, {                                   \
                "abduction", a                                                                     \
            }                                                                                      \
        }                                                                                          \
    }
#define THUMB(n, f, a, m, i)                                                                       \
    {                                                                                              \
        n, 4, {                                                                                    \
            {"cmc_flex", f}, {"cmc_abd", a}, {"mcp_flex", m}, {                                    \
                "ip_flex", i                                                                       \
            }                                                                                      \
        }                                                                                          \
    }

static const hp_hand_setting palm_settings[1] = {{"rest", 0, {{NULL, 0}}}};

static const hp_hand_setting thumb_settings[7] = {
    THUMB("extended", 0, 0, 0, 0),
    THUMB("abducted", 0, 35, 5, 5),
    THUMB("relaxed", 15, 15, 20, 20),
    THUMB("flexed", 30, 10, 45, 50),
    THUMB("opposed", 30, 20, 10, 10),
    THUMB("tucked", 50, 5, 35, 40),
    THUMB("hyperextended", -10, -5, -10, -15),
};

/* Index, ring and pinky share one table (the paper's baseline has 9 settings for each). */
static const hp_hand_setting finger9_settings[9] = {
    FINGER("straight", 0, 0, 0, 0),        FINGER("spread", 0, 0, 0, 15),
    FINGER("closed", 0, 0, 0, -8),         FINGER("slight", 20, 20, 15, 0),
    FINGER("half", 45, 45, 30, 0),         FINGER("hook", 0, 90, 60, 0),
    FINGER("mcp90", 90, 0, 0, 0),          FINGER("fist", 85, 95, 45, 0),
    FINGER("spread_bent", 30, 30, 20, 12),
};

static const hp_hand_setting middle_settings[8] = {
    FINGER("straight", 0, 0, 0, 0),       FINGER("spread_radial", 0, 0, 0, 10),
    FINGER("spread_ulnar", 0, 0, 0, -10), FINGER("slight", 20, 20, 15, 0),
    FINGER("half", 45, 45, 30, 0),        FINGER("hook", 0, 90, 60, 0),
    FINGER("mcp90", 90, 0, 0, 0),         FINGER("fist", 85, 95, 45, 0),
};

typedef struct finger_layout {
    double x;         /* x of the base cap centre */
    double yaw0;      /* relaxed direction, degrees away from the middle finger */
    double side;      /* -1: "away from the middle" is -x; +1: +x */
    double len[3];    /* phalanges (thumb: metacarpal, proximal, distal) */
    double radius[4]; /* base, joint 1, joint 2, tip */
} finger_layout;

static const finger_layout layout[HP_NPARTS] = {
    {0, 0, 0, {0, 0, 0}, {0, 0, 0, 0}},
    {0, 0, 0, {44, 32, 18}, {10.0, 9.3, 8.6, 8.0}},
    {-21.0, 3, -1, {37, 22, 12}, {8.5, 7.8, 7.1, 6.6}},
    {-2.0, 0, -1, {39, 23, 11}, {9.0, 8.2, 7.5, 7.0}},
    {16.5, 3, 1, {37, 22, 11}, {8.3, 7.6, 7.0, 6.5}},
    {33.0, 8, 1, {29, 17, 9.5}, {7.3, 6.7, 6.1, 5.7}},
};

/* Where the thumb's CMC sits on the palm: plan angle and elevation of the surface point. */
#define THUMB_OMEGA (195.0 * M_PI / 180)
#define THUMB_ETA (-35.0 * M_PI / 180)
#define ARC_MARGIN 2.0

void hp_hand_tess_default(hp_hand_tess *t) {
    t->rings_per_phalanx = 8;
    t->ring_points = 20;
    t->cap_rings = 4;
    t->palm_rings = 20;
    t->palm_points = 48;
}

void hp_part_mesh_free(hp_part_mesh *p) {
    if (!p) return;
    hp_mesh_free(&p->mesh);
    free(p->core);
    free(p->core_parent);
    free(p->vertex_core);
    memset(p, 0, sizeof *p);
}

const char *hp_hand_part_name(int part) {
    return part >= 0 && part < HP_NPARTS ? part_names[part] : NULL;
}

const char *hp_hand_part_color(int part) {
    return part >= 0 && part < HP_NPARTS ? part_colors[part] : NULL;
}

int hp_hand_nsettings(int part) {
    static const int n[HP_NPARTS] = {1, 7, 9, 8, 9, 9};
    return part >= 0 && part < HP_NPARTS ? n[part] : 0;
}

const hp_hand_setting *hp_hand_setting_get(int part, int idx) {
    if (idx < 0 || idx >= hp_hand_nsettings(part)) return NULL;
    switch (part) {
    case HP_PART_PALM:
        return &palm_settings[idx];
    case HP_PART_THUMB:
        return &thumb_settings[idx];
    case HP_PART_MIDDLE:
        return &middle_settings[idx];
    default:
        return &finger9_settings[idx];
    }
}

/* Rotates the pair (d, b) by angle deg in their plane: d toward b. */
static void turn(double d[3], double b[3], double deg) {
    double a = deg * M_PI / 180, c = cos(a), s = sin(a), nd[3], nb[3];
    for (int i = 0; i < 3; i++) {
        nd[i] = c * d[i] + s * b[i];
        nb[i] = -s * d[i] + c * b[i];
    }
    memcpy(d, nd, sizeof nd);
    memcpy(b, nb, sizeof nb);
}

/*
 * Base cap centre of a finger: on the palm's rim (z = 0), offset along the outward normal by the
 * base radius plus the gap, at the rim point whose offset lands on the layout's x. For a convex
 * palm the nearest palm point to it is that rim point, so the cap ball clears the palm by the gap.
 */
static void finger_base(int part, double J[3]) {
    const finger_layout *f = &layout[part];
    double off = f->radius[0] + HP_HAND_BASE_GAP_MM, lo = 0.02, hi = M_PI - 0.02;
    for (int it = 0; it < 80; it++) {
        double mid = (lo + hi) / 2, p[3], n[3];
        hp_palm_point(mid, 0, p, n);
        if (p[0] + off * n[0] > f->x) /* x falls as omega grows along the distal rim */
            lo = mid;
        else
            hi = mid;
    }
    double p[3], n[3];
    hp_palm_point((lo + hi) / 2, 0, p, n);
    for (int i = 0; i < 3; i++) J[i] = p[i] + off * n[i];
    J[2] = 0;
}

static void thumb_base(double J[3]) {
    double p[3], n[3], off = layout[HP_PART_THUMB].radius[0] + HP_HAND_BASE_GAP_MM;
    hp_palm_point(THUMB_OMEGA, THUMB_ETA, p, n);
    for (int i = 0; i < 3; i++) J[i] = p[i] + off * n[i];
}

static void part_base(int part, double J[3]) {
    if (part == HP_PART_THUMB)
        thumb_base(J);
    else
        finger_base(part, J);
}

static int check_tess(const hp_hand_tess *t, char *err, size_t errlen) {
    if (t->rings_per_phalanx < 2 || t->rings_per_phalanx > 200 || t->ring_points < 6 ||
        t->ring_points > 1000 || t->cap_rings < 2 || t->cap_rings > 100 || t->palm_rings < 4 ||
        t->palm_rings > 1000 || t->palm_points < 8 || t->palm_points > 2000) {
        if (err) snprintf(err, errlen, "hand: tessellation out of range");
        return -1;
    }
    return 0;
}

/*
 * The tube of a finger (thumb included) posed by joint angles deg[4] in the order of the setting
 * table; `label` names the pose in messages.
 */
static int finger_mesh(int part, const double deg[4], const hp_hand_tess *tess, const char *label,
                       hp_part_mesh *out, char *err, size_t errlen) {
    const finger_layout *f = &layout[part];
    hp_tube_spec s;
    memset(&s, 0, sizeof s);
    part_base(part, s.base);
    if (part == HP_PART_THUMB) {
        /* Thumb frame: d along the metacarpal, b the side it bends to (across the palm,
         * in front of it), a = d x b points away from the palm. */
        double d[3] = {-0.38, 0.90, -0.15}, b[3] = {0.8, 0.41, -0.35}, a[3];
        hp_vec3_unit(d);
        double dot = d[0] * b[0] + d[1] * b[1] + d[2] * b[2];
        for (int i = 0; i < 3; i++) b[i] -= dot * d[i];
        hp_vec3_unit(b);
        hp_vec3_cross(a, d, b);
        turn(d, a, deg[1]); /* cmc_abd: lift away from the palm */
        turn(d, b, deg[0]); /* cmc_flex: swing across the palm */
        memcpy(s.dir, d, sizeof d);
        memcpy(s.bend, b, sizeof b);
        s.bend_deg[0] = deg[2];
        s.bend_deg[1] = deg[3];
    } else {
        double yaw = (f->yaw0 + deg[3]) * M_PI / 180;
        double d[3] = {f->side * sin(yaw), cos(yaw), 0}, b[3] = {0, 0, -1};
        turn(d, b, deg[0]); /* mcp_flex: rotate the whole finger about its base centre */
        memcpy(s.dir, d, sizeof d);
        memcpy(s.bend, b, sizeof b);
        s.bend_deg[0] = deg[1];
        s.bend_deg[1] = deg[2];
    }
    memcpy(s.len, f->len, sizeof s.len);
    memcpy(s.radius, f->radius, sizeof s.radius);
    s.arc_margin = ARC_MARGIN;
    char sub[160];
    int rc = hp_tube_build(&s, tess, out, sub, sizeof sub);
    if (rc && err) snprintf(err, errlen, "hand: %s/%s: %s", part_names[part], label, sub);
    return rc;
}

int hp_hand_part_mesh(int part, int setting, const hp_hand_tess *tess, hp_part_mesh *out, char *err,
                      size_t errlen) {
    if (!out) {
        if (err) snprintf(err, errlen, "hand: no output");
        return -1;
    }
    memset(out, 0, sizeof *out);
    const hp_hand_setting *st = hp_hand_setting_get(part, setting);
    if (!st) {
        if (err) snprintf(err, errlen, "hand: no setting %d for part %d", setting, part);
        return -1;
    }
    hp_hand_tess def;
    if (!tess) {
        hp_hand_tess_default(&def);
        tess = &def;
    }
    int rc = check_tess(tess, err, errlen);
    if (rc) return rc;
    if (part == HP_PART_PALM) {
        double toward[HP_NPARTS][3] = {{0}};
        for (int f = 1; f < HP_NPARTS; f++) part_base(f, toward[f]);
        rc = hp_palm_build(tess, toward, out, err, errlen);
    } else {
        double j[4];
        for (int i = 0; i < 4; i++) j[i] = st->joints[i].deg;
        rc = finger_mesh(part, j, tess, st->name, out, err, errlen);
    }
    if (rc) return rc;
    out->part = part;
    out->setting = setting;
    return 0;
}

void hp_hand_joint_range(int part, int joint, double *lo, double *hi) {
    *lo = *hi = 0;
    for (int s = 0; s < hp_hand_nsettings(part); s++) {
        const hp_hand_setting *st = hp_hand_setting_get(part, s);
        if (joint < 0 || joint >= st->njoints) return;
        double d = st->joints[joint].deg;
        if (s == 0 || d < *lo) *lo = d;
        if (s == 0 || d > *hi) *hi = d;
    }
}

int hp_hand_part_mesh_joints(int part, const double deg[HP_HAND_MAX_JOINTS],
                             const hp_hand_tess *tess, hp_part_mesh *out, char *err,
                             size_t errlen) {
    if (!out) {
        if (err) snprintf(err, errlen, "hand: no output");
        return -1;
    }
    memset(out, 0, sizeof *out);
    if (part < HP_PART_THUMB || part >= HP_NPARTS || !deg) {
        if (err) snprintf(err, errlen, "hand: part %d has no joints", part);
        return -1;
    }
    const hp_hand_setting *st0 = hp_hand_setting_get(part, 0);
    for (int i = 0; i < 4; i++) {
        double lo, hi;
        hp_hand_joint_range(part, i, &lo, &hi);
        if (!isfinite(deg[i]) || deg[i] < lo || deg[i] > hi) {
            if (err)
                snprintf(err, errlen, "hand: %s %s must be in [%g, %g] degrees", part_names[part],
                         st0->joints[i].joint, lo, hi);
            return -1;
        }
    }
    hp_hand_tess def;
    if (!tess) {
        hp_hand_tess_default(&def);
        tess = &def;
    }
    int rc = check_tess(tess, err, errlen);
    if (!rc) rc = finger_mesh(part, deg, tess, "joints", out, err, errlen);
    if (rc) return rc;
    out->part = part;
    out->setting = -1;
    return 0;
}
