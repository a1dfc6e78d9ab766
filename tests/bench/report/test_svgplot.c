/*
 * test_svgplot.c - the report's charts: points land where their values put them on log and
 * linear axes (checked against the formula from the drawn tick positions), a value a log axis
 * cannot show sits on the axis with its label, text is escaped, and a chart with no usable
 * point renders nothing.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_svgplot.h"
#include "hp_test.h"

/* The cx, cy of the n-th circle (0-based); 0 when there is none. */
static int circle(const char *svg, int n, double *cx, double *cy) {
    const char *p = svg;
    for (int i = 0; (p = strstr(p, "<circle")); i++, p++)
        if (i == n) return sscanf(p, "<circle cx='%lf' cy='%lf'", cx, cy) == 2;
    return 0;
}

/* The pixel position of the tick labelled `label` on the x axis (text-anchor middle). */
static double xtick(const char *svg, const char *label) {
    char pat[64];
    snprintf(pat, sizeof pat, "text-anchor='middle'>%s</text>", label);
    const char *e = strstr(svg, pat);
    if (!e) return NAN;
    const char *s = e;
    while (s > svg && strncmp(s, "<text x='", 9)) s--;
    return atof(s + 9);
}

int main(void) {
    hp_svgplot *p = hp_svgplot_new("a < b & c", "time (us)", "error (%)", 1, 1);
    REQUIRE(p);
    int a = hp_svgplot_series(p, "z-buffer", 1), b = hp_svgplot_series(p, "exact", 0);
    REQUIRE(a == 0 && b == 1);
    REQUIRE(!hp_svgplot_point(p, a, 10, 10, "10 px"));
    REQUIRE(!hp_svgplot_point(p, a, 1000, 0.1, NULL));
    REQUIRE(!hp_svgplot_point(p, a, 100, 1, NULL));
    REQUIRE(!hp_svgplot_point(p, b, 100, 0, "exact: 0 error"));
    char *svg = hp_svgplot_render(p);
    REQUIRE(svg);
    CHECK(!strncmp(svg, "<svg", 4) && strstr(svg, "</svg>"));
    CHECK(strstr(svg, "a &lt; b &amp; c") != NULL);
    CHECK(strstr(svg, "time (us) (log scale)") && strstr(svg, "error (%) (log scale)"));
    double x0, y0, x1, y1, x2, y2, x3, y3;
    REQUIRE(circle(svg, 0, &x0, &y0) && circle(svg, 1, &x1, &y1) && circle(svg, 2, &x2, &y2) &&
            circle(svg, 3, &x3, &y3));
    /* log x: 10, 100, 1000 equally spaced, and at their ticks */
    CHECKF(fabs((x2 - x0) - (x1 - x2)) < 0.2, "%g %g %g", x0, x2, x1);
    CHECKF(fabs(x0 - xtick(svg, "10")) < 0.2 && fabs(x1 - xtick(svg, "1000")) < 0.2, "%g %g", x0,
           x1);
    /* log y: larger values higher up (smaller pixel y), equally spaced per decade */
    CHECK(y0 < y2 && y2 < y1 && fabs((y2 - y0) - (y1 - y2)) < 0.2);
    /* the zero on a log axis sits on the x axis line, no higher than any other point, at x = 100 */
    CHECK(y3 >= y1 && fabs(x3 - x2) < 0.2);
    CHECK(strstr(svg, "exact: 0 error") != NULL);
    free(svg);
    hp_svgplot_free(p);

    /* linear axes start at zero */
    p = hp_svgplot_new("t", "x (ms)", "y (deg)", 0, 0);
    int s = hp_svgplot_series(p, "s", 0);
    hp_svgplot_point(p, s, 5, 5, NULL);
    hp_svgplot_point(p, s, 10, 10, NULL);
    svg = hp_svgplot_render(p);
    REQUIRE(svg);
    REQUIRE(circle(svg, 0, &x0, &y0) && circle(svg, 1, &x1, &y1));
    double xz = xtick(svg, "0");
    CHECKF(fabs((x1 - xz) - 2 * (x0 - xz)) < 0.3, "zero at %g, points %g %g", xz, x0, x1);
    free(svg);
    hp_svgplot_free(p);

    /* nothing usable: no chart */
    p = hp_svgplot_new("t", "x", "y", 1, 0);
    s = hp_svgplot_series(p, "s", 0);
    hp_svgplot_point(p, s, 0, 1, NULL);
    hp_svgplot_point(p, s, NAN, 1, NULL);
    CHECK(hp_svgplot_render(p) == NULL);
    CHECK(hp_svgplot_point(p, 5, 1, 1, NULL) == -1);
    hp_svgplot_free(p);
    hp_svgplot_free(NULL);
    return hp_test_report("bench_svgplot");
}
