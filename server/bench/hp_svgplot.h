/*
 * hp_svgplot.h - small SVG charts for the benchmark report: one or more series of points (lines
 * or markers) on linear or logarithmic axes, axis titles with units, a legend, and points with
 * a label of their own (the exact search, the object-space renderer).
 *
 * A log axis takes only positive values; points that are not are drawn on the axis itself with
 * their label, so a zero-error point stays visible. Ticks: powers of ten (and 2, 5 between them
 * when the range is short) on log axes, 1-2-5 steps on linear ones.
 *
 * Ownership: a hp_svgplot owns copies of everything added (hp_svgplot_free, NULL-safe).
 * Errors: add functions return 0 or -1 (out of memory, bad argument); render returns NULL when
 * out of memory or when no point can be placed.
 */
#ifndef HP_SVGPLOT_H
#define HP_SVGPLOT_H

#include <stddef.h>

typedef struct hp_svgplot hp_svgplot;

hp_svgplot *hp_svgplot_new(const char *title, const char *xlabel, const char *ylabel, int xlog,
                           int ylog);
void hp_svgplot_free(hp_svgplot *p);

/* A series; lines = 1 joins its points in the order given. Returns its index or -1. */
int hp_svgplot_series(hp_svgplot *p, const char *name, int lines);
int hp_svgplot_point(hp_svgplot *p, int series, double x, double y, const char *label);

/* The SVG text (malloc'd, free()) or NULL when out of memory or no point is finite. */
char *hp_svgplot_render(const hp_svgplot *p);

#endif
