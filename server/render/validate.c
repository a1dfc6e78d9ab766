/*
 * validate.c - the scene validator: rejects what the pipeline cannot render, with a message naming
 * the component and curve.
 *
 * Checked here: unique non-empty names; vertices on the grid and strictly increasing
 * lexicographically within each curve; surfaces in range, a boundary with at least one surface
 * and not the same on both sides, an auxiliary curve with none; curves sorted by first vertex;
 * folds in range, sorted, not on two-sided boundaries; boundaries that close: at every 3-D point,
 * for every surface, as many boundary ends leave as arrive (walking with the surface on the
 * left); a component's own list of vertex events, if it has one, is the one its curves give. What
 * only the arrangement shows (a loop no curve connects, depth orders that contradict
 * each other) is reported by the QI and polygon steps.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "exact.h"
#include "hp_build.h"
#include "hp_render.h"
#include "msg.h"

#define FAIL(...)                                                                                  \
    do {                                                                                           \
        if (err && errlen) snprintf(err, errlen, __VA_ARGS__);                                     \
        rc = HP_EINVAL;                                                                            \
        goto done;                                                                                 \
    } while (0)

typedef struct endpoint {
    int32_t x, y, z;
    int32_t surface;
    int32_t delta; /* +1 a boundary leaves, -1 arrives (surface on the left) */
    uint32_t curve;
} endpoint;

static int endpoint_cmp(const void *pa, const void *pb) {
    const endpoint *a = pa, *b = pb;
    if (a->x != b->x) return a->x < b->x ? -1 : 1;
    if (a->y != b->y) return a->y < b->y ? -1 : 1;
    if (a->z != b->z) return a->z < b->z ? -1 : 1;
    if (a->surface != b->surface) return a->surface < b->surface ? -1 : 1;
    return (a->curve > b->curve) - (a->curve < b->curve);
}

static int on_grid(const hp_vertex *v) {
    return v->x >= -HP_GRID_MAX && v->x <= HP_GRID_MAX && v->y >= -HP_GRID_MAX &&
           v->y <= HP_GRID_MAX && v->z >= -HP_GRID_MAX && v->z <= HP_GRID_MAX;
}

static int check_curve(const hp_scene_labels *lb, const hp_component *k, uint32_t i, uint32_t nsurf,
                       char *err, size_t errlen) {
    int rc = 0;
    const hp_curve *c = &k->curves[i];
    const char *n = k->name;
    if (c->count < 2 || c->first > k->nverts || c->count > k->nverts - c->first)
        FAIL("component '%s' curve %u: vertex range out of bounds or fewer than 2 vertices", n, i);
    for (uint32_t j = 0; j < c->count; j++) {
        const hp_vertex *v = &k->verts[c->first + j];
        if (!on_grid(v))
            FAIL("component '%s' curve %u vertex %u: (%d, %d, %d) is off the grid (|v| <= %d)", n,
                 i, j, v->x, v->y, v->z, HP_GRID_MAX);
        if (j && hp_vert_cmp(v - 1, v) >= 0)
            FAIL("component '%s' curve %u vertex %u: vertices are not in strictly increasing "
                 "lexicographic order (x, then y)",
                 n, i, j);
    }
    int aux = (c->flags & HP_CURVE_AUX) != 0;
    for (int side = 0; side < 2; side++) {
        int32_t s = side ? c->below : c->above;
        if (s != HP_NONE && (s < 0 || (uint32_t)s >= nsurf))
            FAIL("component '%s' curve %u: surface %d out of range (0..%u)", n, i, s, nsurf);
    }
    if (aux && (c->above != HP_NONE || c->below != HP_NONE))
        FAIL("component '%s' curve %u: an auxiliary curve has no surface", n, i);
    if (!aux && c->above == HP_NONE && c->below == HP_NONE)
        FAIL("component '%s' curve %u: a boundary needs a surface on at least one side", n, i);
    if (!aux && c->above == c->below) {
        char curve[HP_MSG_CURVE_LEN], surf[HP_MSG_SURFACE_LEN];
        FAIL("%s: %s on both sides contradicts itself", hp_msg_curve(lb, k, i, curve, sizeof curve),
             hp_msg_surface(lb, c->above, surf, sizeof surf));
    }
    if (c->fold_count) {
        if (c->fold_first > k->nfolds || c->fold_count > k->nfolds - c->fold_first)
            FAIL("component '%s' curve %u: fold range out of bounds", n, i);
        if (c->above != HP_NONE && c->below != HP_NONE)
            FAIL("component '%s' curve %u: folds are not allowed on a two-sided boundary", n, i);
        for (uint32_t f = 0; f < c->fold_count; f++) {
            const hp_fold *fd = &k->folds[c->fold_first + f];
            if (fd->curve != i || fd->vertex >= c->count ||
                (f && fd->vertex <= k->folds[c->fold_first + f - 1].vertex) ||
                fd->cover_before < 0 || fd->cover_after < 0)
                FAIL("component '%s' curve %u fold %u: bad curve, vertex order or cover", n, i, f);
        }
    }
done:
    return rc;
}

static int check_closure(const hp_scene_labels *lb, const hp_component *k, char *err,
                         size_t errlen) {
    int rc = 0;
    endpoint *e = malloc((4 * (size_t)k->ncurves + 1) * sizeof *e);
    if (!e) {
        if (err && errlen) snprintf(err, errlen, "out of memory");
        return HP_ENOMEM;
    }
    size_t n = 0;
    for (uint32_t i = 0; i < k->ncurves; i++) {
        const hp_curve *c = &k->curves[i];
        if (c->flags & HP_CURVE_AUX) continue;
        const hp_vertex *a = &k->verts[c->first], *b = &k->verts[c->first + c->count - 1];
        if (c->above != HP_NONE) { /* walked forward */
            e[n++] = (endpoint){a->x, a->y, a->z, c->above, +1, i};
            e[n++] = (endpoint){b->x, b->y, b->z, c->above, -1, i};
        }
        if (c->below != HP_NONE) { /* walked backward */
            e[n++] = (endpoint){b->x, b->y, b->z, c->below, +1, i};
            e[n++] = (endpoint){a->x, a->y, a->z, c->below, -1, i};
        }
    }
    qsort(e, n, sizeof *e, endpoint_cmp);
    for (size_t i = 0; i < n;) {
        size_t j = i;
        int sum = 0;
        while (j < n && e[j].x == e[i].x && e[j].y == e[i].y && e[j].z == e[i].z &&
               e[j].surface == e[i].surface)
            sum += e[j++].delta;
        if (sum != 0) {
            char curve[HP_MSG_CURVE_LEN], surf[HP_MSG_SURFACE_LEN], at[96];
            FAIL("%s: the boundary of %s does not close at %s (%d more %s than %s)",
                 hp_msg_curve(lb, k, e[i].curve, curve, sizeof curve),
                 hp_msg_surface(lb, e[i].surface, surf, sizeof surf),
                 hp_msg_xyz(lb, e[i].x, e[i].y, e[i].z, at, sizeof at), sum > 0 ? sum : -sum,
                 sum > 0 ? "leave" : "arrive", sum > 0 ? "arrive" : "leave");
        }
        i = j;
    }
done:
    free(e);
    return rc;
}

/* A component's own event list drives the sweep in place of its curves: it must be theirs. */
static int check_events(const hp_component *k, char *err, size_t errlen) {
    int rc = 0;
    size_t n = hp_component_nevents(k);
    hp_vevent *want = NULL;
    if (k->nevents != n)
        FAIL("component '%s': %u vertex events, where its curves have %zu", k->name, k->nevents, n);
    want = malloc((n ? n : 1) * sizeof *want);
    if (!want || hp_component_events(k, want)) {
        if (err && errlen) snprintf(err, errlen, "out of memory");
        rc = HP_ENOMEM;
        goto done;
    }
    for (size_t i = 0; i < n; i++)
        if (k->events[i].curve != want[i].curve || k->events[i].at != want[i].at)
            FAIL("component '%s': vertex event %zu is not curve %u's vertex %u, as "
                 "hp_component_events orders them",
                 k->name, i, want[i].curve, want[i].at - k->curves[want[i].curve].first);
done:
    free(want);
    return rc;
}

static int check_component(const hp_scene_labels *lb, const hp_component *k, uint32_t nsurf,
                           char *err, size_t errlen) {
    int rc = 0;
    if (!k->name || !k->name[0]) FAIL("a component has no name");
    if (k->ncurves && (!k->curves || !k->verts)) FAIL("component '%s': no curve data", k->name);
    if (k->nfolds && !k->folds) FAIL("component '%s': no fold data", k->name);
    for (uint32_t i = 0; i < k->ncurves; i++) {
        rc = check_curve(lb, k, i, nsurf, err, errlen);
        if (rc) goto done;
        if (i && hp_vert_cmp(&k->verts[k->curves[i - 1].first], &k->verts[k->curves[i].first]) > 0)
            FAIL("component '%s' curve %u: curves are not sorted by first vertex", k->name, i);
    }
    hp_component box = *k; /* its curves were checked: hp_component_bbox reads them all */
    hp_component_bbox(&box);
    /* Exactly the curves' box: components whose boxes overlap must be joined by crossings (merge.c
     * gives each group one seed), so a wider box could only turn a good scene into an error. */
    if (k->ncurves && memcmp(box.bbox, k->bbox, sizeof k->bbox))
        FAIL("component '%s': its bounding box is not that of its curves (hp_component_bbox)",
             k->name);
    /* The sweep never tests two boundaries of a presplit component against each other. */
    if (k->flags & HP_COMP_PRESPLIT) {
        int presplit = hp_component_presplit(k);
        if (presplit < 0) {
            if (err && errlen) snprintf(err, errlen, "out of memory");
            rc = presplit;
            goto done;
        }
        if (!presplit)
            FAIL("component '%s': marked presplit, but two of its boundary curves cross", k->name);
    }
    if (k->events) {
        rc = check_events(k, err, errlen);
        if (rc) goto done;
    }
    rc = check_closure(lb, k, err, errlen);
done:
    return rc;
}

static int name_cmp(const void *a, const void *b) {
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

int hp_validate(const hp_scene *scene, char *err, size_t errlen) {
    int rc = 0;
    const char **names = NULL;
    if (!scene || (scene->ncomponents && !scene->components)) FAIL("no scene");
    for (uint32_t i = 0; i < scene->ncomponents; i++) {
        if (!scene->components[i]) FAIL("component %u is missing", i);
        rc = check_component(scene->labels, scene->components[i], scene->nsurfaces, err, errlen);
        if (rc) goto done;
    }
    names = malloc(((size_t)scene->ncomponents + 1) * sizeof *names);
    if (!names) {
        if (err && errlen) snprintf(err, errlen, "out of memory");
        return HP_ENOMEM;
    }
    for (uint32_t i = 0; i < scene->ncomponents; i++) names[i] = scene->components[i]->name;
    qsort(names, scene->ncomponents, sizeof *names, name_cmp);
    for (uint32_t i = 1; i < scene->ncomponents; i++)
        if (!strcmp(names[i - 1], names[i])) FAIL("component name '%s' is used twice", names[i]);
done:
    free(names);
    return rc;
}
