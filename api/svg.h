/*
 * svg.h - a standalone SVG of a render result: one <path> per polygon (fill-rule evenodd),
 * filled with its surface's colour, y pointing up, viewBox from the polygons' extent plus a
 * small margin. Shared by the scene-file CLI and the HTTP service.
 *
 * Ownership: nothing is retained; the caller owns the stream, the result and the style arrays.
 *
 * Errors: hp_svg_write returns 0, or -1 when the stream reports a write error. Missing or
 * malformed colours (anything but "#rgb"/"#rrggbb") fall back to a default palette, so a bad
 * style never produces broken SVG; names are XML-escaped.
 */
#ifndef HP_SVG_H
#define HP_SVG_H

#include <stdint.h>
#include <stdio.h>

#include "hp_render.h"

typedef struct hp_svg_style {
    double unit;               /* output units per grid unit of the result (x and y) */
    uint32_t nsurfaces;        /* entries in colors and names */
    const char *const *colors; /* per surface index, may be NULL (defaults) */
    const char *const *names;  /* per surface index, may be NULL (no titles) */
} hp_svg_style;

int hp_svg_write(FILE *f, const hp_result *res, const hp_svg_style *style);

/* A default colour for surface `i` (a fixed 9-colour palette, "#rrggbb"). */
const char *hp_svg_default_color(uint32_t i);

/* 1 if `c` is "#rgb" or "#rrggbb" with hexadecimal digits. */
int hp_svg_color_valid(const char *c);

#endif
