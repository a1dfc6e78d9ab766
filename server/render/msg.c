/* msg.c - see msg.h. */
#include "msg.h"

#include <stdio.h>
#include <string.h>

#define NAME_MAX_BYTES 64

const char *hp_msg_name(const char *name, char *buf, size_t len) {
    size_t n = strlen(name);
    if (n <= NAME_MAX_BYTES) {
        snprintf(buf, len, "%s", name);
        return buf;
    }
    n = NAME_MAX_BYTES;
    while (n > 0 && ((unsigned char)name[n] & 0xc0) == 0x80) n--; /* inside a character */
    snprintf(buf, len, "%.*s...", (int)n, name);
    return buf;
}

static double in_units(const hp_scene_labels *lb, double g, int z) {
    double unit = lb ? (z ? lb->zunit : lb->unit) : 1;
    return unit > 0 ? hp_grid_to_units(g, unit) : g;
}

const char *hp_msg_xy(const hp_scene_labels *lb, double x, double y, char *buf, size_t len) {
    snprintf(buf, len, "(%.9g, %.9g)", in_units(lb, x, 0), in_units(lb, y, 0));
    return buf;
}

const char *hp_msg_xyz(const hp_scene_labels *lb, double x, double y, double z, char *buf,
                       size_t len) {
    snprintf(buf, len, "(%.9g, %.9g, %.9g)", in_units(lb, x, 0), in_units(lb, y, 0),
             in_units(lb, z, 1));
    return buf;
}

const char *hp_msg_surface(const hp_scene_labels *lb, int32_t surface, char *buf, size_t len) {
    if (lb && lb->surface_names && surface >= 0 && (uint32_t)surface < lb->nsurfaces &&
        lb->surface_names[surface]) {
        char name[NAME_MAX_BYTES + 4];
        snprintf(buf, len, "surface '%s'",
                 hp_msg_name(lb->surface_names[surface], name, sizeof name));
    } else {
        snprintf(buf, len, "surface %d", (int)surface);
    }
    return buf;
}

const char *hp_msg_curve(const hp_scene_labels *lb, const hp_component *k, uint32_t i, char *buf,
                         size_t len) {
    const hp_curve *c = &k->curves[i];
    const hp_vertex *a = &k->verts[c->first], *b = &k->verts[c->first + c->count - 1];
    char name[NAME_MAX_BYTES + 4], pa[64], pb[64];
    snprintf(buf, len, "component '%s' curve %u (from %s to %s)",
             hp_msg_name(k->name, name, sizeof name), i, hp_msg_xy(lb, a->x, a->y, pa, sizeof pa),
             hp_msg_xy(lb, b->x, b->y, pb, sizeof pb));
    return buf;
}
