/* topk.c - the bounded max-heap of hp_topk.h. */
#include <stdlib.h>
#include <string.h>

#include "hp_topk.h"

static int less(const hp_match *a, const hp_match *b) {
    return a->distance != b->distance ? a->distance < b->distance : a->id < b->id;
}

static void swap(hp_match *a, hp_match *b) {
    hp_match t = *a;
    *a = *b, *b = t;
}

void hp_topk_init(hp_topk *t, int k) {
    t->k = k < 1 ? 1 : k > HP_TOPK_MAX ? HP_TOPK_MAX : k;
    t->n = 0;
}

void hp_topk_offer(hp_topk *t, const hp_match *m) {
    hp_match *h = t->h;
    for (int i = 0; i < t->n; i++)
        if (h[i].id == m->id) return; /* a pose enters once */
    if (t->n == t->k) {
        if (!less(m, &h[0])) return;
        h[0] = *m;
        for (int i = 0;;) {
            int l = 2 * i + 1, r = l + 1, w = i;
            if (l < t->n && less(&h[w], &h[l])) w = l;
            if (r < t->n && less(&h[w], &h[r])) w = r;
            if (w == i) break;
            swap(&h[i], &h[w]);
            i = w;
        }
        return;
    }
    int i = t->n++;
    h[i] = *m;
    while (i > 0 && less(&h[(i - 1) / 2], &h[i])) {
        swap(&h[i], &h[(i - 1) / 2]);
        i = (i - 1) / 2;
    }
}

uint32_t hp_topk_tau(const hp_topk *t) {
    return t->n == t->k ? t->h[0].distance : UINT32_MAX;
}

static int cmp(const void *a, const void *b) {
    return less(a, b) ? -1 : less(b, a);
}

int hp_topk_sorted(hp_topk *t, hp_match *out) {
    memcpy(out, t->h, (size_t)t->n * sizeof *out);
    qsort(out, (size_t)t->n, sizeof *out, cmp);
    return t->n;
}
