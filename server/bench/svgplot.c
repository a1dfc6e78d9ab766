/* svgplot.c - SVG charts for the benchmark report (hp_svgplot.h). */
#include "hp_svgplot.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define W 720
#define H 440
#define ML 90 /* margins: left, right, top, bottom */
#define MR 190
#define MT 40
#define MB 60
#define MAXSERIES 16

typedef struct pt {
    double x, y;
    char *label;
} pt;

typedef struct series {
    char *name;
    int lines;
    pt *p;
    size_t n, cap;
} series;

struct hp_svgplot {
    char *title, *xlabel, *ylabel;
    int xlog, ylog;
    series s[MAXSERIES];
    int ns;
};

static const char *colours[MAXSERIES] = {
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf", "#000000", "#aec7e8", "#ff9896", "#98df8a", "#ffbb78", "#c5b0d5"};

static char *dup(const char *s) {
    if (!s) return NULL;
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

hp_svgplot *hp_svgplot_new(const char *title, const char *xlabel, const char *ylabel, int xlog,
                           int ylog) {
    hp_svgplot *p = calloc(1, sizeof *p);
    if (!p) return NULL;
    p->title = dup(title), p->xlabel = dup(xlabel), p->ylabel = dup(ylabel);
    p->xlog = xlog, p->ylog = ylog;
    if (!p->title || !p->xlabel || !p->ylabel) {
        hp_svgplot_free(p);
        return NULL;
    }
    return p;
}

void hp_svgplot_free(hp_svgplot *p) {
    if (!p) return;
    for (int i = 0; i < p->ns; i++) {
        for (size_t j = 0; j < p->s[i].n; j++) free(p->s[i].p[j].label);
        free(p->s[i].p);
        free(p->s[i].name);
    }
    free(p->title), free(p->xlabel), free(p->ylabel);
    free(p);
}

int hp_svgplot_series(hp_svgplot *p, const char *name, int lines) {
    if (!p || !name || p->ns == MAXSERIES) return -1;
    series *s = &p->s[p->ns];
    memset(s, 0, sizeof *s);
    if (!(s->name = dup(name))) return -1;
    s->lines = lines;
    return p->ns++;
}

int hp_svgplot_point(hp_svgplot *p, int series_idx, double x, double y, const char *label) {
    if (!p || series_idx < 0 || series_idx >= p->ns) return -1;
    series *s = &p->s[series_idx];
    if (s->n == s->cap) {
        size_t nc = s->cap ? 2 * s->cap : 16;
        pt *np = realloc(s->p, nc * sizeof *np);
        if (!np) return -1;
        s->p = np, s->cap = nc;
    }
    pt *q = &s->p[s->n];
    q->x = x, q->y = y, q->label = NULL;
    if (label && !(q->label = dup(label))) return -1;
    s->n++;
    return 0;
}

/* ---- text buffer ---- */

typedef struct buf {
    char *d;
    size_t n, cap;
    int oom;
} buf;

static void put(buf *b, const char *fmt, ...) {
    if (b->oom) return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int k = vsnprintf(b->d + b->n, b->cap - b->n, fmt, ap);
        va_end(ap);
        if (k < 0) {
            b->oom = 1;
            return;
        }
        if ((size_t)k < b->cap - b->n) {
            b->n += (size_t)k;
            return;
        }
        size_t nc = (b->cap + (size_t)k + 1) * 2;
        char *nd = realloc(b->d, nc);
        if (!nd) {
            b->oom = 1;
            return;
        }
        b->d = nd, b->cap = nc;
    }
}

/* XML-escaped text. */
static void put_text(buf *b, const char *s) {
    for (; s && *s; s++) {
        if (*s == '<')
            put(b, "&lt;");
        else if (*s == '>')
            put(b, "&gt;");
        else if (*s == '&')
            put(b, "&amp;");
        else
            put(b, "%c", *s);
    }
}

/* ---- axes ---- */

typedef struct axis {
    int log;
    double lo, hi; /* in axis units (log10 when log) */
    int px0, px1;  /* pixel positions of lo and hi */
} axis;

static int usable(int log, double v) {
    return isfinite(v) && (!log || v > 0);
}

static double to_axis(const axis *a, double v) {
    return a->log ? log10(v) : v;
}

static double to_px(const axis *a, double v) {
    double t = (to_axis(a, v) - a->lo) / (a->hi - a->lo);
    return a->px0 + t * (a->px1 - a->px0);
}

/* Data range of one coordinate over usable points, padded; 0 when nothing is usable. */
static int fit(const hp_svgplot *p, int y, axis *a) {
    double lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < p->ns; i++)
        for (size_t j = 0; j < p->s[i].n; j++) {
            double v = y ? p->s[i].p[j].y : p->s[i].p[j].x;
            if (!usable(a->log, v)) continue;
            v = to_axis(a, v);
            lo = fmin(lo, v), hi = fmax(hi, v);
        }
    if (lo > hi) return 0;
    if (a->log) {
        lo = floor(lo), hi = ceil(hi);
        if (hi <= lo) hi = lo + 1;
    } else {
        if (!y || lo > 0) lo = fmin(lo, 0); /* linear axes start at zero: ratios read true */
        double span = hi - lo;
        if (span <= 0) span = fabs(hi) > 0 ? fabs(hi) : 1;
        hi += 0.06 * span;
        if (lo < 0) lo -= 0.06 * span;
    }
    a->lo = lo, a->hi = hi;
    return 1;
}

static double nice_step(double span) {
    double raw = span / 6, mag = pow(10, floor(log10(raw))), f = raw / mag;
    return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
}

static void tick_label(char *s, size_t n, double v) {
    double a = fabs(v);
    if (a != 0 && (a >= 1e6 || a < 1e-3))
        snprintf(s, n, "%.0e", v);
    else
        snprintf(s, n, "%g", v);
}

static void ticks(buf *b, const axis *a, int vertical, const axis *other) {
    double vals[64];
    int nv = 0;
    if (a->log) {
        int few = a->hi - a->lo <= 2;
        for (int e = (int)a->lo; e <= (int)a->hi && nv < 60; e++) {
            vals[nv++] = pow(10, e);
            if (few && e < (int)a->hi) vals[nv++] = 2 * pow(10, e), vals[nv++] = 5 * pow(10, e);
        }
    } else {
        double st = nice_step(a->hi - a->lo);
        for (double v = ceil(a->lo / st) * st; v <= a->hi + 1e-9 * st && nv < 60; v += st)
            vals[nv++] = fabs(v) < 1e-12 * st ? 0 : v;
    }
    for (int i = 0; i < nv; i++) {
        double px = to_px(a, vals[i]);
        char s[32];
        tick_label(s, sizeof s, vals[i]);
        if (vertical) {
            put(b, "<line x1='%d' y1='%.1f' x2='%d' y2='%.1f' stroke='#ddd'/>\n", other->px0, px,
                other->px1, px);
            put(b, "<text x='%d' y='%.1f' text-anchor='end' dominant-baseline='middle'>%s</text>\n",
                other->px0 - 6, px, s);
        } else {
            put(b, "<line x1='%.1f' y1='%d' x2='%.1f' y2='%d' stroke='#ddd'/>\n", px, other->px0,
                px, other->px1);
            put(b, "<text x='%.1f' y='%d' text-anchor='middle'>%s</text>\n", px, other->px0 + 18,
                s);
        }
    }
}

char *hp_svgplot_render(const hp_svgplot *p) {
    if (!p) return NULL;
    axis ax = {p->xlog, 0, 1, ML, W - MR}, ay = {p->ylog, 0, 1, H - MB, MT};
    if (!fit(p, 0, &ax) || !fit(p, 1, &ay)) return NULL;
    buf b = {0};
    put(&b,
        "<svg xmlns='http://www.w3.org/2000/svg' width='%d' height='%d' viewBox='0 0 %d %d' "
        "font-family='sans-serif' font-size='12'>\n<rect width='100%%' height='100%%' "
        "fill='white'/>\n",
        W, H, W, H);
    put(&b, "<text x='%d' y='22' text-anchor='middle' font-size='15'>", (ML + W - MR) / 2);
    put_text(&b, p->title);
    put(&b, "</text>\n");
    ticks(&b, &ax, 0, &ay);
    ticks(&b, &ay, 1, &ax);
    put(&b, "<rect x='%d' y='%d' width='%d' height='%d' fill='none' stroke='black'/>\n", ML, MT,
        W - MR - ML, H - MB - MT);
    put(&b, "<text x='%d' y='%d' text-anchor='middle'>", (ML + W - MR) / 2, H - 18);
    put_text(&b, p->xlabel);
    put(&b, "%s</text>\n", p->xlog ? " (log scale)" : "");
    put(&b, "<text transform='translate(22 %d) rotate(-90)' text-anchor='middle'>",
        (MT + H - MB) / 2);
    put_text(&b, p->ylabel);
    put(&b, "%s</text>\n", p->ylog ? " (log scale)" : "");
    for (int i = 0; i < p->ns; i++) {
        const series *s = &p->s[i];
        const char *c = colours[i];
        if (s->lines) {
            put(&b, "<polyline fill='none' stroke='%s' stroke-width='1.5' points='", c);
            for (size_t j = 0; j < s->n; j++)
                if (usable(ax.log, s->p[j].x) && usable(ay.log, s->p[j].y))
                    put(&b, " %.1f,%.1f", to_px(&ax, s->p[j].x), to_px(&ay, s->p[j].y));
            put(&b, "'/>\n");
        }
        for (size_t j = 0; j < s->n; j++) {
            const pt *q = &s->p[j];
            if (!isfinite(q->x) || !isfinite(q->y)) continue;
            /* values a log axis cannot show sit on that axis */
            double x = usable(ax.log, q->x) ? to_px(&ax, q->x) : ax.px0;
            double y = usable(ay.log, q->y) ? to_px(&ay, q->y) : ay.px0;
            put(&b, "<circle cx='%.1f' cy='%.1f' r='3.5' fill='%s'/>\n", x, y, c);
            if (q->label) {
                put(&b, "<text x='%.1f' y='%.1f' font-size='10' fill='%s'>", x + 5, y - 5, c);
                put_text(&b, q->label);
                put(&b, "</text>\n");
            }
        }
        int ly = MT + 10 + 18 * i;
        put(&b, "<rect x='%d' y='%d' width='12' height='12' fill='%s'/>\n", W - MR + 12, ly - 9, c);
        put(&b, "<text x='%d' y='%d'>", W - MR + 30, ly + 1);
        put_text(&b, s->name);
        put(&b, "</text>\n");
    }
    put(&b, "</svg>\n");
    if (b.oom) {
        free(b.d);
        return NULL;
    }
    return b.d;
}
