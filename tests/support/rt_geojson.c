/* rt_geojson.c - see rt_geojson.h. */
#include "rt_geojson.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static char *slurp(const char *path, size_t *len) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    size_t got;
    while (buf && (got = fread(buf + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) buf = realloc(buf, cap *= 2);
    }
    fclose(f);
    *len = n;
    return buf;
}

static int read_ring(const cJSON *arr, rt_gring *r) {
    memset(r, 0, sizeof *r);
    if (!cJSON_IsArray(arr)) return -1;
    size_t n = (size_t)cJSON_GetArraySize(arr);
    r->xy = malloc((2 * n + 2) * sizeof *r->xy);
    size_t k = 0;
    for (const cJSON *p = arr->child; p; p = p->next, k++) {
        const cJSON *x = cJSON_GetArrayItem(p, 0), *y = cJSON_GetArrayItem(p, 1);
        if (!cJSON_IsNumber(x) || !cJSON_IsNumber(y)) return -1;
        r->xy[2 * k] = x->valuedouble;
        r->xy[2 * k + 1] = y->valuedouble;
    }
    r->n = k;
    if (k >= 2 && r->xy[0] == r->xy[2 * (k - 1)] && r->xy[1] == r->xy[2 * (k - 1) + 1]) {
        r->closed = 1;
        r->n--;
    }
    return 0;
}

static int read_polygon(const cJSON *coords, rt_gpoly *p) {
    memset(p, 0, sizeof *p);
    if (!cJSON_IsArray(coords)) return -1;
    size_t n = (size_t)cJSON_GetArraySize(coords);
    p->rings = calloc(n ? n : 1, sizeof *p->rings);
    for (const cJSON *r = coords->child; r; r = r->next)
        if (read_ring(r, &p->rings[p->nrings++])) return -1;
    return 0;
}

static int read_geometry(const cJSON *geom, rt_ggeom *out) {
    const cJSON *type = cJSON_GetObjectItemCaseSensitive(geom, "type");
    const cJSON *coords = cJSON_GetObjectItemCaseSensitive(geom, "coordinates");
    if (!cJSON_IsString(type) || !cJSON_IsArray(coords)) return -1;
    if (strcmp(type->valuestring, "Polygon") != 0 && strcmp(type->valuestring, "MultiPolygon"))
        return -1;
    /* Go by the nesting, not the type: the suites hold "Polygon"s nested like MultiPolygons
     * and the reverse, which the libraries accept. 3 levels: a polygon, 4: a multipolygon. */
    int depth = 0;
    for (const cJSON *c = coords; cJSON_IsArray(c); c = c->child) depth++;
    if (depth == 3 || (depth == 1 && strcmp(type->valuestring, "Polygon") == 0)) {
        out->polys = calloc(1, sizeof *out->polys);
        out->npolys = 1;
        return read_polygon(coords, &out->polys[0]);
    }
    if (depth == 4 || depth == 1) { /* depth 1: an empty MultiPolygon */
        size_t n = (size_t)cJSON_GetArraySize(coords);
        out->polys = calloc(n ? n : 1, sizeof *out->polys);
        for (const cJSON *p = coords->child; p; p = p->next)
            if (read_polygon(p, &out->polys[out->npolys++])) return -1;
        return 0;
    }
    return -1;
}

static void add_geom(rt_gfile *g, const cJSON *geom, const cJSON *props, int *bad) {
    g->geoms = realloc(g->geoms, (g->ngeoms + 1) * sizeof *g->geoms);
    rt_ggeom *out = &g->geoms[g->ngeoms++];
    memset(out, 0, sizeof *out);
    const cJSON *op = props ? cJSON_GetObjectItemCaseSensitive(props, "operation") : NULL;
    if (cJSON_IsString(op)) snprintf(out->op, sizeof out->op, "%s", op->valuestring);
    const cJSON *opts = props ? cJSON_GetObjectItemCaseSensitive(props, "options") : NULL;
    const cJSON *prec = opts ? cJSON_GetObjectItemCaseSensitive(opts, "precision") : NULL;
    if (cJSON_IsNumber(prec)) out->precision = prec->valuedouble;
    const cJSON *comment = props ? cJSON_GetObjectItemCaseSensitive(props, "comment") : NULL;
    out->known_wrong = cJSON_IsString(comment) && strstr(comment->valuestring, "wrong result");
    if (!geom || read_geometry(geom, out)) *bad = 1;
}

int rt_geojson_load(const char *path, rt_gfile *out, char *err, size_t errlen) {
    memset(out, 0, sizeof *out);
    size_t len = 0;
    char *text = slurp(path, &len);
    if (!text) {
        snprintf(err, errlen, "%s: cannot read", path);
        return -1;
    }
    cJSON *root = cJSON_ParseWithLength(text, len);
    free(text);
    if (!root) {
        snprintf(err, errlen, "%s: invalid JSON", path);
        return -1;
    }
    int bad = 0;
    const cJSON *type = cJSON_GetObjectItemCaseSensitive(root, "type");
    const char *t = cJSON_IsString(type) ? type->valuestring : "";
    if (strcmp(t, "FeatureCollection") == 0) {
        const cJSON *fs = cJSON_GetObjectItemCaseSensitive(root, "features");
        for (const cJSON *f = fs ? fs->child : NULL; f; f = f->next)
            add_geom(out, cJSON_GetObjectItemCaseSensitive(f, "geometry"),
                     cJSON_GetObjectItemCaseSensitive(f, "properties"), &bad);
    } else if (strcmp(t, "GeometryCollection") == 0) {
        const cJSON *gs = cJSON_GetObjectItemCaseSensitive(root, "geometries");
        for (const cJSON *g = gs ? gs->child : NULL; g; g = g->next) add_geom(out, g, NULL, &bad);
    } else if (strcmp(t, "Feature") == 0) {
        add_geom(out, cJSON_GetObjectItemCaseSensitive(root, "geometry"),
                 cJSON_GetObjectItemCaseSensitive(root, "properties"), &bad);
    } else {
        add_geom(out, root, NULL, &bad);
    }
    cJSON_Delete(root);
    if (bad) {
        snprintf(err, errlen, "%s: not (Multi)Polygons", path);
        rt_gfile_free(out);
        return -1;
    }
    return 0;
}

void rt_gfile_free(rt_gfile *g) {
    for (size_t i = 0; i < g->ngeoms; i++) {
        for (size_t p = 0; p < g->geoms[i].npolys; p++) {
            for (size_t r = 0; r < g->geoms[i].polys[p].nrings; r++)
                free(g->geoms[i].polys[p].rings[r].xy);
            free(g->geoms[i].polys[p].rings);
        }
        free(g->geoms[i].polys);
    }
    free(g->geoms);
    memset(g, 0, sizeof *g);
}

void rt_gfile_frame(const rt_gfile *g, size_t first, size_t count, double *ox, double *oy,
                    double *maxabs) {
    double bb[4] = {INFINITY, INFINITY, -INFINITY, -INFINITY};
    for (size_t i = first; i < first + count && i < g->ngeoms; i++)
        for (size_t p = 0; p < g->geoms[i].npolys; p++)
            for (size_t r = 0; r < g->geoms[i].polys[p].nrings; r++) {
                const rt_gring *ring = &g->geoms[i].polys[p].rings[r];
                for (size_t k = 0; k < ring->n; k++) {
                    bb[0] = fmin(bb[0], ring->xy[2 * k]), bb[2] = fmax(bb[2], ring->xy[2 * k]);
                    bb[1] = fmin(bb[1], ring->xy[2 * k + 1]);
                    bb[3] = fmax(bb[3], ring->xy[2 * k + 1]);
                }
            }
    if (!(bb[0] <= bb[2])) bb[0] = bb[1] = bb[2] = bb[3] = 0;
    *ox = (bb[0] + bb[2]) / 2, *oy = (bb[1] + bb[3]) / 2;
    *maxabs = fmax(fmax(*ox - bb[0], bb[2] - *ox), fmax(*oy - bb[1], bb[3] - *oy));
}

double rt_gfile_maxabs(const rt_gfile *g, size_t first, size_t count) {
    double m = 0;
    for (size_t i = first; i < first + count && i < g->ngeoms; i++)
        for (size_t p = 0; p < g->geoms[i].npolys; p++)
            for (size_t r = 0; r < g->geoms[i].polys[p].nrings; r++) {
                const rt_gring *ring = &g->geoms[i].polys[p].rings[r];
                for (size_t k = 0; k < 2 * ring->n; k++)
                    if (fabs(ring->xy[k]) > m) m = fabs(ring->xy[k]);
            }
    return m;
}

double rt_gfile_perimeter(const rt_gfile *g, size_t first, size_t count, double scale) {
    double s = 0;
    for (size_t i = first; i < first + count && i < g->ngeoms; i++)
        for (size_t p = 0; p < g->geoms[i].npolys; p++)
            for (size_t r = 0; r < g->geoms[i].polys[p].nrings; r++) {
                const rt_gring *ring = &g->geoms[i].polys[p].rings[r];
                for (size_t k = 0; k < ring->n; k++) {
                    size_t j = (k + 1) % ring->n;
                    s += hypot(ring->xy[2 * j] - ring->xy[2 * k],
                               ring->xy[2 * j + 1] - ring->xy[2 * k + 1]);
                }
            }
    return s * scale;
}

void rt_gfile_to_flat(const rt_gfile *g, size_t first, size_t count, double ox, double oy,
                      double unit, rt_flat *out) {
    memset(out, 0, sizeof *out);
    for (size_t i = first; i < first + count && i < g->ngeoms; i++) {
        rt_poly *poly = rt_flat_add_poly(out);
        for (size_t p = 0; p < g->geoms[i].npolys; p++)
            for (size_t r = 0; r < g->geoms[i].polys[p].nrings; r++) {
                const rt_gring *ring = &g->geoms[i].polys[p].rings[r];
                int32_t *xy = malloc((2 * ring->n + 1) * sizeof *xy);
                for (size_t k = 0; k < ring->n; k++) {
                    xy[2 * k] = (int32_t)llround((ring->xy[2 * k] - ox) / unit);
                    xy[2 * k + 1] = (int32_t)llround((ring->xy[2 * k + 1] - oy) / unit);
                }
                rt_poly_add_ring(poly, xy, ring->n, r > 0)->open = !ring->closed;
                free(xy);
            }
    }
}

GEOSGeometry *rt_geos_ggeom(rt_geos *g, const rt_ggeom *geom, double ox, double oy, double scale) {
    GEOSGeometry *acc = rt_geos_empty(g);
    for (size_t p = 0; p < geom->npolys && acc; p++) {
        const rt_gpoly *poly = &geom->polys[p];
        const double **rings = calloc(poly->nrings ? poly->nrings : 1, sizeof *rings);
        size_t *counts = calloc(poly->nrings ? poly->nrings : 1, sizeof *counts);
        for (size_t r = 0; r < poly->nrings; r++) {
            double *xy = malloc((2 * poly->rings[r].n + 1) * sizeof *xy);
            for (size_t k = 0; k < poly->rings[r].n; k++) {
                xy[2 * k] = poly->rings[r].xy[2 * k] - ox;
                xy[2 * k + 1] = poly->rings[r].xy[2 * k + 1] - oy;
            }
            rings[r] = xy;
            counts[r] = poly->rings[r].n;
        }
        GEOSGeometry *part = rt_geos_evenodd(g, rings, counts, poly->nrings, scale);
        for (size_t r = 0; r < poly->nrings; r++) free((void *)rings[r]);
        free(rings);
        free(counts);
        GEOSGeometry *u = part ? GEOSUnion_r(rt_geos_ctx(g), acc, part) : NULL;
        rt_geos_destroy(g, part);
        rt_geos_destroy(g, acc);
        acc = u;
    }
    return acc;
}
