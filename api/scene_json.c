/* scene_json.c - see scene_json.h. */
#include "scene_json.h"

#include <cjson/cJSON.h>
#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "hp_build.h"
#include "svg.h"
#include "utf8.h"

struct hp_scenefile {
    double unit, zunit;
    uint32_t nsurfaces, surfcap;
    uint32_t *surf_hash; /* open addressing over surf_names: index + 1, 0 empty */
    uint32_t hashcap;    /* a power of two, at least twice nsurfaces (or 0) */
    char **surf_names;
    char (*surf_colors)[8];
    uint32_t ncomponents;
    hp_component **comps;
    const hp_component **cptrs; /* the same, as the scene wants them */
    hp_scene scene;
    hp_scene_labels labels; /* the renderer's messages in the file's units and names */
};

/* Parse state: the file, the error buffer and the maxima that choose the default units. */
typedef struct parse_ctx {
    hp_scenefile *sf;
    char *err;
    size_t errlen;
    double maxxy, maxz;
    int pass; /* 1: check structure and measure, 2: quantise and build */
} parse_ctx;

#define PATHLEN 160

static int fail(parse_ctx *c, int code, const char *fmt, ...) {
    if (c->err && c->errlen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(c->err, c->errlen, fmt, ap);
        va_end(ap);
    }
    return code;
}

/* The control character or line break (C0, DEL, C1, U+2028, U+2029) at UTF-8 text s, or -1. */
static long control_at(const unsigned char *s) {
    if (s[0] < 0x20 || s[0] == 0x7f) return s[0];
    if (s[0] == 0xc2 && s[1] >= 0x80 && s[1] <= 0x9f) return s[1];
    if (s[0] == 0xe2 && s[1] == 0x80 && (s[2] == 0xa8 || s[2] == 0xa9)) return 0x2000 + s[2] - 0x80;
    return -1;
}

/* A name (component, surface) short enough to quote in a message and free of control
 * characters and line breaks, which would break the one-line messages and reach terminals raw.
 * The text is valid UTF-8 (checked before the parse). */
static int check_name(parse_ctx *c, const char *name, const char *path) {
    size_t n = strlen(name);
    if (n > HP_SCENE_NAME_MAX)
        return fail(c, HP_EINVAL, "%s: a name of %zu bytes (at most %d)", path, n,
                    HP_SCENE_NAME_MAX);
    for (size_t i = 0; i < n; i++) {
        long u = control_at((const unsigned char *)name + i);
        if (u >= 0)
            return fail(c, HP_EINVAL, "%s: control character U+%04lX in a name", path,
                        (unsigned long)u);
    }
    return 0;
}

/* The builder counts grid points, and points of the file can round to one. */
static int rounding_note(parse_ctx *c, int rc, const char *msg, size_t npts, size_t needed,
                         const char *path, const char *cname) {
    if (rc == HP_EINVAL && strstr(msg, "distinct points") && npts >= needed)
        return fail(c, rc,
                    "%s (component \"%s\"): %s (points of the file that round to one grid "
                    "point, unit %.15g, count once)",
                    path, cname, msg, c->sf->unit);
    return fail(c, rc, "%s (component \"%s\"): %s", path, cname, msg);
}

/* Rejects keys not in `allowed` (NULL-terminated) and keys given twice: cJSON keeps both. */
static int check_keys(parse_ctx *c, const cJSON *obj, const char *const *allowed,
                      const char *path) {
    for (const cJSON *it = obj->child; it; it = it->next) {
        int ok = 0;
        for (const char *const *a = allowed; *a; a++)
            if (strcmp(it->string, *a) == 0) ok = 1;
        if (!ok) return fail(c, HP_EINVAL, "%s: unknown key \"%s\"", path, it->string);
        for (const cJSON *p = obj->child; p != it; p = p->next)
            if (strcmp(p->string, it->string) == 0)
                return fail(c, HP_EINVAL, "%s: duplicate key \"%s\"", path, it->string);
    }
    return 0;
}

/* FNV-1a: surface names are looked up once per boundary side, so a scene of many surfaces must
 * not search them all each time. */
static uint32_t name_hash(const char *s) {
    uint32_t h = 2166136261u;
    for (; *s; s++) h = (h ^ (unsigned char)*s) * 16777619u;
    return h;
}

static int32_t surface_find(const hp_scenefile *sf, const char *name) {
    if (!sf->hashcap) return HP_NONE;
    for (uint32_t m = sf->hashcap - 1, i = name_hash(name) & m;; i = (i + 1) & m) {
        uint32_t k = sf->surf_hash[i];
        if (!k) return HP_NONE;
        if (strcmp(sf->surf_names[k - 1], name) == 0) return (int32_t)(k - 1);
    }
}

static void hash_put(hp_scenefile *sf, uint32_t idx) {
    uint32_t m = sf->hashcap - 1, i = name_hash(sf->surf_names[idx]) & m;
    while (sf->surf_hash[i]) i = (i + 1) & m;
    sf->surf_hash[i] = idx + 1;
}

/* Room in the index for one more name: 0 or HP_ENOMEM. */
static int hash_reserve(hp_scenefile *sf) {
    if (2 * ((uint64_t)sf->nsurfaces + 1) <= sf->hashcap) return 0;
    uint32_t cap = sf->hashcap ? 2 * sf->hashcap : 16;
    uint32_t *h = calloc(cap, sizeof *h);
    if (!h) return HP_ENOMEM;
    free(sf->surf_hash);
    sf->surf_hash = h;
    sf->hashcap = cap;
    for (uint32_t i = 0; i < sf->nsurfaces; i++) hash_put(sf, i);
    return 0;
}

static int32_t surface_add(parse_ctx *c, const char *name, const char *color) {
    hp_scenefile *sf = c->sf;
    if (sf->nsurfaces == sf->surfcap) {
        uint32_t cap = sf->surfcap ? 2 * sf->surfcap : 8;
        char **n = realloc(sf->surf_names, cap * sizeof *n);
        if (!n) return HP_ENOMEM;
        sf->surf_names = n;
        char(*col)[8] = realloc(sf->surf_colors, cap * sizeof *col);
        if (!col) return HP_ENOMEM;
        sf->surf_colors = col;
        sf->surfcap = cap;
    }
    char *copy = hash_reserve(sf) ? NULL : strdup(name);
    if (!copy) return HP_ENOMEM;
    uint32_t i = sf->nsurfaces;
    sf->surf_names[i] = copy;
    hash_put(sf, i);
    if (color && strlen(color) == 4) {
        /* "#rgb" -> "#rrggbb" so that every colour has one spelling. */
        snprintf(sf->surf_colors[i], 8, "#%c%c%c%c%c%c", color[1], color[1], color[2], color[2],
                 color[3], color[3]);
    } else {
        snprintf(sf->surf_colors[i], 8, "%s", color ? color : hp_svg_default_color(i));
    }
    for (char *p = sf->surf_colors[i]; *p; p++) *p = (char)tolower((unsigned char)*p);
    sf->nsurfaces++;
    return (int32_t)i;
}

static int parse_surfaces(parse_ctx *c, const cJSON *arr) {
    static const char *const keys[] = {"id", "color", NULL};
    if (!cJSON_IsArray(arr)) return fail(c, HP_EINVAL, "surfaces: expected an array");
    int i = 0;
    for (const cJSON *s = arr->child; s; s = s->next, i++) {
        char path[PATHLEN];
        snprintf(path, sizeof path, "surfaces[%d]", i);
        if (!cJSON_IsObject(s)) return fail(c, HP_EINVAL, "%s: expected an object", path);
        int rc = check_keys(c, s, keys, path);
        if (rc) return rc;
        const cJSON *id = cJSON_GetObjectItemCaseSensitive(s, "id");
        const cJSON *col = cJSON_GetObjectItemCaseSensitive(s, "color");
        if (!cJSON_IsString(id) || !id->valuestring[0])
            return fail(c, HP_EINVAL, "%s.id: expected a non-empty string", path);
        char idpath[PATHLEN + 8];
        snprintf(idpath, sizeof idpath, "%s.id", path);
        if ((rc = check_name(c, id->valuestring, idpath))) return rc;
        if (col && (!cJSON_IsString(col) || !hp_svg_color_valid(col->valuestring)))
            return fail(c, HP_EINVAL, "%s.color: expected \"#rgb\" or \"#rrggbb\" (surface \"%s\")",
                        path, id->valuestring);
        if (surface_find(c->sf, id->valuestring) != HP_NONE)
            return fail(c, HP_EINVAL, "%s.id: duplicate surface \"%s\"", path, id->valuestring);
        int32_t k = surface_add(c, id->valuestring, col ? col->valuestring : NULL);
        if (k < 0) return fail(c, k, "%s: out of memory", path);
    }
    return 0;
}

/* A surface reference: a string (added on first use) or null/absent for none. */
static int parse_side(parse_ctx *c, const cJSON *v, const char *path, const char *cname,
                      int32_t *out) {
    *out = HP_NONE;
    if (!v || cJSON_IsNull(v)) return 0;
    if (!cJSON_IsString(v) || !v->valuestring[0])
        return fail(c, HP_EINVAL, "%s: expected a surface id or null (component \"%s\")", path,
                    cname);
    int rc = check_name(c, v->valuestring, path);
    if (rc) return rc;
    int32_t k = surface_find(c->sf, v->valuestring);
    if (k == HP_NONE) k = surface_add(c, v->valuestring, NULL);
    if (k < 0) return fail(c, k, "%s: out of memory", path);
    *out = k;
    return 0;
}

static int quantise(parse_ctx *c, double v, double unit, const char *path, const char *cname,
                    int32_t *out) {
    double q = v / unit;
    long long r = fabs(q) < 4e9 ? llround(q) : (long long)4e9;
    if (r > HP_GRID_MAX || r < -HP_GRID_MAX)
        return fail(
            c, HP_EINVAL,
            "%s: coordinate %.17g is beyond the grid (%d units of %.17g) (component \"%s\")", path,
            v, HP_GRID_MAX, unit, cname);
    *out = (int32_t)r;
    return 0;
}

/*
 * "points": pass 1 checks the shape and records the maxima, pass 2 fills pts (n entries).
 */
static int parse_points(parse_ctx *c, const cJSON *arr, const char *path, const char *cname,
                        hp_vertex *pts, size_t *n) {
    if (!cJSON_IsArray(arr))
        return fail(c, HP_EINVAL, "%s: expected an array of points (component \"%s\")", path,
                    cname);
    size_t i = 0;
    for (const cJSON *p = arr->child; p; p = p->next, i++) {
        char pp[PATHLEN];
        snprintf(pp, sizeof pp, "%s[%zu]", path, i);
        if (!cJSON_IsArray(p))
            return fail(c, HP_EINVAL, "%s: expected [x, y] or [x, y, z] (component \"%s\")", pp,
                        cname);
        double v[3] = {0, 0, 0};
        int k = 0;
        for (const cJSON *x = p->child; x; x = x->next, k++) {
            if (k >= 3)
                return fail(c, HP_EINVAL, "%s: more than 3 coordinates (component \"%s\")", pp,
                            cname);
            if (!cJSON_IsNumber(x) || !(fabs(x->valuedouble) <= HP_SCENE_COORD_MAX))
                return fail(c, HP_EINVAL,
                            "%s[%d]: expected a number of magnitude <= %g (component \"%s\")", pp,
                            k, HP_SCENE_COORD_MAX, cname);
            v[k] = x->valuedouble;
        }
        if (k < 2)
            return fail(c, HP_EINVAL, "%s: fewer than 2 coordinates (component \"%s\")", pp, cname);
        if (c->pass == 1) {
            if (fabs(v[0]) > c->maxxy) c->maxxy = fabs(v[0]);
            if (fabs(v[1]) > c->maxxy) c->maxxy = fabs(v[1]);
            if (fabs(v[2]) > c->maxz) c->maxz = fabs(v[2]);
        } else {
            int rc = quantise(c, v[0], c->sf->unit, pp, cname, &pts[i].x);
            if (!rc) rc = quantise(c, v[1], c->sf->unit, pp, cname, &pts[i].y);
            if (!rc) rc = quantise(c, v[2], c->sf->zunit, pp, cname, &pts[i].z);
            if (rc) return rc;
        }
    }
    *n = i;
    return 0;
}

/* Grows a scratch array to hold n elements. */
static int reserve(void **buf, size_t *cap, size_t n, size_t size) {
    if (n <= *cap) return 0;
    size_t cap2 = *cap ? *cap : 64;
    while (cap2 < n) cap2 *= 2;
    void *p = realloc(*buf, cap2 * size);
    if (!p) return HP_ENOMEM;
    *buf = p;
    *cap = cap2;
    return 0;
}

typedef struct scratch {
    hp_vertex *pts;
    size_t ptscap;
    int8_t *qi;
    size_t qicap;
} scratch;

static int parse_boundary(parse_ctx *c, const cJSON *b, const char *path, const char *cname,
                          hp_builder *bld, scratch *s) {
    static const char *const keys[] = {"points", "closed", "left", "right", "qi_step", NULL};
    if (!cJSON_IsObject(b))
        return fail(c, HP_EINVAL, "%s: expected an object (component \"%s\")", path, cname);
    int rc = check_keys(c, b, keys, path);
    if (rc) return rc;
    char sub[120];
    const cJSON *pts = cJSON_GetObjectItemCaseSensitive(b, "points");
    const cJSON *closed = cJSON_GetObjectItemCaseSensitive(b, "closed");
    const cJSON *qi = cJSON_GetObjectItemCaseSensitive(b, "qi_step");
    if (!pts) return fail(c, HP_EINVAL, "%s: missing \"points\" (component \"%s\")", path, cname);
    if (closed && !cJSON_IsBool(closed))
        return fail(c, HP_EINVAL, "%s.closed: expected true or false (component \"%s\")", path,
                    cname);
    int32_t left, right;
    snprintf(sub, sizeof sub, "%s.left", path);
    if ((rc = parse_side(c, cJSON_GetObjectItemCaseSensitive(b, "left"), sub, cname, &left)))
        return rc;
    snprintf(sub, sizeof sub, "%s.right", path);
    if ((rc = parse_side(c, cJSON_GetObjectItemCaseSensitive(b, "right"), sub, cname, &right)))
        return rc;
    size_t npts = (size_t)cJSON_GetArraySize(pts);
    if (c->pass == 2 && reserve((void **)&s->pts, &s->ptscap, npts, sizeof *s->pts))
        return fail(c, HP_ENOMEM, "%s: out of memory", path);
    snprintf(sub, sizeof sub, "%s.points", path);
    if ((rc = parse_points(c, pts, sub, cname, s->pts, &npts))) return rc;
    if (qi) {
        if (!cJSON_IsArray(qi) || (size_t)cJSON_GetArraySize(qi) != npts)
            return fail(c, HP_EINVAL,
                        "%s.qi_step: expected an array of %zu integers, one per point "
                        "(component \"%s\")",
                        path, npts, cname);
        if (c->pass == 2 && reserve((void **)&s->qi, &s->qicap, npts, 1))
            return fail(c, HP_ENOMEM, "%s: out of memory", path);
        size_t i = 0;
        for (const cJSON *q = qi->child; q; q = q->next, i++) {
            double v = cJSON_IsNumber(q) ? q->valuedouble : NAN;
            if (!(v >= -127 && v <= 127) || v != floor(v))
                return fail(c, HP_EINVAL,
                            "%s.qi_step[%zu]: expected an integer in -127..127 (component \"%s\")",
                            path, i, cname);
            if (c->pass == 2) s->qi[i] = (int8_t)v;
        }
    }
    if (left != HP_NONE && left == right)
        return fail(c, HP_EINVAL, "%s: surface \"%s\" on both sides (component \"%s\")", path,
                    c->sf->surf_names[left], cname);
    if (c->pass == 1) return 0;
    char msg[256];
    msg[0] = 0;
    int is_closed = closed && cJSON_IsTrue(closed);
    rc = hp_builder_boundary(bld, s->pts, npts, is_closed, left, right, qi ? s->qi : NULL, msg,
                             sizeof msg);
    return rc ? rounding_note(c, rc, msg, npts, is_closed ? 3 : 2, path, cname) : 0;
}

static int parse_aux(parse_ctx *c, const cJSON *a, const char *path, const char *cname,
                     hp_builder *bld, scratch *s) {
    static const char *const keys[] = {"points", NULL};
    if (!cJSON_IsObject(a))
        return fail(c, HP_EINVAL, "%s: expected an object (component \"%s\")", path, cname);
    int rc = check_keys(c, a, keys, path);
    if (rc) return rc;
    const cJSON *pts = cJSON_GetObjectItemCaseSensitive(a, "points");
    if (!pts) return fail(c, HP_EINVAL, "%s: missing \"points\" (component \"%s\")", path, cname);
    size_t npts = (size_t)cJSON_GetArraySize(pts);
    if (c->pass == 2 && reserve((void **)&s->pts, &s->ptscap, npts, sizeof *s->pts))
        return fail(c, HP_ENOMEM, "%s: out of memory", path);
    char sub[120];
    snprintf(sub, sizeof sub, "%s.points", path);
    if ((rc = parse_points(c, pts, sub, cname, s->pts, &npts))) return rc;
    if (c->pass == 1) return 0;
    char msg[256];
    msg[0] = 0;
    rc = hp_builder_aux(bld, s->pts, npts, msg, sizeof msg);
    return rc ? rounding_note(c, rc, msg, npts, 2, path, cname) : 0;
}

static int parse_component(parse_ctx *c, const cJSON *comp, int idx, scratch *s) {
    static const char *const keys[] = {"name", "boundaries", "aux", NULL};
    char path[40], sub[80];
    snprintf(path, sizeof path, "components[%d]", idx);
    if (!cJSON_IsObject(comp)) return fail(c, HP_EINVAL, "%s: expected an object", path);
    int rc = check_keys(c, comp, keys, path);
    if (rc) return rc;
    const cJSON *name = cJSON_GetObjectItemCaseSensitive(comp, "name");
    if (!cJSON_IsString(name) || !name->valuestring[0])
        return fail(c, HP_EINVAL, "%s.name: expected a non-empty string", path);
    snprintf(sub, sizeof sub, "%s.name", path);
    if ((rc = check_name(c, name->valuestring, sub))) return rc;
    const char *cname = name->valuestring;
    const cJSON *bnds = cJSON_GetObjectItemCaseSensitive(comp, "boundaries");
    const cJSON *aux = cJSON_GetObjectItemCaseSensitive(comp, "aux");
    if (bnds && !cJSON_IsArray(bnds))
        return fail(c, HP_EINVAL, "%s.boundaries: expected an array (component \"%s\")", path,
                    cname);
    if (aux && !cJSON_IsArray(aux))
        return fail(c, HP_EINVAL, "%s.aux: expected an array (component \"%s\")", path, cname);
    hp_builder *bld = NULL;
    if (c->pass == 2) {
        bld = hp_builder_new(cname);
        if (!bld) return fail(c, HP_ENOMEM, "%s: out of memory", path);
    }
    int i = 0;
    for (const cJSON *b = bnds ? bnds->child : NULL; b && !rc; b = b->next, i++) {
        snprintf(sub, sizeof sub, "%s.boundaries[%d]", path, i);
        rc = parse_boundary(c, b, sub, cname, bld, s);
    }
    i = 0;
    for (const cJSON *a = aux ? aux->child : NULL; a && !rc; a = a->next, i++) {
        snprintf(sub, sizeof sub, "%s.aux[%d]", path, i);
        rc = parse_aux(c, a, sub, cname, bld, s);
    }
    if (!rc && c->pass == 2) {
        char msg[256];
        msg[0] = 0;
        hp_component *out = NULL;
        rc = hp_builder_finish(bld, &out, msg, sizeof msg);
        if (rc) {
            rc = fail(c, rc, "%s (component \"%s\"): %s", path, cname, msg);
        } else {
            hp_component_bbox(out);
            c->sf->comps[c->sf->ncomponents++] = out;
        }
    }
    hp_builder_free(bld);
    return rc;
}

/* The smallest power of two u with m / u <= HP_GRID_MAX (1 for m == 0). */
double hp_scenefile_default_unit(double m) {
    if (!(m > 0)) return 1.0;
    int e;
    frexp(m, &e);
    int k = e - HP_GRID_BITS;
    while (m / ldexp(1.0, k) > HP_GRID_MAX) k++;
    while (k > -1074 && m / ldexp(1.0, k - 1) <= HP_GRID_MAX) k--;
    return ldexp(1.0, k);
}

static int parse_grid(parse_ctx *c, const cJSON *g) {
    static const char *const keys[] = {"unit", "zunit", NULL};
    if (!cJSON_IsObject(g)) return fail(c, HP_EINVAL, "grid: expected an object");
    int rc = check_keys(c, g, keys, "grid");
    if (rc) return rc;
    const char *names[2] = {"unit", "zunit"};
    double *dst[2] = {&c->sf->unit, &c->sf->zunit};
    for (int i = 0; i < 2; i++) {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(g, names[i]);
        if (!v) continue;
        if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble) || !(v->valuedouble > 0))
            return fail(c, HP_EINVAL, "grid.%s: expected a finite number > 0", names[i]);
        *dst[i] = v->valuedouble;
    }
    return 0;
}

typedef struct named {
    const char *name;
    int index;
} named;

static int named_cmp(const void *a, const void *b) {
    const named *p = a, *q = b;
    int d = strcmp(p->name, q->name);
    return d ? d : (p->index > q->index) - (p->index < q->index);
}

/* Refuses a component name given twice, naming the earliest repeat and its first use; sorted,
 * not compared pairwise, since a scene may have many thousands of components. */
static int unique_names(parse_ctx *c, const cJSON *comps) {
    int n = cJSON_GetArraySize(comps), k = 0, i = 0;
    named *v = malloc(((size_t)n + 1) * sizeof *v);
    if (!v) return fail(c, HP_ENOMEM, "components: out of memory");
    for (const cJSON *a = comps->child; a; a = a->next, i++) {
        const cJSON *na = cJSON_IsObject(a) ? cJSON_GetObjectItemCaseSensitive(a, "name") : NULL;
        if (cJSON_IsString(na)) v[k++] = (named){na->valuestring, i}; /* else reported below */
    }
    qsort(v, (size_t)k, sizeof *v, named_cmp);
    int rep = -1, first = -1;
    for (int j = 1; j < k; j++)
        if (strcmp(v[j].name, v[j - 1].name) == 0 && (j < 2 || strcmp(v[j].name, v[j - 2].name)) &&
            (rep < 0 || v[j].index < v[rep].index))
            rep = j, first = j - 1;
    int rc = 0;
    if (rep >= 0)
        rc = fail(c, HP_EINVAL,
                  "components[%d].name: duplicate component \"%s\" (as components[%d])",
                  v[rep].index, v[rep].name, v[first].index);
    free(v);
    return rc;
}

static int parse_root(parse_ctx *c, const cJSON *root) {
    static const char *const keys[] = {"surfaces", "components", "grid", NULL};
    if (!cJSON_IsObject(root)) return fail(c, HP_EINVAL, "(root): expected an object");
    int rc = check_keys(c, root, keys, "(root)");
    if (rc) return rc;
    const cJSON *surfs = cJSON_GetObjectItemCaseSensitive(root, "surfaces");
    const cJSON *comps = cJSON_GetObjectItemCaseSensitive(root, "components");
    const cJSON *grid = cJSON_GetObjectItemCaseSensitive(root, "grid");
    if (!comps) return fail(c, HP_EINVAL, "(root): missing \"components\"");
    if (!cJSON_IsArray(comps)) return fail(c, HP_EINVAL, "components: expected an array");
    if (surfs && (rc = parse_surfaces(c, surfs))) return rc;
    if (grid && (rc = parse_grid(c, grid))) return rc;

    /* Component names are unique: they are the depth tie order. */
    if ((rc = unique_names(c, comps))) return rc;
    scratch s = {0};
    c->pass = 1;
    int i = 0;
    for (const cJSON *a = comps->child; a && !rc; a = a->next, i++)
        rc = parse_component(c, a, i, &s);
    if (rc) return rc;
    /* Pass 1 added the unlisted surfaces; pass 2 finds them again by name. */
    if (c->sf->unit == 0) c->sf->unit = hp_scenefile_default_unit(c->maxxy);
    if (c->sf->zunit == 0) c->sf->zunit = hp_scenefile_default_unit(c->maxz);
    size_t n = (size_t)cJSON_GetArraySize(comps);
    c->sf->comps = calloc(n ? n : 1, sizeof *c->sf->comps);
    c->sf->cptrs = calloc(n ? n : 1, sizeof *c->sf->cptrs);
    if (!c->sf->comps || !c->sf->cptrs) return fail(c, HP_ENOMEM, "components: out of memory");
    c->pass = 2;
    i = 0;
    for (const cJSON *a = comps->child; a && !rc; a = a->next, i++)
        rc = parse_component(c, a, i, &s);
    free(s.pts);
    free(s.qi);
    return rc;
}

/* One pass over the text before cJSON sees it: *nul_at, where a string holds the escape \u0000
 * (else len): cJSON ends its copy of the string there, so "S\u0000x" would silently be the name
 * "S" (and a key "points\u0000x" the key "points"); and the return, at least the number of values
 * cJSON would make (one per comma or opening bracket outside strings, plus one). */
static size_t scan_text(const char *t, size_t len, size_t *nul_at) {
    size_t values = 1;
    int in = 0;
    *nul_at = len;
    for (size_t i = 0; i < len; i++) {
        char ch = t[i];
        if (ch == '"') {
            in = !in;
        } else if (in) {
            if (ch != '\\' || i + 1 >= len) continue;
            if (len - i >= 6 && !memcmp(t + i + 1, "u0000", 5) && *nul_at == len) *nul_at = i;
            i++; /* the escaped character, a quote or backslash among them */
        } else {
            values += ch == ',' || ch == '[' || ch == '{';
        }
    }
    return values;
}

int hp_scenefile_parse(const char *json, size_t len, hp_scenefile **out, char *err, size_t errlen) {
    *out = NULL;
    if (err && errlen) err[0] = 0;
    hp_scenefile *sf = calloc(1, sizeof *sf);
    parse_ctx c = {.sf = sf, .err = err, .errlen = errlen};
    if (!sf) return fail(&c, HP_ENOMEM, "out of memory");
    /* cJSON's "require NUL-terminated" wants the NUL inside the length: parse a terminated
     * copy, and refuse an embedded NUL that would hide the rest of the input. */
    if (memchr(json, 0, len)) {
        free(sf);
        return fail(&c, HP_EINVAL, "(root): invalid JSON: NUL byte in the input");
    }
    char *text = malloc(len + 1);
    if (!text) {
        free(sf);
        return fail(&c, HP_ENOMEM, "out of memory");
    }
    memcpy(text, json, len);
    text[len] = 0;
    /* JSON is UTF-8, and names go on into JSON and SVG output: bad bytes would break both */
    size_t bad = hp_utf8_invalid_at(text, len);
    if (bad < len) {
        free(text);
        free(sf);
        return fail(&c, HP_EINVAL, "(root): invalid UTF-8 at byte %zu", bad);
    }
    size_t nul, values = scan_text(text, len, &nul);
    if (nul < len || values > HP_SCENE_VALUES_MAX) {
        free(text);
        free(sf);
        if (nul < len)
            return fail(&c, HP_EINVAL,
                        "(root): \\u0000 in a string at byte %zu (names hold no NUL)", nul);
        /* the parse tree takes about 80 bytes per value */
        return fail(&c, HP_EINVAL,
                    "(root): more than %d values (numbers, strings, arrays, objects)",
                    HP_SCENE_VALUES_MAX);
    }
    const char *end = NULL;
    cJSON *root = cJSON_ParseWithLengthOpts(text, len + 1, &end, 1);
    int rc;
    if (!root) {
        /* end points at the fault when cJSON could tell, never past the input. */
        size_t off = end && end >= text && end <= text + len ? (size_t)(end - text) : 0;
        rc = fail(&c, HP_EINVAL, "(root): invalid JSON near byte %zu", off);
    } else {
        rc = parse_root(&c, root);
        cJSON_Delete(root);
    }
    free(text);
    if (rc) {
        hp_scenefile_free(sf);
        return rc;
    }
    for (uint32_t i = 0; i < sf->ncomponents; i++) sf->cptrs[i] = sf->comps[i];
    sf->scene.components = sf->cptrs;
    sf->scene.ncomponents = sf->ncomponents;
    sf->scene.nsurfaces = sf->nsurfaces;
    sf->labels =
        (hp_scene_labels){sf->unit, sf->zunit, (const char *const *)sf->surf_names, sf->nsurfaces};
    sf->scene.labels = &sf->labels;
    *out = sf;
    return 0;
}

void hp_scenefile_free(hp_scenefile *sf) {
    if (!sf) return;
    for (uint32_t i = 0; i < sf->ncomponents; i++) hp_component_free(sf->comps[i]);
    for (uint32_t i = 0; i < sf->nsurfaces; i++) free(sf->surf_names[i]);
    free(sf->surf_names);
    free(sf->surf_hash);
    free(sf->surf_colors);
    free(sf->comps);
    free(sf->cptrs);
    free(sf);
}

const hp_scene *hp_scenefile_scene(const hp_scenefile *sf) {
    return &sf->scene;
}
uint32_t hp_scenefile_nsurfaces(const hp_scenefile *sf) {
    return sf->nsurfaces;
}
double hp_scenefile_unit(const hp_scenefile *sf) {
    return sf->unit;
}
double hp_scenefile_zunit(const hp_scenefile *sf) {
    return sf->zunit;
}

const char *hp_scenefile_surface_name(const hp_scenefile *sf, uint32_t surface) {
    return surface < sf->nsurfaces ? sf->surf_names[surface] : NULL;
}

const char *hp_scenefile_surface_color(const hp_scenefile *sf, uint32_t surface) {
    return surface < sf->nsurfaces ? sf->surf_colors[surface] : NULL;
}

int32_t hp_scenefile_surface_index(const hp_scenefile *sf, const char *name) {
    return surface_find(sf, name);
}

/* A JSON string; UTF-8 passes through, control characters become \u escapes. */
static void put_json_string(FILE *f, const char *s) {
    fputc('"', f);
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\')
            fprintf(f, "\\%c", ch);
        else if (ch < 0x20)
            fprintf(f, "\\u%04x", ch);
        else
            fputc(ch, f);
    }
    fputc('"', f);
}

/* A unit of 1/n for an n that is not a power of two: its values are decimals like 0.3, which
 * %.17g would spell 0.29999999999999999. */
static int decimal_unit(double unit) {
    double inv = hp_unit_whole_inverse(unit);
    int e;
    return inv > 1 && frexp(inv, &e) != 0.5;
}

/* v with the fewest significant digits (15 to 17) that read back as v. */
static void put_shortest(FILE *f, double v) {
    char buf[40];
    for (int digits = 15; digits < 17; digits++) {
        snprintf(buf, sizeof buf, "%.*g", digits, v);
        if (strtod(buf, NULL) == v) {
            fputs(buf, f);
            return;
        }
    }
    fprintf(f, "%.17g", v);
}

static void put_coord(FILE *f, double v, int shortest) {
    if (shortest)
        put_shortest(f, v);
    else
        fprintf(f, "%.17g", v);
}

int hp_result_write_json(FILE *f, const hp_result *res, double unit, uint32_t nnames,
                         const char *const *names) {
    int shortest = decimal_unit(unit);
    fputs("{\"polygons\": [", f);
    for (uint32_t p = 0; p < res->npolygons; p++) {
        const hp_polygon *pg = &res->polygons[p];
        const char *name =
            pg->surface >= 0 && (uint32_t)pg->surface < nnames ? names[pg->surface] : NULL;
        fputs(p ? ",\n  {\"surface\": " : "\n  {\"surface\": ", f);
        if (name)
            put_json_string(f, name);
        else
            fputs("null", f);
        fputs(", \"rings\": [", f);
        for (uint32_t r = 0; r < pg->ring_count; r++) {
            const hp_ring *ring = &res->rings[pg->ring_first + r];
            fputs(r ? ", [" : "[", f);
            for (uint32_t k = 0; k < ring->count; k++) {
                const double *pt = &res->xy[2 * (size_t)(ring->first + k)];
                /* A unit of 1/n divides by n (0.3, not 0.30000000000000004), and the digits
                 * are the fewest that read back exactly; else %.17g, which round-trips. */
                fputs(k ? ", [" : "[", f);
                put_coord(f, hp_grid_to_units(pt[0], unit), shortest);
                fputs(", ", f);
                put_coord(f, hp_grid_to_units(pt[1], unit), shortest);
                fputc(']', f);
            }
            fputc(']', f);
        }
        fputs("]}", f);
    }
    const hp_stats *st = &res->stats;
    fprintf(f,
            "%s],\n \"stats\": {\"components\": %u, \"curves\": %u, \"segments\": %u, "
            "\"crossings\": %u, \"events\": %u, \"time_us\": %llu}}\n",
            res->npolygons ? "\n " : "", st->components, st->curves, st->segments, st->crossings,
            st->events, (unsigned long long)(st->time_ns / 1000));
    return ferror(f) ? -1 : 0;
}

int hp_scenefile_write_json(FILE *f, const hp_scenefile *sf, const hp_result *res) {
    return hp_result_write_json(f, res, sf->unit, sf->nsurfaces,
                                (const char *const *)sf->surf_names);
}

int hp_scenefile_write_svg(FILE *f, const hp_scenefile *sf, const hp_result *res) {
    hp_svg_style st = {
        .unit = sf->unit,
        .nsurfaces = sf->nsurfaces,
        .names = (const char *const *)sf->surf_names,
    };
    /* surf_colors is an array of char[8], not of pointers: pass pointers to them. */
    const char **cols = malloc((sf->nsurfaces ? sf->nsurfaces : 1) * sizeof *cols);
    if (!cols) return -1;
    for (uint32_t i = 0; i < sf->nsurfaces; i++) cols[i] = sf->surf_colors[i];
    st.colors = cols;
    int rc = hp_svg_write(f, res, &st);
    free(cols);
    return rc;
}
