/* pose.c - parsing poses and part lists, and drawing some of a pose's parts (see hp_pose.h). */
#include "hp_pose.h"
#include "hp_build.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fail(char *err, size_t errlen, const char *fmt, const char *a, int lo, int hi) {
    if (err && errlen) snprintf(err, errlen, fmt, a, lo, hi);
    return -1;
}

void hp_pose_roll_cos_sin(double roll_deg, double *c, double *s) {
    double quarters = roll_deg / 90;
    if (quarters == nearbyint(quarters) && fabs(quarters) < 1e9) {
        static const double cq[4] = {1, 0, -1, 0}, sq[4] = {0, 1, 0, -1};
        int q = (int)(((long long)quarters % 4 + 4) % 4);
        *c = cq[q];
        *s = sq[q];
        return;
    }
    double a = roll_deg * M_PI / 180;
    *c = cos(a);
    *s = sin(a);
}

static int part_index(const char *name, size_t n) {
    for (int p = 0; p < HP_NPARTS; p++)
        if (strlen(hp_hand_part_name(p)) == n && !strncmp(hp_hand_part_name(p), name, n)) return p;
    return -1;
}

int hp_pose_parse(const char *text, int nviews, hp_pose *out, char *err, size_t errlen) {
    memset(out, 0, sizeof *out);
    int seen_view = 0, seen[HP_NPARTS] = {0}, seen_roll = 0;
    const char *s = text ? text : "";
    while (*s) {
        const char *eq = strchr(s, '='), *end = strchr(s, ',');
        if (!end) end = s + strlen(s);
        if (!eq || eq > end) {
            if (err && errlen)
                snprintf(err, errlen, "pose: '%.*s' is not key=value", (int)(end - s), s);
            return -1;
        }
        size_t klen = (size_t)(eq - s);
        char val[64];
        size_t vlen = (size_t)(end - eq - 1);
        if (vlen == 0 || vlen >= sizeof val) {
            if (err && errlen)
                snprintf(err, errlen, "pose: '%.*s' has no usable value", (int)(end - s), s);
            return -1;
        }
        memcpy(val, eq + 1, vlen);
        val[vlen] = 0;
        char *stop;
        errno = 0;
        /* only the characters of decimal numbers: strtol and strtod would also take leading
         * blanks, hexadecimal and "inf" */
        if (klen == 4 && !strncmp(s, "roll", 4)) {
            double r = strtod(val, &stop);
            int chars = strspn(val, "0123456789+-.eE") == vlen;
            int range = errno && !(errno == ERANGE && fabs(r) < 1); /* underflow: a tiny roll */
            if (!chars || *stop || range || !isfinite(r) || r < -360 || r > 360 || seen_roll++)
                return fail(err, errlen, "pose: %s must be a number of degrees in [%d, %d], once",
                            "roll", -360, 360);
            out->roll_deg = r + 0.0; /* -0 (and a negative underflow) is the roll 0 */
        } else {
            long v = strtol(val, &stop, 10);
            int bad = strspn(val, "0123456789") != vlen || *stop || errno || v > INT32_MAX;
            if (klen == 4 && !strncmp(s, "view", 4)) {
                if (bad || v >= nviews || seen_view++)
                    return fail(err, errlen, "pose: %s must be an integer in [%d, %d], once",
                                "view", 0, nviews - 1);
                out->view = (int)v;
            } else {
                int p = part_index(s, klen);
                if (p <= 0) {
                    if (err && errlen)
                        snprintf(err, errlen,
                                 "pose: unknown key '%.*s' (view, roll, thumb, index, middle, "
                                 "ring, pinky)",
                                 (int)klen, s);
                    return -1;
                }
                if (bad || v >= hp_hand_nsettings(p) || seen[p]++)
                    return fail(err, errlen, "pose: %s must be an integer in [%d, %d], once",
                                hp_hand_part_name(p), 0, hp_hand_nsettings(p) - 1);
                out->setting[p] = (int)v;
            }
        }
        if (*end && !end[1]) {
            if (err && errlen) snprintf(err, errlen, "pose: a ',' ends the pose");
            return -1;
        }
        s = *end ? end + 1 : end;
    }
    if (!seen_view)
        return fail(err, errlen, "pose: %s is required (an integer in [%d, %d])", "view", 0,
                    nviews - 1);
    for (int p = 1; p < HP_NPARTS; p++)
        if (!seen[p])
            return fail(err, errlen, "pose: %s is required (an integer in [%d, %d])",
                        hp_hand_part_name(p), 0, hp_hand_nsettings(p) - 1);
    return 0;
}

int hp_parts_parse(const char *text, unsigned *mask, char *err, size_t errlen) {
    *mask = 0;
    const char *s = text ? text : "";
    while (*s) {
        const char *end = strchr(s, ',');
        if (!end) end = s + strlen(s);
        int p = part_index(s, (size_t)(end - s));
        if (p < 0 || (*mask >> p & 1)) {
            if (err && errlen)
                snprintf(err, errlen,
                         "parts: '%.*s' is not a part or is named twice (palm, thumb, index, "
                         "middle, ring, pinky)",
                         (int)(end - s), s);
            return -1;
        }
        *mask |= 1u << p;
        if (*end && !end[1]) {
            if (err && errlen) snprintf(err, errlen, "parts: a ',' ends the list");
            return -1;
        }
        s = *end ? end + 1 : end;
    }
    if (!*mask) {
        if (err && errlen) snprintf(err, errlen, "parts: at least one part is needed");
        return -1;
    }
    return 0;
}

int hp_pose_render(hp_renderer *r, const hp_component *const *comps, uint32_t n,
                   const hp_component *palm, hp_result *res, char *err, size_t errlen) {
    hp_scene sc = {comps, n, HP_NPARTS, NULL, NULL};
    int with_palm = palm && n >= 2 && n < HP_NPARTS;
    for (uint32_t i = 0; with_palm && i < n; i++)
        if (comps[i] == palm || !strcmp(comps[i]->name, palm->name)) with_palm = 0;
    if (!with_palm) return hp_render(r, &sc, HP_RENDER_NO_VALIDATE, res, err, errlen);
    /* the palm joins the fingers and its sheets keep every depth order; it is only not drawn */
    const hp_component *with[HP_NPARTS];
    memcpy(with, comps, n * sizeof *comps);
    with[n] = palm;
    uint8_t hidden[HP_NPARTS] = {0};
    hidden[HP_PART_PALM] = 1;
    hp_scene sh = {with, n + 1, HP_NPARTS, hidden, NULL};
    return hp_render(r, &sh, HP_RENDER_NO_VALIDATE, res, err, errlen);
}
