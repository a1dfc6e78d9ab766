/* store_pool.c - per-view preprocessing on worker threads, consumed in view order (store_pool.h).
 */
#include "store_pool.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "blob.h"
#include "store_fail.h"

typedef struct slot {
    int done, rc;
    store_pool_entry *e;
    int n;
    char err[512];
} slot;

typedef struct pool {
    const hp_hand_meshes *hm;
    const hp_view *views;
    int nviews, window, nentries;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int next, consumed, stop;
    slot *slots;
} pool;

static void slot_clear(slot *s) {
    for (int i = 0; s->e && i < s->n; i++) {
        free(s->e[i].blob);
        free(s->e[i].missing);
    }
    free(s->e);
    s->e = NULL;
    s->n = 0;
}

/* One view's entries (hp_entry_view_build), encoded. */
static void build_view(const pool *pl, int v, slot *out) {
    hp_entry_view ev;
    out->e = calloc((size_t)pl->nentries, sizeof *out->e);
    if (!out->e || hp_entry_view_build(pl->hm, pl->views[v].rot, &ev, out->err, sizeof out->err)) {
        out->rc = store_fail(out->err, sizeof out->err, STORE_ENOMEM, "build: out of memory");
        return;
    }
    for (int p = 0; p < HP_NPARTS && !out->rc; p++)
        for (int s = 0; s < hp_hand_nsettings(p) && !out->rc; s++) {
            store_pool_entry *en = &out->e[out->n++];
            en->part = p;
            en->setting = s;
            const hp_component *c = ev.entry[p][s];
            if (!c) {
                en->missing = ev.missing[p][s];
                ev.missing[p][s] = NULL;
                continue;
            }
            int e = store_blob_encode(c, &en->blob, &en->len);
            if (e)
                out->rc = store_fail(
                    out->err, sizeof out->err, e,
                    "build: view %d %s setting %d: cannot encode (%s)", v, hp_hand_part_name(p), s,
                    e == STORE_ENOMEM ? "out of memory" : "non-canonical component");
            else {
                en->ncurves = c->ncurves;
                en->nverts = c->nverts;
                en->nfolds = c->nfolds;
            }
        }
    hp_entry_view_free(&ev);
}

static void *worker(void *arg) {
    pool *pl = arg;
    for (;;) {
        pthread_mutex_lock(&pl->mu);
        while (!pl->stop && pl->next < pl->nviews && pl->next >= pl->consumed + pl->window)
            pthread_cond_wait(&pl->cv, &pl->mu);
        if (pl->stop || pl->next >= pl->nviews) {
            pthread_mutex_unlock(&pl->mu);
            return NULL;
        }
        int v = pl->next++;
        pthread_mutex_unlock(&pl->mu);
        slot *s = &pl->slots[v % pl->window];
        build_view(pl, v, s);
        pthread_mutex_lock(&pl->mu);
        s->done = 1;
        pthread_cond_broadcast(&pl->cv);
        pthread_mutex_unlock(&pl->mu);
    }
}

int store_pool_run(const hp_hand_meshes *hm, const hp_view *views, int nviews, int jobs,
                   store_pool_sink sink, void *ctx, char *err, size_t errlen) {
    if (jobs < 1) jobs = 1;
    if (jobs > nviews) jobs = nviews;
    pool pl = {.hm = hm, .views = views, .nviews = nviews, .window = 2 * jobs};
    for (int p = 0; p < HP_NPARTS; p++) pl.nentries += hp_hand_nsettings(p);
    pthread_t *th = calloc((size_t)jobs, sizeof *th);
    pl.slots = calloc((size_t)pl.window, sizeof *pl.slots);
    if (!th || !pl.slots) {
        free(th);
        free(pl.slots);
        return store_fail(err, errlen, STORE_ENOMEM, "build: out of memory");
    }
    pthread_mutex_init(&pl.mu, NULL);
    pthread_cond_init(&pl.cv, NULL);
    int started = 0, rc = 0;
    while (started < jobs && !pthread_create(&th[started], NULL, worker, &pl)) started++;
    if (!started) rc = store_fail(err, errlen, STORE_ENOMEM, "build: cannot start a thread");
    for (int v = 0; v < nviews && !rc; v++) {
        slot *s = &pl.slots[v % pl.window];
        pthread_mutex_lock(&pl.mu);
        while (!s->done) pthread_cond_wait(&pl.cv, &pl.mu);
        pthread_mutex_unlock(&pl.mu);
        if (s->rc)
            rc = store_fail(err, errlen, s->rc, "%s", s->err);
        else
            rc = sink(ctx, v, s->e, s->n, err, errlen);
        slot_clear(s);
        s->done = s->rc = 0;
        pthread_mutex_lock(&pl.mu);
        pl.consumed = v + 1;
        if (rc) pl.stop = 1;
        pthread_cond_broadcast(&pl.cv);
        pthread_mutex_unlock(&pl.mu);
    }
    for (int i = 0; i < started; i++) pthread_join(th[i], NULL);
    for (int i = 0; i < pl.window; i++) slot_clear(&pl.slots[i]); /* views built past a failure */
    pthread_cond_destroy(&pl.cv);
    pthread_mutex_destroy(&pl.mu);
    free(pl.slots);
    free(th);
    return rc;
}
