/* blob.c - the component codec (see blob.h). */
#include "store_fail.h"
#include "blob.h"

#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_build.h"

/* ---- CRC-32 ---- */

static uint32_t crc_table[256];
static pthread_once_t crc_once = PTHREAD_ONCE_INIT;

static void crc_init(void) {
    for (uint32_t i = 0; i < 256; i++) {
        uint32_t c = i;
        for (int k = 0; k < 8; k++) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        crc_table[i] = c;
    }
}

uint32_t store_crc32(uint32_t crc, const void *data, size_t n) {
    pthread_once(&crc_once, crc_init);
    const uint8_t *p = data;
    crc = ~crc;
    for (size_t i = 0; i < n; i++) crc = crc_table[(crc ^ p[i]) & 0xFF] ^ (crc >> 8);
    return ~crc;
}

/* ---- writer ---- */

typedef struct wbuf {
    uint8_t *p;
    size_t n, cap;
    int oom;
} wbuf;

static void put_byte(wbuf *w, uint8_t b) {
    if (w->oom) return;
    if (w->n == w->cap) {
        size_t cap = w->cap ? w->cap * 2 : 256;
        uint8_t *q = realloc(w->p, cap);
        if (!q) {
            w->oom = 1;
            return;
        }
        w->p = q;
        w->cap = cap;
    }
    w->p[w->n++] = b;
}

static void put_u(wbuf *w, uint64_t v) {
    while (v >= 0x80) {
        put_byte(w, (uint8_t)(v | 0x80));
        v >>= 7;
    }
    put_byte(w, (uint8_t)v);
}

static void put_s(wbuf *w, int64_t v) {
    put_u(w, ((uint64_t)v << 1) ^ (uint64_t)(v >> 63));
}

int store_blob_encode(const hp_component *c, uint8_t **out, size_t *len) {
    if (!out || !len) return STORE_EINVAL;
    *out = NULL;
    *len = 0;
    if (!c || (c->ncurves && !c->curves) || (c->nverts && !c->verts) || (c->nfolds && !c->folds))
        return STORE_EINVAL;
    /* canonical layout: vertices and folds in curve order, folds sorted by curve */
    uint64_t vo = 0, fo = 0;
    for (uint32_t i = 0; i < c->ncurves; i++) {
        const hp_curve *k = &c->curves[i];
        if (k->first != vo || k->fold_first != fo) return STORE_EINVAL;
        vo += k->count;
        fo += k->fold_count;
        if (vo > c->nverts || fo > c->nfolds) return STORE_EINVAL;
        for (uint32_t f = k->fold_first; f < k->fold_first + k->fold_count; f++)
            if (c->folds[f].curve != i || c->folds[f].vertex >= k->count ||
                (f > k->fold_first && c->folds[f].vertex < c->folds[f - 1].vertex))
                return STORE_EINVAL;
    }
    if (vo != c->nverts || fo != c->nfolds) return STORE_EINVAL;

    wbuf w = {0};
    put_byte(&w, STORE_BLOB_VERSION);
    put_u(&w, c->flags);
    put_u(&w, c->ncurves);
    put_u(&w, c->nverts);
    put_u(&w, c->nfolds);
    hp_vertex pf = {0, 0, 0};
    for (uint32_t i = 0; i < c->ncurves; i++) {
        const hp_curve *k = &c->curves[i];
        put_u(&w, k->flags);
        put_s(&w, k->above);
        put_s(&w, k->below);
        put_u(&w, k->count);
        hp_vertex prev = pf;
        for (uint32_t j = 0; j < k->count; j++) {
            const hp_vertex *v = &c->verts[k->first + j];
            put_s(&w, (int64_t)v->x - prev.x);
            put_s(&w, (int64_t)v->y - prev.y);
            put_s(&w, (int64_t)v->z - prev.z);
            prev = *v;
            if (j == 0) pf = *v;
        }
    }
    int64_t pc = 0;
    for (uint32_t f = 0; f < c->nfolds; f++) {
        const hp_fold *d = &c->folds[f];
        put_s(&w, (int64_t)d->curve - pc);
        pc = d->curve;
        put_u(&w, d->vertex);
        put_s(&w, d->cover_before);
        put_s(&w, d->cover_after);
    }
    uint32_t crc = store_crc32(0, w.p, w.n);
    for (int b = 0; b < 4; b++) put_byte(&w, (uint8_t)(crc >> (8 * b)));
    if (w.oom) {
        free(w.p);
        return STORE_ENOMEM;
    }
    if (w.n > STORE_BLOB_MAX) {
        free(w.p);
        return STORE_EINVAL;
    }
    *out = w.p;
    *len = w.n;
    return 0;
}

/* ---- reader ---- */

typedef struct rbuf {
    const uint8_t *p;
    size_t n, at;
    int bad;
} rbuf;

static uint64_t get_u(rbuf *r) {
    uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
        if (r->at >= r->n) {
            r->bad = 1;
            return 0;
        }
        uint8_t b = r->p[r->at++];
        if (shift == 63 && (b & 0x7E)) { /* more than 64 bits */
            r->bad = 1;
            return 0;
        }
        v |= (uint64_t)(b & 0x7F) << shift;
        if (!(b & 0x80)) {
            if (b == 0 && shift > 0) r->bad = 1; /* not minimal: one value, one encoding */
            return v;
        }
    }
    r->bad = 1;
    return 0;
}

static int64_t get_s(rbuf *r) {
    uint64_t u = get_u(r);
    return (int64_t)(u >> 1) ^ -(int64_t)(u & 1);
}

/* Reads a signed varint that must lie in [lo, hi]. */
static int64_t get_range(rbuf *r, int64_t lo, int64_t hi) {
    int64_t v = get_s(r);
    if (v < lo || v > hi) {
        r->bad = 1;
        return 0;
    }
    return v;
}

static uint32_t get_u32(rbuf *r) {
    uint64_t v = get_u(r);
    if (v > UINT32_MAX) {
        r->bad = 1;
        return 0;
    }
    return (uint32_t)v;
}

int store_blob_decode(const uint8_t *data, size_t len, const char *name, hp_component **out,
                      char *err, size_t errlen) {
    if (!out) return store_fail(err, errlen, STORE_EINVAL, "blob decode: no output");
    *out = NULL;
    if (!name) name = "";
    if (!data || len < 5)
        return store_fail(err, errlen, STORE_ECORRUPT, "%s: blob truncated", name);
    if (len > STORE_BLOB_MAX)
        return store_fail(err, errlen, STORE_ECORRUPT, "%s: blob of %zu bytes, more than %u", name,
                          len, STORE_BLOB_MAX);
    size_t pl = len - 4;
    uint32_t want = (uint32_t)data[pl] | (uint32_t)data[pl + 1] << 8 |
                    (uint32_t)data[pl + 2] << 16 | (uint32_t)data[pl + 3] << 24;
    if (store_crc32(0, data, pl) != want)
        return store_fail(err, errlen, STORE_ECORRUPT, "%s: blob checksum mismatch", name);
    if (data[0] != STORE_BLOB_VERSION)
        return store_fail(err, errlen, STORE_ECORRUPT, "%s: blob version %u, expected %u", name,
                          data[0], STORE_BLOB_VERSION);
    rbuf r = {data, pl, 1, 0};
    int rc = 0;
    char *blk = NULL;
    uint32_t flags = get_u32(&r), nc = get_u32(&r), nv = get_u32(&r), nf = get_u32(&r);
    /* every curve takes >= 4 bytes, every vertex >= 3, every fold >= 4 */
    if (r.bad || (uint64_t)nc * 4 + (uint64_t)nv * 3 + (uint64_t)nf * 4 > pl - r.at) {
        rc =
            store_fail(err, errlen, STORE_ECORRUPT, "%s: blob header counts exceed its size", name);
        goto cleanup;
    }
    size_t nl = strlen(name) + 1;
    size_t size = sizeof(hp_component) + (size_t)nc * sizeof(hp_curve) +
                  (size_t)nv * sizeof(hp_vertex) + (size_t)nf * sizeof(hp_fold) +
                  (size_t)nv * sizeof(hp_vevent) + nl + 16;
    blk = calloc(1, size);
    if (!blk) {
        rc = store_fail(err, errlen, STORE_ENOMEM, "%s: out of memory", name);
        goto cleanup;
    }
    hp_component *k = (hp_component *)blk;
    hp_curve *curves = (hp_curve *)(k + 1);
    hp_vertex *verts = (hp_vertex *)(curves + nc);
    hp_fold *folds = (hp_fold *)(verts + nv);
    hp_vevent *events = (hp_vevent *)(folds + nf);
    char *nm = (char *)(events + nv);
    memcpy(nm, name, nl);
    uint32_t vo = 0;
    int64_t fx = 0, fy = 0, fz = 0;
    for (uint32_t i = 0; i < nc && !r.bad; i++) {
        hp_curve *c = &curves[i];
        c->flags = get_u32(&r);
        c->above = (int32_t)get_range(&r, INT32_MIN, INT32_MAX);
        c->below = (int32_t)get_range(&r, INT32_MIN, INT32_MAX);
        c->count = get_u32(&r);
        if (r.bad || c->count > nv - vo) {
            rc = store_fail(err, errlen, STORE_ECORRUPT, "%s: curve %u: vertex count out of range",
                            name, i);
            goto cleanup;
        }
        c->first = vo;
        int64_t x = fx, y = fy, z = fz;
        for (uint32_t j = 0; j < c->count && !r.bad; j++) {
            x += get_range(&r, -(INT64_C(1) << 33), INT64_C(1) << 33);
            y += get_range(&r, -(INT64_C(1) << 33), INT64_C(1) << 33);
            z += get_range(&r, -(INT64_C(1) << 33), INT64_C(1) << 33);
            if (x < INT32_MIN || x > INT32_MAX || y < INT32_MIN || y > INT32_MAX || z < INT32_MIN ||
                z > INT32_MAX)
                r.bad = 1;
            verts[vo + j] = (hp_vertex){(int32_t)x, (int32_t)y, (int32_t)z};
            if (j == 0) fx = x, fy = y, fz = z;
        }
        if (r.bad) {
            rc = store_fail(err, errlen, STORE_ECORRUPT, "%s: curve %u: vertices corrupt", name, i);
            goto cleanup;
        }
        vo += c->count;
    }
    if (r.bad || vo != nv) {
        rc = store_fail(err, errlen, STORE_ECORRUPT, "%s: curves hold %u vertices, header says %u",
                        name, vo, nv);
        goto cleanup;
    }
    int64_t pc = 0;
    for (uint32_t f = 0; f < nf; f++) {
        hp_fold *d = &folds[f];
        int64_t cv = pc + get_range(&r, -(int64_t)nc, (int64_t)nc);
        if (r.bad || cv < pc || cv >= nc) {
            rc = store_fail(err, errlen, STORE_ECORRUPT, "%s: fold %u: curve out of order or range",
                            name, f);
            goto cleanup;
        }
        d->curve = (uint32_t)cv;
        pc = cv;
        d->vertex = get_u32(&r);
        d->cover_before = (int8_t)get_range(&r, INT8_MIN, INT8_MAX);
        d->cover_after = (int8_t)get_range(&r, INT8_MIN, INT8_MAX);
        if (r.bad || d->vertex >= curves[cv].count ||
            (f > 0 && folds[f - 1].curve == d->curve && folds[f - 1].vertex > d->vertex)) {
            rc = store_fail(err, errlen, STORE_ECORRUPT, "%s: fold %u corrupt", name, f);
            goto cleanup;
        }
        if (curves[cv].fold_count == 0) curves[cv].fold_first = f;
        curves[cv].fold_count++;
    }
    /* curves without folds: fold_first is where their folds would start */
    uint32_t fo = 0;
    for (uint32_t i = 0; i < nc; i++) {
        if (curves[i].fold_count == 0) curves[i].fold_first = fo;
        fo += curves[i].fold_count;
    }
    if (r.at != r.n) {
        rc = store_fail(err, errlen, STORE_ECORRUPT, "%s: %zu trailing bytes in blob", name,
                        r.n - r.at);
        goto cleanup;
    }
    k->name = nm;
    k->curves = curves;
    k->verts = verts;
    k->folds = folds;
    k->ncurves = nc;
    k->nverts = nv;
    k->nfolds = nf;
    k->flags = flags;
    hp_component_bbox(k);
    if (hp_component_events(k, events)) {
        rc = store_fail(err, errlen, STORE_ENOMEM, "%s: out of memory", name);
        goto cleanup;
    }
    k->events = events;
    k->nevents = (uint32_t)hp_component_nevents(k);
    *out = k;
    blk = NULL;
cleanup:
    free(blk);
    return rc;
}

int store_blob_decode_checked(const uint8_t *data, size_t len, const char *name, uint32_t nsurfaces,
                              hp_component **out, char *err, size_t errlen) {
    int rc = store_blob_decode(data, len, name, out, err, errlen);
    if (rc) return rc;
    /* the checksum only proves the bytes are the ones written: what they say must still be a
     * component the pipeline can take without its validator */
    hp_component plain = **out; /* its event list was made from these very curves */
    plain.events = NULL;
    plain.nevents = 0;
    const hp_component *one[1] = {&plain};
    hp_scene sc = {one, 1, nsurfaces, NULL, NULL};
    char em[256];
    if (hp_validate(&sc, em, sizeof em) == 0) return 0;
    hp_component_free(*out);
    *out = NULL;
    return store_fail(err, errlen, STORE_ECORRUPT, "%s: blob holds an invalid component: %s",
                      name ? name : "", em);
}

int store_component_equal(const hp_component *a, const hp_component *b) {
    if (!a || !b) return a == b;
    if (a->ncurves != b->ncurves || a->nverts != b->nverts || a->nfolds != b->nfolds ||
        a->flags != b->flags || memcmp(a->bbox, b->bbox, sizeof a->bbox))
        return 0;
    for (uint32_t i = 0; i < a->ncurves; i++) {
        const hp_curve *p = &a->curves[i], *q = &b->curves[i];
        if (p->first != q->first || p->count != q->count || p->above != q->above ||
            p->below != q->below || p->flags != q->flags || p->fold_first != q->fold_first ||
            p->fold_count != q->fold_count)
            return 0;
    }
    for (uint32_t i = 0; i < a->nverts; i++)
        if (a->verts[i].x != b->verts[i].x || a->verts[i].y != b->verts[i].y ||
            a->verts[i].z != b->verts[i].z)
            return 0;
    for (uint32_t i = 0; i < a->nfolds; i++) {
        const hp_fold *p = &a->folds[i], *q = &b->folds[i];
        if (p->curve != q->curve || p->vertex != q->vertex || p->cover_before != q->cover_before ||
            p->cover_after != q->cover_after)
            return 0;
    }
    return 1;
}
