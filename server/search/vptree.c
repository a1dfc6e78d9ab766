/*
 * vptree.c - building, loading and searching the structure-only vantage-point tree
 * (hp_vptree.h).
 */
#include <pthread.h>
#include <sys/mman.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "blob.h"
#include "hp_vptree.h"

#define MAGIC 0x54565048u /* "HPVT" */
#define VERSION 1
#define HEADER_WORDS 8

static int fail(char *err, size_t errlen, int code, const char *msg, uint64_t a) {
    if (err && errlen) snprintf(err, errlen, msg, (unsigned long long)a);
    return code;
}

static double seconds(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

static uint64_t splitmix(uint64_t *s) {
    uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

/* Internal nodes of a subtree of n ids (splits depend on n alone). Memoised by size: a level of
 * the tree has at most two distinct sizes. */
typedef struct size_memo {
    uint32_t size[128], count[128];
    int n;
} size_memo;

static uint32_t internal_count(size_memo *m, uint32_t n) {
    if (n <= HP_VPTREE_LEAF) return 0;
    for (int i = 0; i < m->n; i++)
        if (m->size[i] == n) return m->count[i];
    uint32_t in = (n - 1) / 2;
    uint32_t c = 1 + internal_count(m, in) + internal_count(m, n - 1 - in);
    if (m->n < 128) m->size[m->n] = n, m->count[m->n++] = c;
    return c;
}

/* The same count from a memo filled beforehand (read-only, so searches may share it). */
static uint32_t internal_lookup(const size_memo *m, uint32_t n) {
    if (n <= HP_VPTREE_LEAF) return 0;
    for (int i = 0; i < m->n; i++)
        if (m->size[i] == n) return m->count[i];
    uint32_t in = (n - 1) / 2;
    return 1 + internal_lookup(m, in) + internal_lookup(m, n - 1 - in);
}

/* ---- build ---- */

typedef struct render_job {
    const hp_complib *lib;
    const uint32_t *ids;
    hp_feature *feats;
    uint64_t n;
    atomic_uint_fast64_t next, done;
    atomic_int failed;
    int code;      /* the first failure's code, under mu */
    char err[256]; /* and its message */
    pthread_mutex_t mu;
} render_job;

/* Records the first failure of any worker. */
static void job_fail(render_job *j, int code, const char *msg) {
    pthread_mutex_lock(&j->mu);
    if (!atomic_exchange(&j->failed, 1)) {
        j->code = code < 0 ? code : STORE_EINVAL;
        snprintf(j->err, sizeof j->err, "%s", msg);
    }
    pthread_mutex_unlock(&j->mu);
}

static void *render_worker(void *arg) {
    render_job *j = arg;
    hp_renderer *r = hp_renderer_new();
    char err[256];
    if (!r) {
        job_fail(j, STORE_ENOMEM, "index: out of memory");
        return NULL;
    }
    for (;;) {
        uint64_t lo = atomic_fetch_add(&j->next, 256);
        if (lo >= j->n || atomic_load(&j->failed)) break;
        uint64_t hi = lo + 256 < j->n ? lo + 256 : j->n;
        for (uint64_t i = lo; i < hi; i++) {
            int rc = hp_complib_feature(j->lib, r, j->ids[i], &j->feats[i], NULL, err, sizeof err);
            if (rc) {
                job_fail(j, rc, err);
                break;
            }
        }
        atomic_fetch_add(&j->done, hi - lo);
    }
    hp_renderer_free(r);
    return NULL;
}

static int render_all(const hp_complib *lib, const uint32_t *ids, hp_feature *feats, uint64_t n,
                      const hp_vptree_build_opts *o, char *err, size_t errlen) {
    render_job j = {.lib = lib, .ids = ids, .feats = feats, .n = n};
    atomic_init(&j.next, 0);
    atomic_init(&j.done, 0);
    atomic_init(&j.failed, 0);
    pthread_mutex_init(&j.mu, NULL);
    int nt = o->threads > 0 ? o->threads : 1, started = 0;
    if (nt > 64) nt = 64;
    pthread_t th[64];
    for (int i = 0; i < nt; i++)
        if (pthread_create(&th[i], NULL, render_worker, &j) == 0) started++;
    if (!started) render_worker(&j);
    while (o->progress && started) {
        uint64_t d = atomic_load(&j.done);
        o->progress(o->progress_ctx, d, n);
        if (d >= n || atomic_load(&j.failed)) break;
        struct timespec ts = {0, 200 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    for (int i = 0; i < started; i++) pthread_join(th[i], NULL);
    pthread_mutex_destroy(&j.mu);
    if (!atomic_load(&j.failed)) return 0;
    if (err && errlen) snprintf(err, errlen, "%s", j.err); /* a message, not a format */
    return j.code;
}

/* The build's features, gigabytes written once each: on 2 MB pages where the system grants
 * them (madvise mode), so that filling them takes a page fault per 4,096 poses, not per 8. From
 * 1 MB up (the tests' trees too), by mmap where MADV_HUGEPAGE exists, else malloc; NULL when out
 * of memory. big_free takes what big_alloc gave, with its size. */
#define BIG_BYTES (1u << 20)
static void *big_alloc(size_t bytes) {
#if defined(MADV_HUGEPAGE) && defined(MAP_ANONYMOUS)
    if (bytes >= BIG_BYTES) {
        void *p = mmap(NULL, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (p == MAP_FAILED) return NULL;
        madvise(p, bytes, MADV_HUGEPAGE); /* advice only: refused, the pages stay small */
        return p;
    }
#endif
    return malloc(bytes);
}

static void big_free(void *p, size_t bytes) {
    if (!p) return;
#if defined(MADV_HUGEPAGE) && defined(MAP_ANONYMOUS)
    if (bytes >= BIG_BYTES) {
        munmap(p, bytes);
        return;
    }
#endif
    free(p);
}

typedef struct builder {
    const hp_feature *feats;
    uint32_t *pos;    /* tree order: indices into feats/ids */
    uint64_t *key;    /* scratch: distance << 32 | pos, the node's range of it */
    uint16_t *bounds; /* 4 per internal node, pre-order */
    size_memo memo;   /* filled before the build: read-only while threads run */
    uint64_t seed;
} builder;

/* Picks the vantage point among a few candidates: the one whose distances to a sample spread
 * widest (Yianilos), then swaps it to the front. The generator is seeded by the node itself,
 * so the tree is the same however the subtrees are shared among threads. */
static void choose_vantage(builder *b, uint32_t lo, uint32_t n) {
    uint64_t rng = b->seed ^ ((uint64_t)lo << 32 | n);
    uint32_t best = lo;
    double best_var = -1;
    for (int c = 0; c < 5; c++) {
        uint32_t cand = lo + (uint32_t)(splitmix(&rng) % n);
        double s = 0, s2 = 0;
        for (int k = 0; k < 24; k++) {
            uint32_t o = lo + (uint32_t)(splitmix(&rng) % n);
            double d = hp_feature_distance(&b->feats[b->pos[cand]], &b->feats[b->pos[o]]);
            s += d, s2 += d * d;
        }
        double var = s2 / 24 - (s / 24) * (s / 24);
        if (var > best_var) best_var = var, best = cand;
    }
    uint32_t t = b->pos[lo];
    b->pos[lo] = b->pos[best];
    b->pos[best] = t;
}

/* Moves the k-th smallest of a[0..n) to a[k], smaller ones before it, larger after
 * (quickselect, median-of-three pivots; keys are distinct). */
static void select_kth(uint64_t *a, size_t n, size_t k) {
    size_t lo = 0, hi = n - 1;
    while (hi > lo) {
        size_t mid = lo + (hi - lo) / 2;
        uint64_t x = a[lo], y = a[mid], z = a[hi];
        uint64_t pivot = x < y ? (y < z ? y : x < z ? z : x) : (x < z ? x : y < z ? z : y);
        size_t i = lo, j = hi;
        while (i <= j) {
            while (a[i] < pivot) i++;
            while (a[j] > pivot) j--;
            if (i <= j) {
                uint64_t t = a[i];
                a[i] = a[j], a[j] = t;
                i++;
                if (j == 0) break;
                j--;
            }
        }
        if (k <= j)
            hi = j;
        else if (k >= i)
            lo = i;
        else
            return;
    }
}

typedef struct subtree {
    builder *b;
    uint32_t lo, n, idx;
    int depth;
} subtree;

static void *build_node(void *arg);

/* The features are read in tree order, which is scattered over gigabytes: fetching a few
 * poses ahead keeps many misses in flight instead of waiting on each in turn. */
#define PREFETCH_AHEAD 8
static inline void prefetch_feature(const hp_feature *f) {
    for (size_t o = 0; o < sizeof *f; o += 64) __builtin_prefetch((const char *)f + o);
}

static void build_range(builder *b, uint32_t lo, uint32_t n, uint32_t idx, int depth) {
    subtree t = {b, lo, n, idx, depth};
    build_node(&t);
}

static void *build_node(void *arg) {
    subtree *t = arg;
    builder *b = t->b;
    uint32_t lo = t->lo, n = t->n, idx = t->idx;
    if (n <= HP_VPTREE_LEAF) return NULL;
    uint32_t m = (n - 1) / 2;
    choose_vantage(b, lo, n);
    const hp_feature *v = &b->feats[b->pos[lo]];
    uint64_t *key = b->key + lo; /* subtrees use disjoint ranges of the scratch */
    for (uint32_t i = 1; i < n; i++) {
        if (i + PREFETCH_AHEAD < n) prefetch_feature(&b->feats[b->pos[lo + i + PREFETCH_AHEAD]]);
        key[i - 1] =
            (uint64_t)hp_feature_distance(v, &b->feats[b->pos[lo + i]]) << 32 | b->pos[lo + i];
    }
    select_kth(key, n - 1, m);
    uint64_t in_min = UINT64_MAX, in_max = 0, out_max = 0;
    for (uint32_t i = 0; i < m; i++) {
        if (key[i] < in_min) in_min = key[i];
        if (key[i] > in_max) in_max = key[i];
    }
    for (uint32_t i = m; i < n - 1; i++)
        if (key[i] > out_max) out_max = key[i];
    for (uint32_t i = 1; i < n; i++) b->pos[lo + i] = (uint32_t)key[i - 1];
    uint16_t *bd = b->bounds + 4 * (size_t)idx;
    bd[0] = (uint16_t)(in_min >> 32), bd[1] = (uint16_t)(in_max >> 32);
    bd[2] = (uint16_t)(key[m] >> 32), bd[3] = (uint16_t)(out_max >> 32);
    uint32_t out_idx = idx + 1 + internal_lookup(&b->memo, m);
    /* the top splits run their outside child on a thread of its own */
    pthread_t th;
    subtree out = {b, lo + 1 + m, n - 1 - m, out_idx, t->depth + 1};
    int threaded = t->depth < 1 && n > 4096 && pthread_create(&th, NULL, build_node, &out) == 0;
    build_range(b, lo + 1, m, idx + 1, t->depth + 1);
    if (threaded)
        pthread_join(th, NULL);
    else
        build_node(&out);
    return NULL;
}

static void put32(uint8_t *p, uint32_t v) {
    p[0] = (uint8_t)v, p[1] = (uint8_t)(v >> 8), p[2] = (uint8_t)(v >> 16),
    p[3] = (uint8_t)(v >> 24);
}

static uint32_t get32(const uint8_t *p) {
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static uint8_t *serialise(const uint32_t *ids, const uint32_t *pos, uint32_t n,
                          const uint16_t *bounds, uint32_t ninternal, int nviews, uint32_t stride,
                          size_t *len) {
    size_t sz = 4 * HEADER_WORDS + 4 * (size_t)n + 8 * (size_t)ninternal + 4;
    uint8_t *blob = malloc(sz), *p = blob;
    if (!blob) return NULL;
    uint32_t h[HEADER_WORDS] = {MAGIC,           VERSION,          n,     HP_VPTREE_LEAF, ninternal,
                                HP_FEATURE_SIDE, (uint32_t)nviews, stride};
    for (int i = 0; i < HEADER_WORDS; i++, p += 4) put32(p, h[i]);
    for (uint32_t i = 0; i < n; i++, p += 4) put32(p, ids[pos[i]]);
    for (size_t i = 0; i < 4 * (size_t)ninternal; i++, p += 2)
        p[0] = (uint8_t)bounds[i], p[1] = (uint8_t)(bounds[i] >> 8);
    put32(p, store_crc32(0, blob, sz - 4));
    *len = sz;
    return blob;
}

int hp_vptree_build(const hp_complib *lib, const hp_poseset *ps, const hp_vptree_build_opts *o,
                    uint8_t **blob, size_t *len, hp_vptree_build_stats *stats, char *err,
                    size_t errlen) {
    hp_vptree_build_opts def = {0};
    if (!o) o = &def;
    int nviews = o->nviews > 0 ? o->nviews : hp_complib_nviews(lib);
    uint32_t stride = o->stride > 1 ? o->stride : 1;
    if (!lib || !ps || !blob || !len || nviews > hp_complib_nviews(lib) || !ps->ncodes)
        return fail(err, errlen, STORE_EINVAL, "index: bad arguments", 0);
    uint64_t n64 = (uint64_t)nviews * ((ps->ncodes + stride - 1) / stride);
    if (n64 < 1 || n64 > 0x7fffffff)
        return fail(err, errlen, STORE_EINVAL, "index: %llu poses", n64);
    uint32_t n = (uint32_t)n64;
    int rc = 0;
    size_memo memo = {0};
    uint32_t ninternal = internal_count(&memo, n);
    uint32_t *ids = malloc((size_t)n * sizeof *ids);
    hp_feature *feats = big_alloc((size_t)n * sizeof *feats);
    builder b = {.feats = feats, .seed = o->seed ^ 0x6870767074726565ull, .memo = memo};
    b.pos = malloc((size_t)n * sizeof *b.pos);
    b.key = malloc((size_t)n * sizeof *b.key);
    b.bounds = malloc(4 * (size_t)(ninternal ? ninternal : 1) * sizeof *b.bounds);
    if (!ids || !feats || !b.pos || !b.key || !b.bounds) {
        rc = fail(err, errlen, STORE_ENOMEM, "index: out of memory for %llu poses", n);
        goto done;
    }
    uint32_t k = 0;
    for (int v = 0; v < nviews; v++)
        for (uint32_t j = 0; j < ps->ncodes; j += stride) ids[k++] = hp_pose_id(v, ps->codes[j]);
    double t0 = seconds();
    if ((rc = render_all(lib, ids, feats, n, o, err, errlen))) goto done;
    double t1 = seconds();
    for (uint32_t i = 0; i < n; i++) b.pos[i] = i;
    build_range(&b, 0, n, 0, 0);
    *blob = serialise(ids, b.pos, n, b.bounds, ninternal, nviews, stride, len);
    if (!*blob) rc = fail(err, errlen, STORE_ENOMEM, "index: out of memory", 0);
    if (stats) {
        stats->nposes = n, stats->ninternal = ninternal, stats->blob_bytes = *blob ? *len : 0;
        stats->render_seconds = t1 - t0, stats->tree_seconds = seconds() - t1;
    }
done:
    free(ids);
    big_free(feats, (size_t)n * sizeof *feats);
    free(b.pos);
    free(b.key);
    free(b.bounds);
    return rc;
}

/* ---- the loaded tree ---- */

typedef struct cache_slot {
    uint32_t lo; /* tree position of the vantage point + 1; 0 = empty */
    uint32_t feat;
} cache_slot;

struct hp_vptree {
    const hp_complib *lib;
    uint32_t n, ninternal;
    uint32_t *ids;
    uint16_t *bounds;
    size_memo memo;
    cache_slot *slots;
    uint32_t nslots; /* power of two */
    hp_feature *feats;
    hp_feature_frame *frames;
    size_t ncached;
};

static uint32_t slot_of(uint32_t lo, uint32_t mask) {
    return (lo * 2654435761u) & mask;
}

static const cache_slot *cache_find(const hp_vptree *t, uint32_t lo) {
    if (!t->nslots) return NULL;
    for (uint32_t s = slot_of(lo, t->nslots - 1);; s = (s + 1) & (t->nslots - 1)) {
        if (!t->slots[s].lo) return NULL;
        if (t->slots[s].lo == lo + 1) return &t->slots[s];
    }
}

/* Renders the vantage features of the top `want` internal nodes, breadth first. */
static int fill_cache(hp_vptree *t, size_t want, char *err, size_t errlen) {
    if (!want || !t->ninternal) return 0;
    if (want > t->ninternal) want = t->ninternal;
    uint32_t ns = 1;
    while (ns < 2 * want) ns <<= 1;
    uint32_t(*queue)[2] = malloc(want * sizeof *queue); /* lo, n */
    t->slots = calloc(ns, sizeof *t->slots);
    t->feats = malloc(want * sizeof *t->feats);
    t->frames = malloc(want * sizeof *t->frames);
    hp_renderer *r = hp_renderer_new();
    int rc = 0;
    if (!queue || !t->slots || !t->feats || !t->frames || !r) {
        rc = fail(err, errlen, STORE_ENOMEM, "index: out of memory for the cache", 0);
        goto done;
    }
    t->nslots = ns;
    size_t head = 0, tail = 0;
    queue[tail][0] = 0, queue[tail][1] = t->n, tail++;
    while (head < tail && t->ncached < want) {
        uint32_t lo = queue[head][0], n = queue[head][1];
        head++;
        size_t f = t->ncached;
        rc = hp_complib_feature(t->lib, r, t->ids[lo], &t->feats[f], &t->frames[f], err, errlen);
        if (rc && rc != STORE_ECORRUPT) goto done;
        if (!rc) { /* a damaged pose stays uncached; its searches skip it */
            uint32_t s = slot_of(lo, ns - 1);
            while (t->slots[s].lo) s = (s + 1) & (ns - 1);
            t->slots[s].lo = lo + 1, t->slots[s].feat = (uint32_t)f;
            t->ncached++;
        }
        rc = 0;
        uint32_t m = (n - 1) / 2;
        if (m > HP_VPTREE_LEAF && tail < want) queue[tail][0] = lo + 1, queue[tail++][1] = m;
        if (n - 1 - m > HP_VPTREE_LEAF && tail < want)
            queue[tail][0] = lo + 1 + m, queue[tail++][1] = n - 1 - m;
    }
done:
    free(queue);
    hp_renderer_free(r);
    return rc;
}

int hp_vptree_load(const uint8_t *blob, size_t len, const hp_complib *lib, const hp_poseset *ps,
                   size_t cache_entries, hp_vptree **out, char *err, size_t errlen) {
    *out = NULL;
    if (!blob || !lib || !ps || len < 4 * HEADER_WORDS + 4)
        return fail(err, errlen, STORE_ECORRUPT, "index: truncated (%llu bytes)", len);
    uint32_t h[HEADER_WORDS];
    for (int i = 0; i < HEADER_WORDS; i++) h[i] = get32(blob + 4 * i);
    if (h[0] != MAGIC || h[1] != VERSION)
        return fail(err, errlen, STORE_EFORMAT, "index: not a vantage-point tree of version %llu",
                    VERSION);
    if (h[3] != HP_VPTREE_LEAF || h[5] != HP_FEATURE_SIDE)
        return fail(err, errlen, STORE_EFORMAT,
                    "index: built for another feature or leaf size; rebuild with `handpose build`",
                    0);
    uint32_t n = h[2];
    size_memo memo = {0};
    if (n < 1 || h[4] != internal_count(&memo, n) ||
        len != 4 * HEADER_WORDS + 4 * (size_t)n + 8 * (size_t)h[4] + 4)
        return fail(err, errlen, STORE_ECORRUPT, "index: inconsistent sizes (%llu bytes)", len);
    if (store_crc32(0, blob, len - 4) != get32(blob + len - 4))
        return fail(err, errlen, STORE_ECORRUPT, "index: checksum mismatch", 0);
    hp_vptree *t = calloc(1, sizeof *t);
    if (!t) return fail(err, errlen, STORE_ENOMEM, "index: out of memory", 0);
    t->lib = lib, t->n = n, t->ninternal = h[4], t->memo = memo;
    t->ids = malloc((size_t)n * sizeof *t->ids);
    t->bounds = malloc(4 * (size_t)(t->ninternal ? t->ninternal : 1) * sizeof *t->bounds);
    int rc = 0;
    if (!t->ids || !t->bounds) {
        rc = fail(err, errlen, STORE_ENOMEM, "index: out of memory", 0);
        goto done;
    }
    const uint8_t *p = blob + 4 * HEADER_WORDS;
    for (uint32_t i = 0; i < n; i++, p += 4) {
        uint32_t id = get32(p), code = id % HP_POSE_NCODES;
        if (id / HP_POSE_NCODES >= (uint32_t)hp_complib_nviews(lib) || !ps->valid[code]) {
            rc = fail(err, errlen, STORE_ECORRUPT,
                      "index: pose id %llu is not a loaded, valid pose", id);
            goto done;
        }
        t->ids[i] = id;
    }
    for (size_t i = 0; i < 4 * (size_t)t->ninternal; i++, p += 2)
        t->bounds[i] = (uint16_t)(p[0] | p[1] << 8);
    rc = fill_cache(t, cache_entries, err, errlen);
done:
    if (rc)
        hp_vptree_free(t);
    else
        *out = t;
    return rc;
}

void hp_vptree_free(hp_vptree *t) {
    if (!t) return;
    free(t->ids);
    free(t->bounds);
    free(t->slots);
    free(t->feats);
    free(t->frames);
    free(t);
}

uint32_t hp_vptree_size(const hp_vptree *t) {
    return t ? t->n : 0;
}
size_t hp_vptree_cached(const hp_vptree *t) {
    return t ? t->ncached : 0;
}
uint32_t hp_vptree_id(const hp_vptree *t, uint32_t i) {
    return t && i < t->n ? t->ids[i] : 0;
}

/* ---- search ---- */

typedef struct qnode {
    uint32_t bound, lo, n, idx;
} qnode;

typedef struct search {
    const hp_vptree *t;
    hp_renderer *r;
    const hp_feature *q;
    uint32_t budget;
    hp_search_stats st;
    hp_topk best;
    qnode *heap;
    size_t nheap, cap;
    char *err;
    size_t errlen;
} search;

static uint32_t tau(const search *s) {
    return hp_topk_tau(&s->best);
}

static int push(search *s, qnode q) {
    if (s->nheap == s->cap) {
        size_t nc = s->cap ? 2 * s->cap : 256;
        qnode *nh = realloc(s->heap, nc * sizeof *nh);
        if (!nh) return -1;
        s->heap = nh, s->cap = nc;
    }
    size_t i = s->nheap++;
    s->heap[i] = q;
    while (i > 0 && s->heap[(i - 1) / 2].bound > s->heap[i].bound) {
        qnode t = s->heap[i];
        s->heap[i] = s->heap[(i - 1) / 2], s->heap[(i - 1) / 2] = t, i = (i - 1) / 2;
    }
    return 0;
}

static qnode pop(search *s) {
    qnode top = s->heap[0];
    s->heap[0] = s->heap[--s->nheap];
    size_t i = 0;
    for (;;) {
        size_t l = 2 * i + 1, r = l + 1, w = i;
        if (l < s->nheap && s->heap[l].bound < s->heap[w].bound) w = l;
        if (r < s->nheap && s->heap[r].bound < s->heap[w].bound) w = r;
        if (w == i) break;
        qnode t = s->heap[i];
        s->heap[i] = s->heap[w], s->heap[w] = t, i = w;
    }
    return top;
}

/* Distance from the query to the pose at tree position pos: 1 = budget spent, <0 = error. */
static int measure(search *s, uint32_t pos, hp_match *m) {
    const cache_slot *c = cache_find(s->t, pos);
    m->id = s->t->ids[pos];
    if (c) {
        m->distance = hp_feature_distance(s->q, &s->t->feats[c->feat]);
        m->frame = s->t->frames[c->feat];
        s->st.cache_hits++;
        return 0;
    }
    if (s->budget && s->st.renders >= s->budget) return 1;
    hp_feature f;
    int rc = hp_complib_feature(s->t->lib, s->r, m->id, &f, &m->frame, s->err, s->errlen);
    s->st.renders++;
    if (rc == STORE_ECORRUPT) {
        s->st.skipped++;
        return 2;
    }
    if (rc) return rc;
    m->distance = hp_feature_distance(s->q, &f);
    return 0;
}

static uint32_t max3(int64_t a, int64_t b, int64_t c) {
    int64_t m = a > b ? a : b;
    m = m > c ? m : c;
    return m > 0 ? (uint32_t)m : 0;
}

/* Visits one node; 1 = budget spent. */
static int visit(search *s, qnode q) {
    hp_match m;
    int rc;
    s->st.nodes++;
    if (q.n <= HP_VPTREE_LEAF) {
        for (uint32_t i = 0; i < q.n; i++) {
            if ((rc = measure(s, q.lo + i, &m)) == 2) continue; /* damaged: not a candidate */
            if (rc) return rc;
            hp_topk_offer(&s->best, &m);
        }
        return 0;
    }
    const uint16_t *bd = s->t->bounds + 4 * (size_t)q.idx;
    uint32_t in = (q.n - 1) / 2;
    uint32_t out_idx = q.idx + 1 + internal_lookup(&s->t->memo, in);
    if ((rc = measure(s, q.lo, &m)) == 2) { /* no distance to prune with: keep both sides */
        if (push(s, (qnode){q.bound, q.lo + 1, in, q.idx + 1}) ||
            push(s, (qnode){q.bound, q.lo + 1 + in, q.n - 1 - in, out_idx}))
            return STORE_ENOMEM;
        return 0;
    }
    if (rc) return rc;
    hp_topk_offer(&s->best, &m);
    uint32_t d = m.distance;
    qnode a = {max3(q.bound, (int64_t)d - bd[1], (int64_t)bd[0] - d), q.lo + 1, in, q.idx + 1};
    qnode b = {max3(q.bound, (int64_t)d - bd[3], (int64_t)bd[2] - d), q.lo + 1 + in, q.n - 1 - in,
               q.idx + 1 + internal_lookup(&s->t->memo, in)};
    /* a side whose bound equals tau may still hold a pose at tau with a smaller id, which the
     * top k prefers: only sides beyond tau are left out, so ties resolve as in brute force */
    if (a.bound <= tau(s) && push(s, a)) return STORE_ENOMEM;
    if (b.bound <= tau(s) && push(s, b)) return STORE_ENOMEM;
    return 0;
}

int hp_vptree_search(const hp_vptree *t, hp_renderer *r, const hp_feature *q, int k,
                     uint32_t budget, hp_match *out, int *nout, hp_search_stats *stats, char *err,
                     size_t errlen) {
    if (!t || !r || !q || !out || !nout || k < 1 || k > HP_TOPK_MAX)
        return fail(err, errlen, STORE_EINVAL, "search: bad arguments (k <= %llu)", HP_TOPK_MAX);
    search s = {.t = t, .r = r, .q = q, .budget = budget, .err = err, .errlen = errlen};
    hp_topk_init(&s.best, k);
    int rc = push(&s, (qnode){0, 0, t->n, 0}) ? STORE_ENOMEM : 0;
    s.st.exact = 1;
    while (!rc && s.nheap) {
        qnode top = pop(&s);
        if (top.bound > tau(&s)) break; /* nothing left can be nearer, nor tie */
        rc = visit(&s, top);
    }
    if (rc == 1) s.st.exact = 0, rc = 0;
    free(s.heap);
    if (rc) return rc < 0 ? rc : STORE_EINVAL;
    *nout = hp_topk_sorted(&s.best, out);
    if (stats) *stats = s.st;
    return 0;
}

int hp_vptree_brute(const hp_vptree *t, hp_renderer *r, const hp_feature *q, int k, hp_match *out,
                    int *nout, char *err, size_t errlen) {
    if (!t || !r || !q || !out || !nout || k < 1 || k > HP_TOPK_MAX)
        return fail(err, errlen, STORE_EINVAL, "search: bad arguments (k <= %llu)", HP_TOPK_MAX);
    search s = {.t = t, .r = r, .q = q, .err = err, .errlen = errlen};
    hp_topk_init(&s.best, k);
    for (uint32_t i = 0; i < t->n; i++) {
        hp_match m;
        hp_feature f;
        m.id = t->ids[i];
        int rc = hp_complib_feature(t->lib, r, m.id, &f, &m.frame, err, errlen);
        if (rc == STORE_ECORRUPT) continue;
        if (rc) return rc;
        m.distance = hp_feature_distance(q, &f);
        hp_topk_offer(&s.best, &m);
    }
    *nout = hp_topk_sorted(&s.best, out);
    return 0;
}
