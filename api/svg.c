/* svg.c - see svg.h. */
#include "svg.h"

#include <ctype.h>
#include <float.h>
#include <math.h>
#include <string.h>

/* ColorBrewer Set1: distinct on screen and in print. */
static const char *const palette[] = {"#e41a1c", "#377eb8", "#4daf4a", "#984ea3", "#ff7f00",
                                      "#ffff33", "#a65628", "#f781bf", "#999999"};

const char *hp_svg_default_color(uint32_t i) {
    return palette[i % (sizeof palette / sizeof palette[0])];
}

/* Decimals of path coordinates: six, or more for a small drawing, so that its extent spans at
 * least 10^6 steps (at six, a square 1e-7 wide was written as "M0 0 L0 0 L0 0 L0 0"). */
#define SVG_MIN_DECIMALS 6
#define SVG_MAX_DECIMALS 17

typedef struct num_fmt {
    int decimals;    /* integer formatting with this many, or 0: printf with %.17g */
    double scale;    /* 10^decimals */
    long long denom; /* the same, as an integer */
} num_fmt;

static num_fmt choose_fmt(double extent) {
    num_fmt f = {SVG_MIN_DECIMALS, 1e6, 1000000};
    if (!(extent > 0)) return f;
    while (f.decimals < SVG_MAX_DECIMALS && extent * f.scale < 1e6)
        f.decimals++, f.scale *= 10, f.denom *= 10;
    if (extent * f.scale < 1e6) f.decimals = 0; /* below 1e-11: printf keeps every digit */
    return f;
}

/* A path coordinate with f's decimals, trailing zeros dropped: integer formatting, because
 * printf's exact decimal conversion of doubles dominated the cost of a /render answer. Values
 * that do not fit fall back to %.17g, which round-trips. */
static char *put_num(char *b, double v, const num_fmt *f) {
    if (!f->decimals || !(fabs(v) * f->scale < 9e18)) return b + sprintf(b, "%.17g", v + 0.0);
    long long n = llround(v * f->scale);
    if (n == 0) {
        *b++ = '0';
        return b;
    }
    if (n < 0) *b++ = '-', n = -n;
    long long ip = n / f->denom, fp = n % f->denom;
    char tmp[24];
    int t = 0;
    do tmp[t++] = (char)('0' + ip % 10), ip /= 10;
    while (ip);
    while (t) *b++ = tmp[--t];
    if (fp) {
        int digits = f->decimals;
        while (fp % 10 == 0) fp /= 10, digits--;
        *b++ = '.';
        for (int i = digits - 1; i >= 0; i--) b[i] = (char)('0' + fp % 10), fp /= 10;
        b += digits;
    }
    return b;
}

/* Significant digits of the viewBox: ten, or more when the drawing is small beside its distance
 * from the origin (10 digits of 1e5 cannot place a box 1e-7 wide). */
static int box_digits(double xmin, double ymin, double xmax, double ymax, double extent) {
    double far = fmax(fmax(fabs(xmin), fabs(xmax)), fmax(fabs(ymin), fabs(ymax)));
    int d = 10;
    if (extent > 0 && far > 10 * extent) d += (int)floor(log10(far / extent));
    return d < 17 ? d : 17;
}

int hp_svg_color_valid(const char *c) {
    if (!c || c[0] != '#') return 0;
    size_t n = strlen(c + 1);
    if (n != 3 && n != 6) return 0;
    for (size_t i = 1; i <= n; i++)
        if (!isxdigit((unsigned char)c[i])) return 0;
    return 1;
}

static void put_xml_escaped(FILE *f, const char *s) {
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        switch (ch) {
        case '<':
            fputs("&lt;", f);
            break;
        case '>':
            fputs("&gt;", f);
            break;
        case '&':
            fputs("&amp;", f);
            break;
        case '"':
            fputs("&quot;", f);
            break;
        case '\'':
            fputs("&apos;", f);
            break;
        default:
            /* XML 1.0 forbids most control characters even as references, and the
             * noncharacters U+FFFE and U+FFFF (EF BF BE, EF BF BF), which JSON allows */
            if (ch < 0x20 && ch != '\t' && ch != '\n' && ch != '\r') {
                fputc('?', f);
            } else if (ch == 0xEF && (unsigned char)s[1] == 0xBF &&
                       ((unsigned char)s[2] == 0xBE || (unsigned char)s[2] == 0xBF)) {
                fputc('?', f);
                s += 2;
            } else {
                fputc(ch, f);
            }
        }
    }
}

int hp_svg_write(FILE *f, const hp_result *res, const hp_svg_style *style) {
    double unit = style && style->unit > 0 && isfinite(style->unit) ? style->unit : 1.0;
    double xmin = DBL_MAX, ymin = DBL_MAX, xmax = -DBL_MAX, ymax = -DBL_MAX;
    for (uint32_t i = 0; i < res->npoints; i++) {
        double x = res->xy[2 * i] * unit, y = res->xy[2 * i + 1] * unit;
        if (x < xmin) xmin = x;
        if (x > xmax) xmax = x;
        if (y < ymin) ymin = y;
        if (y > ymax) ymax = y;
    }
    if (res->npoints == 0) xmin = ymin = 0, xmax = ymax = 1;
    double w = xmax - xmin, h = ymax - ymin;
    double m = 0.02 * (w > h ? w : h);
    if (!(m > 0)) m = unit; /* a degenerate extent still gets a visible box */
    num_fmt nf = choose_fmt(w > h ? w : h);
    int bd = box_digits(xmin, ymin, xmax, ymax, (w > h ? w : h) + 2 * m);
    /* y up: the path negates y, so the box spans -ymax .. -ymin. */
    fprintf(f,
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
            "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"%.*g %.*g %.*g %.*g\">\n",
            bd, xmin - m, bd, -ymax - m, bd, w + 2 * m, bd, h + 2 * m);
    for (uint32_t p = 0; p < res->npolygons; p++) {
        const hp_polygon *pg = &res->polygons[p];
        uint32_t s = pg->surface >= 0 ? (uint32_t)pg->surface : 0;
        const char *color = NULL;
        if (style && style->colors && s < style->nsurfaces) color = style->colors[s];
        if (!hp_svg_color_valid(color)) color = hp_svg_default_color(s);
        fprintf(f, "<path fill=\"%s\" fill-rule=\"evenodd\" stroke=\"none\" d=\"", color);
        for (uint32_t r = 0; r < pg->ring_count; r++) {
            const hp_ring *ring = &res->rings[pg->ring_first + r];
            for (uint32_t k = 0; k < ring->count; k++) {
                const double *pt = &res->xy[2 * (size_t)(ring->first + k)];
                char buf[96], *b = buf;
                const char *cmd = k ? " L" : (r ? " M" : "M");
                while (*cmd) *b++ = *cmd++;
                b = put_num(b, pt[0] * unit, &nf);
                *b++ = ' ';
                b = put_num(b, -pt[1] * unit, &nf);
                fwrite(buf, 1, (size_t)(b - buf), f);
            }
            fputs(" Z", f);
        }
        fputs("\">", f);
        if (style && style->names && s < style->nsurfaces && style->names[s]) {
            fputs("<title>", f);
            put_xml_escaped(f, style->names[s]);
            fputs("</title>", f);
        }
        fputs("</path>\n", f);
    }
    fputs("</svg>\n", f);
    return ferror(f) ? -1 : 0;
}
